# auvlab tune study /work/studies/paper-heldout/ac: ac on scenes/tracking_18d.yaml, best of 16 trials: trial 10 (sampled), objective 9.89806e-05
# (greedy success 0.0 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: ac, name: ac, params: {lr: 0.001408084462888744, gamma: 0.9666104961922797, rollout_steps: 9, gae_lambda: 0.9311969445870518, entropy_coef: 0.007822300483593893}}
