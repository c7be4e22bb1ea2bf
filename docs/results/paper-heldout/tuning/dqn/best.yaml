# auvlab tune study /work/studies/paper-heldout/dqn: dqn on scenes/tracking_18d.yaml, best of 16 trials: trial 15 (sampled), objective 0.7501
# (greedy success 0.75 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: dqn, name: dqn, params: {lr: 0.0004293489257525723, gamma: 0.969145640092774, epsilon_decay: 0.0001383858010019395, batch_size: 212, n_step: 2}}
