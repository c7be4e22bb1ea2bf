# Multi-target tracking with the 9-feature observation preset over rocks and pillars.
include: [common/world.yaml, common/obstacles.yaml]
name: tracking_9d
description: three moving targets, 9 observation features, rocks and pillars
observation:
  preset: 9
