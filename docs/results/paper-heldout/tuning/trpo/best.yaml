# auvlab tune study /work/studies/paper-heldout/trpo: trpo on scenes/tracking_18d.yaml, best of 16 trials: trial 11 (sampled), objective 0.0500994
# (greedy success 0.05 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: trpo, name: trpo, params: {lr: 0.0003064034428074148, gamma: 0.9910469324081863, rollout_steps: 435, gae_lambda: 0.9737544319899624, max_kl: 0.06120145761762566}}
