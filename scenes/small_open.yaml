# A small, quick scene for learning tests: one slow target in a 100 m box over a gentle seabed with a
# few pillars; short episodes. Learners should master it within minutes on 2 cores.
include: common/world.yaml
name: small_open
description: one slow target, a few pillars, 100 m workspace
workspace:
  min: [-50, -50, -40]
  max: [50, 50, 0]
seabed:
  mesh: ../meshes/seabed_flat.obj
  tile_size_m: 80
auv:
  # Under way at 1 m/s from the start, so that random exploration moves (a set-point random walk from
  # rest stays near zero speed and never meets the target).
  start: {position: [0, 0, -20], yaw_deg: 0, speed_mps: 1.0, sample: true, region_min: [-10, -10, -25],
          region_max: [10, 10, -15]}
targets:
  count: 1
  spawn_min: [-40, -40, -30]
  spawn_max: [40, 40, -10]
  min_start_distance_m: 20
  motion: {type: random_waypoint, speed_mps: 0.1}
current:
  mean_flow_mps: [0.02, 0.01, 0.0]
obstacles:
  - {name: pillar_a, type: cylinder, radius_m: 2.0, length_m: 40, pose: {position: [25, 15, -20]}}
  - {name: pillar_b, type: cylinder, radius_m: 2.0, length_m: 40, pose: {position: [-20, 25, -20]}}
  - {name: pillar_c, type: cylinder, radius_m: 2.0, length_m: 40, pose: {position: [15, -25, -20]}}
sensing:
  target_range_m: 80   # the workspace is 100 m across: scale target positions to it
observation:
  preset: 18
episode:
  max_steps: 200
