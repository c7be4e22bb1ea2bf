# Multi-target tracking with the 36-feature observation preset over rocks and pillars: the same world as
# tracking_9d/18d/27d, so that the feature-dimension axis varies only the features (the dense field is
# scenes/tracking_dense.yaml).
include: [common/world.yaml, common/obstacles.yaml]
name: tracking_36d
description: three moving targets, 36 observation features, rocks and pillars
observation:
  preset: 36
