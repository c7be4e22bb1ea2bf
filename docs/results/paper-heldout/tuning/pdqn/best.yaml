# auvlab tune study /work/studies/paper-heldout/pdqn: pdqn on scenes/tracking_18d.yaml, best of 16 trials: trial 1 (sampled), objective 9.93341e-05
# (greedy success 0.0 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: pdqn, name: pdqn, params: {lr: 0.0004130399570052625, gamma: 0.968430826877005, epsilon_decay: 5.0017134751906796e-05, batch_size: 59, n_step: 1, lr_actor: 1.5299498294312632e-05}}
