# auvlab tune study /work/studies/paper-heldout/dhea_mecd: dhea_mecd on scenes/tracking_18d.yaml, best of 16 trials: trial 6 (sampled), objective 0.8501
# (greedy success 0.85 over 20 episodes of seed 990001 after 150 training episodes on seed 900001; auvlab 0.1.0 (revision 5ba442d06cf003eb081bace0df8e1b5888c8e1f0))
- {label: dhea_mecd, name: dhea_mecd, params: {lr_experts: 0.00021065651986627702, lr_actor: 0.00011525964996044801, encoder_lr_scale: 0.005333344234419107, gamma: 0.9605542259860329, epsilon_decay: 0.00014770536722495307, space_group: bearing}}
