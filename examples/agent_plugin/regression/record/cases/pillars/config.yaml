scene:
  name: example_pillars
  description: ""
  workspace:
    min: [-60, -60, -40]
    max: [60, 60, 0]
  seabed:
    mesh: ""
    scale: [1, 1, 1]
    pose:
      position: [0, 0, 0]
      rpy_deg: [0, 0, 0]
    tile_size_m: 80
  obstacles:
    - name: pillar_a
      type: cylinder
      radius_m: 3
      length_m: 40
      pose:
        position: [0, 0, -20]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_b
      type: cylinder
      radius_m: 3
      length_m: 40
      pose:
        position: [15, -5, -20]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
  auv:
    mass_kg: 30.48
    inertia_kgm2: [0.17699999999999999, 3.4500000000000002, 3.4500000000000002]
    added_mass_kg: [0.93000000000000005, 35.5, 35.5]
    linear_damping_nspm: [2, 10, 10]
    quadratic_damping_kgpm: [1.6200000000000001, 131, 131]
    max_thrust_n: 12
    max_reverse_thrust_n: 6
    max_speed_mps: 2
    max_accel_mps2: 0.40000000000000002
    max_brake_mps2: 0.80000000000000004
    speed_gain_per_s: 2
    max_yaw_rate_dps: 25
    max_pitch_rate_dps: 15
    max_pitch_deg: 40
    attitude_time_constant_s: 0.5
    buoyancy: neutral
    shape:
      type: capsule
      radius_m: 0.10000000000000001
      length_m: 1.3300000000000001
    capture_radius_m: 5
    start:
      position: [-40, -40, -20]
      yaw_deg: 45
      pitch_deg: 0
      speed_mps: 1
      sample: false
  targets:
    count: 1
    radius_m: 0.5
    spawn_min: [20, 20, -30]
    spawn_max: [45, 45, -10]
    min_start_distance_m: 60
    clearance_margin_m: 2
    motion:
      type: random_waypoint
      speed_mps: 0.10000000000000001
  current:
    enabled: true
    centres:
      []
    grid_counts: [3, 3, 2]
    scales_m: []
    mean_flow_mps: [0.040000000000000001, 0.02, 0]
    ou:
      time_constant_s: 300
      sigma_mps: 0.02
  noise:
    enabled: true
    vehicle:
      sigma0: 0.29999999999999999
      v0_mps: 1.5
      alpha_v: 1.5
      density: 1
      rho0: 1
      alpha_rho: 1
    biological:
      alpha: 1.7
      gamma: 0.050000000000000003
    geological:
      beta: 1
      sigma: 0.10000000000000001
      filter_length: 256
    turbulence:
      rho: 0.90000000000000002
      sigma0: 0.10000000000000001
      u0_mps: 0.20000000000000001
      alpha_u: 1
      u_min_mps: 0.02
    sensing_gain_m: 1
    actuation_gain_n: 2
    clip: 5
  sensing:
    range_m: 40
    target_range_m: 120
  observation:
    preset: 36
  reward:
    alpha_d: 1
    alpha_g: 50
    alpha_c: 100
    alpha_b: 100
  episode:
    dt_s: 0.5
    physics_dt_s: 0.10000000000000001
    max_steps: 300
    seed: 1
  collision:
    backend: fcl
  agent:
    name: potential_field
    params:
      {}
  supervisor:
    enabled: false
    planner: rrtconnect
    margin_m: 1.5
    horizon_s: 8
    plan_time_s: 0.050000000000000003
run:
  command: run
  scene_file: /work/main/examples/agent_plugin/regression/pillars.yaml
  agent: potential_field
  supervisor: off
  seed: 1
  overrides:
    []
  checkpoint: ""
  episodes: 4
  git_revision: 7c572ab39053c399f479529f53b1f4b19742cf1c-dirty
  openblas_kernels: not loaded (OPENBLAS_CORETYPE=Haswell)
  dnnl_kernels: not loaded
  auvlab_version: 0.1.0
