# The example's own scene (self-contained, so the suite reads the same file wherever auvlab is
# installed): open water 120 m across, two pillars between the start and the target's spawn box.
name: example_pillars
workspace: {min: [-60, -60, -40], max: [60, 60, 0]}
auv:
  start: {position: [-40, -40, -20], yaw_deg: 45, speed_mps: 1.0}
targets:
  count: 1
  spawn_min: [20, 20, -30]
  spawn_max: [45, 45, -10]
  motion: {type: random_waypoint, speed_mps: 0.1}
obstacles:
  - {name: pillar_a, type: cylinder, radius_m: 3, length_m: 40, pose: {position: [0, 0, -20]}}
  - {name: pillar_b, type: cylinder, radius_m: 3, length_m: 40, pose: {position: [15, -5, -20]}}
sensing: {target_range_m: 120}
episode: {max_steps: 300}
