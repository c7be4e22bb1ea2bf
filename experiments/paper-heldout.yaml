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
# Each learner's entry is its Optuna study's best values (16 trials of 150 episodes on tracking_18d for
# every learner, the same for all: docs/tuning.md; the studies' records are in
# docs/results/paper-heldout/tuning/), written by `scripts/apply-tuned.py experiments/paper-heldout.yaml
# ../studies/paper-heldout`; the ablations and the supervised entry take DHEA-MECD's values with only
# their switch changed; the paper configuration is run as written, not tuned.
#
# Cost (`auvlab experiment experiments/paper-heldout.yaml --dry-run`, from experiments/rates.json): the
# 20-episode probes of every agent and observation size on the pinned binary 7eecc10 (`--measure-rates
# --out WORK --rate-episodes 20`, one probe at a time) gave 11.8 core-hours, at least 5.9 h on 2 cores,
# on which the grid was sized; with the studies' 5.1 hours about 11 hours, within the 16 of issue 38.
# The first finished cells showed that short probes miss what a 200-episode training costs (the replay
# full, a trained policy's episodes longer): their rates, taken with `--rates-from-cells --out
# ../runs/paper-heldout` (each agent's finished sizes, the other sizes' probes scaled by them), give at
# most 38 core-hours, at least 19 h on 2 cores. Those cells shared their machine, so the bound is high; the
# grid's cost lies between the two, and it runs across sittings from its packed run.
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
  - {name: ppo, params: {lr: 0.00025332720638953455, gamma: 0.9710302184122801, rollout_steps: 75, epochs: 7, clip: 0.13602234777568945, entropy_coef: 0.00024960322409088933}}
  - {name: pdqn, params: {lr: 0.0004130399570052625, gamma: 0.968430826877005, epsilon_decay: 5.0017134751906796e-05, batch_size: 59, n_step: 1, lr_actor: 1.5299498294312632e-05}}
  - {name: sac, params: {lr: 0.00030791492987975366, gamma: 0.9891666969396692, batch_size: 32, n_step: 1, tau: 0.004633396591962007}}
  - {name: ddpg, params: {lr: 0.00035090955160678076, gamma: 0.9603811369491281, batch_size: 41, n_step: 3, lr_actor: 2.472286632092805e-05, action_noise: 0.09088339373887959}}
  - {name: trpo, params: {lr: 0.0003064034428074148, gamma: 0.9910469324081863, rollout_steps: 435, gae_lambda: 0.9737544319899624, max_kl: 0.06120145761762566}}
  - {name: ac, params: {lr: 0.001408084462888744, gamma: 0.9666104961922797, rollout_steps: 9, gae_lambda: 0.9311969445870518, entropy_coef: 0.007822300483593893}}
  - {name: dqn, params: {lr: 0.0004293489257525723, gamma: 0.969145640092774, epsilon_decay: 0.0001383858010019395, batch_size: 212, n_step: 2}}
  - {name: mpdqn, params: {lr: 0.00020620813513605967, gamma: 0.9656088702253968, epsilon_decay: 0.0001529545641727451, batch_size: 83, n_step: 3, lr_actor: 0.0002634244552826148}}
  # DHEA-MECD and its ablations; the flat encoder learns at DHEA-MECD's encoder rate.
  - {name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing}}
  - {label: dhea_single, name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing, decision: single}}
  - {label: dhea_flat, name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing, encoder: flat}}
  # The paper's configuration as written (epsilon per episode), and with epsilon per step.
  - {name: dhea_mecd_paper}
  - {label: dhea_paper_eps_step, name: dhea_mecd_paper, params: {epsilon_unit: step}}
  # DHEA-MECD under the supervisor: evaluates dhea_mecd's training (shared).
  - {label: dhea_supervised, name: dhea_mecd, supervisor: rrtconnect, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing}}
