# A fair test of the paper's claims at 2-core scale (issue 38): held-out evaluation episodes, every
# learner tuned equally beforehand, statistics over training seeds.
#
# Seeds by role (docs/experiments.md): training seeds 11-15, never used by tuning or probing; every
# cell is evaluated on the same 50 episodes of seed 700001, which nothing was tuned or probed on;
# tuning uses the range 900000-999999 only (docs/tuning.md).
#
# Protocol, fixed before the run:
#  - scenes: the four presets 9 / 18 / 27 / 36 on one world (tracking_*d differ only in the preset);
#  - learners: DHEA-MECD and its one-expert and flat-encoder ablations (the encoder at DHEA-MECD's
#    rate in all three), the paper configuration as written (epsilon decayed per episode) and with
#    epsilon per step, the paper's seven baselines PPO, PDQN, SAC, DDPG, TRPO, AC, DQN, and MP-DQN;
#    classical: greedy pursuit, the RRT-Connect tracker; under the fallback supervisor: DHEA-MECD and
#    greedy pursuit;
#  - 200 training episodes per learner cell, greedy evaluations after 100 and 200 (eval_at), 50
#    evaluation episodes each, 5 training seeds.
#
# Each learner's entry is replaced by its Optuna study's best.yaml before the run (16 trials of 150
# episodes on tracking_18d for every learner, the same for all: docs/tuning.md); until then the entries
# are the declared defaults, which are one trial of each study.
#
# Cost: `auvlab experiment experiments/paper-heldout.yaml --dry-run` prints the estimate from
# experiments/rates.json (`--measure-rates --rate-episodes 20` on the pinned binary refreshes it). From
# the rates of docs/performance.md (DHEA-MECD about 370 env steps/s per core, the off-policy baselines
# 300-500, the paper configuration 70-90 until its recurrent kernels land, greedy evaluation about
# 25,000) and a mean episode of about 450 steps, the grid is about 20 core-hours and the studies about
# 11: 16 hours on 2 cores, the budget issue 38 sets.
#
#   auvlab experiment experiments/paper-heldout.yaml --out ../runs/paper-heldout --jobs 2
#   auvlab report ../runs/paper-heldout          # rerun the first command to resume
name: paper-heldout
description: held-out, equally tuned, seed-level test of the paper's claims; presets 9-36 x 17 agents x 5 seeds x 200 episodes
train_seeds: [11, 12, 13, 14, 15]
eval_seed: 700001
train_episodes: 200
eval_episodes: 50
eval_at: [100]
checkpoint_every: 25
scenes:
  - {file: ../scenes/tracking_9d.yaml, label: f9}
  - {file: ../scenes/tracking_18d.yaml, label: f18}
  - {file: ../scenes/tracking_27d.yaml, label: f27}
  - {file: ../scenes/tracking_36d.yaml, label: f36}
agents:
  # Classical agents first (cheap: an interrupted run has them early).
  - {name: greedy}
  - {name: rrtconnect}
  - {label: greedy_supervised, name: greedy, supervisor: rrtconnect}
  # The paper's seven baselines and MP-DQN.
  - {name: ppo}
  - {name: pdqn}
  - {name: sac}
  - {name: ddpg}
  - {name: trpo}
  - {name: ac}
  - {name: dqn}
  - {name: mpdqn}
  # DHEA-MECD and its ablations; the flat encoder learns at DHEA-MECD's encoder rate.
  - {name: dhea_mecd}
  - {label: dhea_single, name: dhea_mecd, params: {decision: single}}
  - {label: dhea_flat, name: dhea_mecd, params: {encoder: flat}}
  # The paper's configuration as written (epsilon per episode), and with epsilon per step.
  - {name: dhea_mecd_paper}
  - {label: dhea_paper_eps_step, name: dhea_mecd_paper, params: {epsilon_unit: step}}
  # DHEA-MECD under the supervisor: evaluates dhea_mecd's training (shared).
  - {label: dhea_supervised, name: dhea_mecd, supervisor: rrtconnect}
