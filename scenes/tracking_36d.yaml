# Multi-target tracking with the 36-feature observation preset over the obstacle-dense field (rocks, pillars, wrecks, drifting and patrolling obstacles).
include: [common/world.yaml, common/obstacles_dense.yaml]
name: tracking_36d
description: three moving targets, 36 observation features, the obstacle-dense field (rocks, pillars, wrecks, drifting and patrolling obstacles)
observation:
  preset: 36
