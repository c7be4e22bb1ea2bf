# The learning-test scene: one slow target near the vehicle's depth, one pillar off to the side, a 160 m
# box and short episodes. Every learner's CI learning test trains here (tests/learning/), so it must be
# masterable in a few minutes on 2 cores while still needing the loop: turn towards the target, speed
# up, adjust depth a little. Steps are 1 s (not 0.5 s) so that one maneuver visibly changes the course.
# Measured (docs/dhea-mecd.md): with the pillar 28 m from the start and a 120 m box, early random
# driving paid -100 for the pillar or the boundary in 5-20% of episodes and every learner tried learned
# to stop instead (0-5% success after 400 episodes); here the penalties stay rare while learning starts.
include: common/world.yaml
name: learning_basic
description: one slow target within 15-40 m at about the vehicle's depth, one pillar, 160 m workspace
workspace:
  min: [-80, -80, -60]
  max: [80, 80, 0]
seabed:
  mesh: ../meshes/seabed_flat.obj
  tile_size_m: 80
auv:
  start: {position: [0, 0, -20], yaw_deg: 0, speed_mps: 1.0, sample: true, region_min: [-5, -5, -21],
          region_max: [5, 5, -19]}
targets:
  count: 1
  spawn_min: [-30, -30, -23]
  spawn_max: [30, 30, -17]
  min_start_distance_m: 15
  motion: {type: random_waypoint, speed_mps: 0.1}
current:
  mean_flow_mps: [0.02, 0.01, 0.0]
obstacles:
  - {name: pillar, type: cylinder, radius_m: 2.0, length_m: 40, pose: {position: [55, 55, -30]}}
sensing:
  target_range_m: 60   # the target starts within 45 m: positions scaled to it
observation:
  preset: 18
episode:
  dt_s: 1.0
  max_steps: 80
