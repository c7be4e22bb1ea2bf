# The paper's full evaluation protocol (Sec. 7) for a cluster: the four feature presets and the
# obstacle-dense field x DHEA-MECD, the seven baselines (plus MP-DQN, the strongest public hybrid-action
# baseline), the two ablations and the paper configuration as written with its two ablations x 5 seeds,
# 10,000 training episodes per cell, greedy evaluations after 1,000, 2,500 and 5,000 and at the end,
# 100 evaluation episodes each. The learners' entries are paper-heldout's tuned values (its Optuna
# studies, docs/results/paper-heldout/tuning/, written by scripts/apply-tuned.py; tuned at 150
# episodes: a cluster study at this budget may choose otherwise); the paper configuration is as written.
#
# Cost (`auvlab experiment experiments/paper.yaml --dry-run`, from experiments/rates.json): the agents
# paper-heldout has run take the rates of its finished 200-episode cells (`--rates-from-cells`; the other
# observation sizes and the dense field scale their probes by them): at most about 2,200 core-hours, on
# a 64-core Slurm partition at least 35 h of wall time (the longest cell 32 h). These are wall-clock
# rates of cells that shared their machine, so an upper bound; the 20-episode probes alone gave 1,000
# core-hours, which misses what a long training costs (a full replay, a trained policy's episodes to
# the step limit): the truth lies between.
#
#   auvlab experiment experiments/paper.yaml --backend slurm --out runs/paper   # --dry-run: the scripts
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
  - {name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing}}
  - {name: ppo, params: {lr: 0.00025332720638953455, gamma: 0.9710302184122801, rollout_steps: 75, epochs: 7, clip: 0.13602234777568945, entropy_coef: 0.00024960322409088933}}
  - {name: pdqn, params: {lr: 0.0004130399570052625, gamma: 0.968430826877005, epsilon_decay: 5.0017134751906796e-05, batch_size: 59, n_step: 1, lr_actor: 1.5299498294312632e-05}}
  - {name: sac, params: {lr: 0.00030791492987975366, gamma: 0.9891666969396692, batch_size: 32, n_step: 1, tau: 0.004633396591962007}}
  - {name: ddpg, params: {lr: 0.00035090955160678076, gamma: 0.9603811369491281, batch_size: 41, n_step: 3, lr_actor: 2.472286632092805e-05, action_noise: 0.09088339373887959}}
  - {name: trpo, params: {lr: 0.0003064034428074148, gamma: 0.9910469324081863, rollout_steps: 435, gae_lambda: 0.9737544319899624, max_kl: 0.06120145761762566}}
  - {name: ac, params: {lr: 0.001408084462888744, gamma: 0.9666104961922797, rollout_steps: 9, gae_lambda: 0.9311969445870518, entropy_coef: 0.007822300483593893}}
  - {name: dqn, params: {lr: 0.0004293489257525723, gamma: 0.969145640092774, epsilon_decay: 0.0001383858010019395, batch_size: 212, n_step: 2}}
  - {name: mpdqn, params: {lr: 0.00020620813513605967, gamma: 0.9656088702253968, epsilon_decay: 0.0001529545641727451, batch_size: 83, n_step: 3, lr_actor: 0.0002634244552826148}}
  - {label: dhea_flat, name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing, encoder: flat}}
  - {label: dhea_single, name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing, decision: single}}
  # The paper's algorithm as written (docs/dhea-mecd.md), and its ablations with its other choices.
  - {name: dhea_mecd_paper}
  - {label: dhea_paper_flat, name: dhea_mecd_paper, params: {encoder: flat}}
  - {label: dhea_paper_single, name: dhea_mecd_paper, params: {decision: single}}
