# auvlab tune study /work/studies/paper-heldout/mpdqn: mpdqn on scenes/tracking_18d.yaml, best of 4 trials: trial 2 (sampled), objective 0.2501
# (greedy success 0.25 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: mpdqn, name: mpdqn, params: {lr: 0.00018842083199166546, gamma: 0.9328282690690896, epsilon_decay: 0.0001641256237507809, batch_size: 98, n_step: 3, lr_actor: 0.00023465996458590875}}
