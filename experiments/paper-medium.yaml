# The paper's grid at the largest scale that finishes in about 6 hours on 2 cores (issue 13, item 4):
# the 9- and 36-feature presets (one world), the paper's T_max = 800 steps, 3 seeds, 250 training
# episodes per learner cell (the same for every learner: the paper compares at equal episodes) and 50
# greedy evaluation episodes per cell.
#
# Budget, from the learning curves of docs/dhea-mecd.md (tracking_9d, T_max 800, seed 1, measured
# 2026-12-21): DHEA-MECD (tuned) at 13% / 30% / 39% training success in episodes 1-100 / 101-200 /
# 201-300 and 14% / 46% / 44% greedy success after 100 / 200 / 300; MP-DQN at 17% / 36% / 43%; on
# tracking_36d MP-DQN at 0% / 6% / 12% and DHEA-MECD at 0% through 300. 250 episodes is where the
# learners have left the random agent behind on tracking_9d (not where they converge), and what
# the slowest cells allow: DHEA-MECD trains at about 105-130 environment steps/s on one core (about
# 120k steps per cell, 15-20 minutes), the paper configuration (recurrent, stored state) more slowly,
# the off-policy baselines at 300-500 steps/s, PPO faster still; with a mean early episode of about
# 480 steps the 48 training cells (dhea_supervised shares dhea_mecd's training) come to about 4.5
# hours on 2 cores, and the evaluations (the supervised ones plan) to about half an hour more. The
# measured wall time is in docs/results/paper-medium.md.
#
# Since then (2026-12-23): DHEA-MECD trains at 350-400 steps/s (issue 13 item 3: 4-8 minutes per cell)
# and learns tracking_36d (the encoder grouping of 2e75ab9); its learning curves at the experts' rate
# 3e-4 (docs/dhea-mecd.md) meet greedy pursuit after 300 episodes on tracking_9d (pooled over three
# seeds), and on tracking_36d reach its level after 450 with the experts at 1e-4. 250 episodes is kept,
# so that every cell of the grid stays comparable; a larger grid would train 300-450.
#
#   auvlab experiment experiments/paper-medium.yaml --out /path/outside/the/tree/paper-medium --jobs 2
#   auvlab report /path/outside/the/tree/paper-medium      # rerun the first command to resume
name: paper-medium
description: the paper's grid at 2-core scale, presets 9 and 36 x 12 agents x 3 seeds x 250 episodes at 800 steps
seeds: [1, 2, 3]
train_episodes: 250
eval_episodes: 50
checkpoint_every: 25
scenes:
  - {file: ../scenes/tracking_9d.yaml, label: f9}
  - {file: ../scenes/tracking_36d.yaml, label: f36}
agents:
  # Listed cheapest first: the runner takes cells in this order within a scene, so an interrupted run
  # has its baselines and classical agents early.
  # Classical agents: greedy pursuit and an OMPL RRT-Connect tracker, alone and under the supervisor.
  - {name: greedy}
  - {name: rrtconnect}
  - {label: greedy_supervised, name: greedy, supervisor: rrtconnect}
  # Baselines: the strongest public hybrid-action learner, and one of each family.
  - {name: ppo}
  - {name: dqn}
  - {name: ddpg}
  - {name: mpdqn}
  # DHEA-MECD, the tuned default, and its two ablations (Sec. 7 item 5).
  - {name: dhea_mecd}
  - {label: dhea_flat, name: dhea_mecd, params: {encoder: flat}}
  - {label: dhea_single, name: dhea_mecd, params: {decision: single}}
  # The paper's algorithm as written (docs/dhea-mecd.md, "Two configurations").
  - {name: dhea_mecd_paper}
  # DHEA-MECD evaluated under the fallback supervisor: its training is dhea_mecd's (the runner trains it
  # once and links it, docs/experiments.md "Shared trainings").
  - {label: dhea_supervised, name: dhea_mecd, supervisor: rrtconnect}
