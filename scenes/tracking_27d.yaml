# Multi-target tracking with the 27-feature observation preset over rocks and pillars.
include: [common/world.yaml, common/obstacles.yaml]
name: tracking_27d
description: three moving targets, 27 observation features, rocks and pillars
observation:
  preset: 27
