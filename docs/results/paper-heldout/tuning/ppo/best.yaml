# auvlab tune study /work/studies/paper-heldout/ppo: ppo on scenes/tracking_18d.yaml, best of 16 trials: trial 14 (sampled), objective 9.86988e-05
# (greedy success 0.0 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: ppo, name: ppo, params: {lr: 0.00025332720638953455, gamma: 0.9710302184122801, rollout_steps: 75, epochs: 7, clip: 0.13602234777568945, entropy_coef: 0.00024960322409088933}}
