# auvlab tune study /work/studies/paper-heldout/sac: sac on scenes/tracking_18d.yaml, best of 16 trials: trial 14 (sampled), objective 9.73304e-05
# (greedy success 0.0 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: sac, name: sac, params: {lr: 0.00030791492987975366, gamma: 0.9891666969396692, batch_size: 32, n_step: 1, tau: 0.004633396591962007}}
