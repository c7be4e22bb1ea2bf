# paper.yaml reduced for 2 cores: the paper's T_max = 800 steps (docs/experiments.md, "Step limit"),
# the 9- and 36-feature presets and the dense field, 3 seeds, 20 training episodes, 10 evaluation
# episodes. Estimated at about an hour on 2 cores from the measured training speeds (DHEA-MECD and its
# ablations 8-12 ms per step, the off-policy baselines 2-4 ms, the on-policy ones well under 1 ms) and
# a mean early-training episode of about 500 steps. Twenty episodes are far from the paper's 10,000:
# expect the learners near the random agent; experiments/paper-medium.yaml is the grid that learns.
#   auvlab experiment experiments/paper-small.yaml --out runs/paper-small --jobs 2
#   auvlab report runs/paper-small
name: paper-small
description: the paper's grid reduced for 2 cores, presets 9 and 36 and the dense field x 14 agents x 3 seeds x 20 episodes
seeds: [1, 2, 3]
train_episodes: 20
eval_episodes: 10
checkpoint_every: 5
scenes:
  - {file: ../scenes/tracking_9d.yaml, label: f9}
  - {file: ../scenes/tracking_36d.yaml, label: f36}
  # The obstacle-dense field, its own axis (the f* axis keeps one world).
  - {file: ../scenes/tracking_dense.yaml, label: dense}
agents:
  - {name: dhea_mecd}
  - {name: ppo}
  - {name: pdqn}
  - {name: sac}
  - {name: ddpg}
  - {name: trpo}
  - {name: ac}
  - {name: dqn}
  - {name: mpdqn}
  - {label: dhea_flat, name: dhea_mecd, params: {encoder: flat}}
  - {label: dhea_single, name: dhea_mecd, params: {decision: single}}
  # The paper's algorithm as written (docs/dhea-mecd.md), and its ablations with its other choices.
  - {name: dhea_mecd_paper}
  - {label: dhea_paper_flat, name: dhea_mecd_paper, params: {encoder: flat}}
  - {label: dhea_paper_single, name: dhea_mecd_paper, params: {decision: single}}
