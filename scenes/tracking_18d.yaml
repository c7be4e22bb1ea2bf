# Multi-target tracking with the 18-feature observation preset over rocks and pillars.
include: [common/world.yaml, common/obstacles.yaml]
name: tracking_18d
description: three moving targets, 18 observation features, rocks and pillars
observation:
  preset: 18
