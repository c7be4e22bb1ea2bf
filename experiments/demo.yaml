# The main job of scripts/demo.sh: DHEA-MECD trained briefly on the default scene (36 features, three
# moving targets, dense obstacles), next to the greedy pursuit agent and an OMPL RRT-Connect tracker,
# then evaluated greedily and reported (auvlab report). About 5-10 minutes on 2 cores. Twenty training
# episodes are far too few for the default scene: the point is the whole pipeline on the real scene;
# experiments/paper-small.yaml is the reduced paper protocol.
name: demo
description: DHEA-MECD (20 training episodes) vs greedy and an RRT-Connect tracker on the default scene
train_seeds: [1, 2]
eval_seed: 700001
train_episodes: 20
eval_episodes: 10
checkpoint_every: 5
scenes:
  - {file: ../scenes/default.yaml, label: default}
agents:
  - {name: dhea_mecd}
  - {name: greedy}
  - {name: rrtconnect}
