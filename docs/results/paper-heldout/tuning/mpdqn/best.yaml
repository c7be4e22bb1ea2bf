# auvlab tune study /work/studies/paper-heldout/mpdqn: mpdqn on scenes/tracking_18d.yaml, best of 16 trials: trial 9 (sampled), objective 0.6501
# (greedy success 0.65 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: mpdqn, name: mpdqn, params: {lr: 0.00020620813513605967, gamma: 0.9656088702253968, epsilon_decay: 0.0001529545641727451, batch_size: 83, n_step: 3, lr_actor: 0.0002634244552826148}}
