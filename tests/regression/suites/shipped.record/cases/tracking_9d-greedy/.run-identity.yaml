scene:
  name: tracking_9d
  description: three moving targets, 9 observation features, rocks and pillars
  workspace:
    min: [-150, -150, -80]
    max: [150, 150, 0]
  seabed:
    mesh: /work/main/meshes/seabed_ridge_canyon.obj
    scale: [1, 1, 1]
    pose:
      position: [0, 0, 0]
      rpy_deg: [0, 0, 0]
    tile_size_m: 80
  obstacles:
    - name: rock_0
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [5.4400000000000004, 6.71, 5.79]
      pose:
        position: [21.52, -29.949999999999999, -68.939999999999998]
        rpy_deg: [0, 0, 145]
      motion:
        type: static
    - name: rock_1
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [4.9900000000000002, 6.3600000000000003, 4.46]
      pose:
        position: [51.990000000000002, 0.93999999999999995, -38.299999999999997]
        rpy_deg: [0, 0, 301]
      motion:
        type: static
    - name: rock_2
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [3.02, 3.7200000000000002, 5.5599999999999996]
      pose:
        position: [95.549999999999997, -83, -60.450000000000003]
        rpy_deg: [0, 0, 90]
      motion:
        type: static
    - name: rock_3
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [3.2000000000000002, 6.5300000000000002, 5.7199999999999998]
      pose:
        position: [26.489999999999998, 26.77, -43.079999999999998]
        rpy_deg: [0, 0, 340]
      motion:
        type: static
    - name: rock_4
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [6.6900000000000004, 6, 7.0899999999999999]
      pose:
        position: [-22.129999999999999, -102.68000000000001, -61.700000000000003]
        rpy_deg: [0, 0, 109]
      motion:
        type: static
    - name: rock_5
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [3.8100000000000001, 5.54, 6.6100000000000003]
      pose:
        position: [-30.550000000000001, 14.59, -41.25]
        rpy_deg: [0, 0, 228]
      motion:
        type: static
    - name: rock_6
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [3.3399999999999999, 7.6900000000000004, 6.6699999999999999]
      pose:
        position: [-51.039999999999999, 98.329999999999998, -57.740000000000002]
        rpy_deg: [0, 0, 237]
      motion:
        type: static
    - name: rock_7
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [7.7300000000000004, 7.3600000000000003, 4.1100000000000003]
      pose:
        position: [139.25999999999999, -29.300000000000001, -36.75]
        rpy_deg: [0, 0, 92]
      motion:
        type: static
    - name: rock_8
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [4.6500000000000004, 4.0999999999999996, 4.1600000000000001]
      pose:
        position: [-83.780000000000001, -132.84999999999999, -59.920000000000002]
        rpy_deg: [0, 0, 206]
      motion:
        type: static
    - name: rock_9
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [7.0300000000000002, 6.2300000000000004, 4.5199999999999996]
      pose:
        position: [65.079999999999998, 120.88, -74.239999999999995]
        rpy_deg: [0, 0, 58]
      motion:
        type: static
    - name: rock_10
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [5.1699999999999999, 6.9400000000000004, 7.21]
      pose:
        position: [30.530000000000001, -94.700000000000003, -60.640000000000001]
        rpy_deg: [0, 0, 146]
      motion:
        type: static
    - name: rock_11
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [8.0299999999999994, 5.71, 5.2599999999999998]
      pose:
        position: [-43.200000000000003, -125.48999999999999, -62.109999999999999]
        rpy_deg: [0, 0, 90]
      motion:
        type: static
    - name: rock_12
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [5.7199999999999998, 5.5700000000000003, 4.46]
      pose:
        position: [125.16, -122.69, -59.350000000000001]
        rpy_deg: [0, 0, 44]
      motion:
        type: static
    - name: rock_13
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [3.71, 7.79, 5.8499999999999996]
      pose:
        position: [-53.609999999999999, 133.18000000000001, -57.530000000000001]
        rpy_deg: [0, 0, 261]
      motion:
        type: static
    - name: rock_14
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [4.5, 5.2599999999999998, 7.71]
      pose:
        position: [138.12, 54.130000000000003, -57.549999999999997]
        rpy_deg: [0, 0, 272]
      motion:
        type: static
    - name: rock_15
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [4.9299999999999997, 7.0899999999999999, 7.1500000000000004]
      pose:
        position: [-124.06999999999999, -48.359999999999999, -62.049999999999997]
        rpy_deg: [0, 0, 282]
      motion:
        type: static
    - name: pillar_0
      type: cylinder
      radius_m: 3.2813599999999998
      length_m: 32.203800000000001
      pose:
        position: [-58.770000000000003, 25.73, -28.210000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_1
      type: cylinder
      radius_m: 2.0779000000000001
      length_m: 27.400400000000001
      pose:
        position: [-42.899999999999999, 48.329999999999998, -27.620000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_2
      type: cylinder
      radius_m: 2.7612399999999999
      length_m: 55.688800000000001
      pose:
        position: [123.19, -78.310000000000002, -34.140000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_3
      type: cylinder
      radius_m: 3.3031100000000002
      length_m: 50.793100000000003
      pose:
        position: [119.3, 79.680000000000007, -39.229999999999997]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_4
      type: cylinder
      radius_m: 3.5622699999999998
      length_m: 32.707099999999997
      pose:
        position: [1.29, 34.289999999999999, -28.449999999999999]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_5
      type: cylinder
      radius_m: 4.12948
      length_m: 35.642400000000002
      pose:
        position: [53.380000000000003, -18.609999999999999, -29.18]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_6
      type: cylinder
      radius_m: 3.37208
      length_m: 55.516199999999998
      pose:
        position: [12.640000000000001, 95.379999999999995, -36.670000000000002]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_7
      type: cylinder
      radius_m: 2.11707
      length_m: 51.075600000000001
      pose:
        position: [101.48999999999999, 79.849999999999994, -39.340000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_8
      type: cylinder
      radius_m: 2.7468499999999998
      length_m: 64.878699999999995
      pose:
        position: [65.739999999999995, 75.209999999999994, -42.399999999999999]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_9
      type: cylinder
      radius_m: 3.4203999999999999
      length_m: 76.314300000000003
      pose:
        position: [-3.0099999999999998, -122.22, -42.840000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_10
      type: cylinder
      radius_m: 4.6995199999999997
      length_m: 52.4011
      pose:
        position: [-127.61, -27.050000000000001, -38.270000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_11
      type: cylinder
      radius_m: 4.33887
      length_m: 35.975499999999997
      pose:
        position: [-23.030000000000001, 32.840000000000003, -22.25]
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
      position: [-110, -110, -22]
      yaw_deg: 45
      pitch_deg: 0
      speed_mps: 0
      sample: false
  targets:
    count: 3
    radius_m: 0.5
    spawn_min: [-120, -120, -34]
    spawn_max: [120, 120, -10]
    min_start_distance_m: 60
    clearance_margin_m: 2
    motion:
      type: random_waypoint
      speed_mps: 0.29999999999999999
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
    target_range_m: 60
  observation:
    preset: 9
  reward:
    alpha_d: 1
    alpha_g: 50
    alpha_c: 100
    alpha_b: 100
  episode:
    dt_s: 0.5
    physics_dt_s: 0.10000000000000001
    max_steps: 120
    seed: 1
  collision:
    backend: fcl
  agent:
    name: greedy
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
  scene_file: /work/main/scenes/tracking_9d.yaml
  agent: greedy
  supervisor: off
  seed: 1
  overrides:
    - episode.max_steps=120
  checkpoint: ""
