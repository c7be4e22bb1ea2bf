# The paper's full evaluation protocol (Sec. 7): the four feature presets x DHEA-MECD, the seven
# baselines (plus MP-DQN, the strongest public hybrid-action baseline) and the two ablations x 5 seeds,
# 10,000 training episodes per cell, 100 greedy evaluation episodes. Meant for a bigger machine: on 2
# cores it would take months (DHEA-MECD trains at about 80-100 environment steps/s per core here).
#   auvlab experiment experiments/paper.yaml --out runs/paper --jobs 32 && auvlab report runs/paper
name: paper
description: the paper's protocol, 4 presets and the dense field x 14 agents x 5 seeds x 10,000 episodes
# Seeds by role, as in paper-heldout.yaml: training seeds 11-15, every cell evaluated on seed 700001.
train_seeds: [11, 12, 13, 14, 15]
eval_seed: 700001
eval_at: [1000, 2500, 5000]
train_episodes: 10000
eval_episodes: 100
checkpoint_every: 100
scenes:
  - {file: ../scenes/tracking_9d.yaml, label: f9}
  - {file: ../scenes/tracking_18d.yaml, label: f18}
  - {file: ../scenes/tracking_27d.yaml, label: f27}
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
