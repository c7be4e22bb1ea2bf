# Multi-target tracking over the obstacle-dense field (rocks, pillars, wrecks, drifting and patrolling
# obstacles) with the 36-feature preset: an experiment axis of its own, so that the feature-dimension
# axis (tracking_9d ... tracking_36d) keeps one world.
include: [common/world.yaml, common/obstacles_dense.yaml]
name: tracking_dense
description: three moving targets, 36 observation features, the obstacle-dense field (rocks, pillars, wrecks, drifting and patrolling obstacles)
observation:
  preset: 36
