# auvlab tune study /work/studies/paper-heldout/ddpg: ddpg on scenes/tracking_18d.yaml, best of 16 trials: trial 6 (sampled), objective 0.0500995
# (greedy success 0.05 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: ddpg, name: ddpg, params: {lr: 0.00035090955160678076, gamma: 0.9603811369491281, batch_size: 41, n_step: 3, lr_actor: 2.472286632092805e-05, action_noise: 0.09088339373887959}}
