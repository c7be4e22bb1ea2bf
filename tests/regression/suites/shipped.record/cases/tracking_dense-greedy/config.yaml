scene:
  name: tracking_dense
  description: three moving targets, 36 observation features, the obstacle-dense field (rocks, pillars, wrecks, drifting and patrolling obstacles)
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
      scale: [3.4300000000000002, 7.6900000000000004, 3.2799999999999998]
      pose:
        position: [-95.280000000000001, 76.620000000000005, -46.140000000000001]
        rpy_deg: [0, 0, 88]
      motion:
        type: static
    - name: rock_1
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [6.3399999999999999, 4.54, 4.9699999999999998]
      pose:
        position: [-125.81, 61.700000000000003, -35.479999999999997]
        rpy_deg: [0, 0, 335]
      motion:
        type: static
    - name: rock_2
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [7.6399999999999997, 5.2000000000000002, 7.4100000000000001]
      pose:
        position: [-86.829999999999998, -128, -58.829999999999998]
        rpy_deg: [0, 0, 234]
      motion:
        type: static
    - name: rock_3
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [6.9000000000000004, 5.4100000000000001, 7.0499999999999998]
      pose:
        position: [-54.880000000000003, -85.489999999999995, -60.729999999999997]
        rpy_deg: [0, 0, 150]
      motion:
        type: static
    - name: rock_4
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [6.0099999999999998, 3.02, 5.4000000000000004]
      pose:
        position: [-72.700000000000003, 2.9900000000000002, -54.329999999999998]
        rpy_deg: [0, 0, 210]
      motion:
        type: static
    - name: rock_5
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [3.79, 6.0099999999999998, 7.8200000000000003]
      pose:
        position: [-103.68000000000001, 96.659999999999997, -52.740000000000002]
        rpy_deg: [0, 0, 304]
      motion:
        type: static
    - name: rock_6
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [4.3899999999999997, 7.3700000000000001, 3.29]
      pose:
        position: [127.14, 105.69, -61.530000000000001]
        rpy_deg: [0, 0, 209]
      motion:
        type: static
    - name: rock_7
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [4.9900000000000002, 4.6200000000000001, 3.6400000000000001]
      pose:
        position: [-26.449999999999999, 69.859999999999999, -54.140000000000001]
        rpy_deg: [0, 0, 124]
      motion:
        type: static
    - name: rock_8
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [5.1600000000000001, 5.4699999999999998, 7.4400000000000004]
      pose:
        position: [-11.9, -131.44, -72.650000000000006]
        rpy_deg: [0, 0, 259]
      motion:
        type: static
    - name: rock_9
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [3.3700000000000001, 3.8700000000000001, 3.0899999999999999]
      pose:
        position: [3.6299999999999999, 123.65000000000001, -61.329999999999998]
        rpy_deg: [0, 0, 326]
      motion:
        type: static
    - name: rock_10
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [8.7100000000000009, 4.0599999999999996, 6.1799999999999997]
      pose:
        position: [94.780000000000001, -69, -59.520000000000003]
        rpy_deg: [0, 0, 18]
      motion:
        type: static
    - name: rock_11
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [5.9800000000000004, 7.5599999999999996, 3.9100000000000001]
      pose:
        position: [19.859999999999999, 30.260000000000002, -42.729999999999997]
        rpy_deg: [0, 0, 123]
      motion:
        type: static
    - name: rock_12
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [4.5700000000000003, 3.2999999999999998, 6.04]
      pose:
        position: [108.45, -90.469999999999999, -59.810000000000002]
        rpy_deg: [0, 0, 152]
      motion:
        type: static
    - name: rock_13
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [7.6900000000000004, 7.21, 6.9400000000000004]
      pose:
        position: [13.6, -65.469999999999999, -76.469999999999999]
        rpy_deg: [0, 0, 33]
      motion:
        type: static
    - name: rock_14
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [8.7799999999999994, 6.3499999999999996, 3.3199999999999998]
      pose:
        position: [-11.69, 31.440000000000001, -38.530000000000001]
        rpy_deg: [0, 0, 108]
      motion:
        type: static
    - name: rock_15
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [3.4100000000000001, 5.2800000000000002, 7.3499999999999996]
      pose:
        position: [-97.560000000000002, 43.340000000000003, -37.710000000000001]
        rpy_deg: [0, 0, 307]
      motion:
        type: static
    - name: rock_16
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [5.1299999999999999, 3.5499999999999998, 5.9299999999999997]
      pose:
        position: [-90.359999999999999, 17.34, -51.18]
        rpy_deg: [0, 0, 260]
      motion:
        type: static
    - name: rock_17
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [8.2200000000000006, 8.3100000000000005, 4.9100000000000001]
      pose:
        position: [-37.159999999999997, -41.329999999999998, -59.579999999999998]
        rpy_deg: [0, 0, 120]
      motion:
        type: static
    - name: rock_18
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [3.3700000000000001, 4.25, 4.04]
      pose:
        position: [-88.200000000000003, -49.859999999999999, -61.030000000000001]
        rpy_deg: [0, 0, 44]
      motion:
        type: static
    - name: rock_19
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [5.5, 6.0099999999999998, 7.79]
      pose:
        position: [125.33, 83.609999999999999, -60.119999999999997]
        rpy_deg: [0, 0, 247]
      motion:
        type: static
    - name: rock_20
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [8.6400000000000006, 3.1499999999999999, 5.54]
      pose:
        position: [-20.379999999999999, 5.3200000000000003, -45.840000000000003]
        rpy_deg: [0, 0, 317]
      motion:
        type: static
    - name: rock_21
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [5.0999999999999996, 3.7999999999999998, 6.8399999999999999]
      pose:
        position: [-80.170000000000002, -90.459999999999994, -59.630000000000003]
        rpy_deg: [0, 0, 60]
      motion:
        type: static
    - name: rock_22
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [4.8499999999999996, 6.5999999999999996, 3.2799999999999998]
      pose:
        position: [96.620000000000005, -15.720000000000001, -37.420000000000002]
        rpy_deg: [0, 0, 296]
      motion:
        type: static
    - name: rock_23
      type: mesh
      mesh: /work/main/meshes/rock_c.obj
      scale: [5.8799999999999999, 6.8099999999999996, 6.4900000000000002]
      pose:
        position: [-128.46000000000001, 90.560000000000002, -45.090000000000003]
        rpy_deg: [0, 0, 61]
      motion:
        type: static
    - name: rock_24
      type: mesh
      mesh: /work/main/meshes/rock_a.obj
      scale: [6.9100000000000001, 6.1200000000000001, 5.5300000000000002]
      pose:
        position: [-109.70999999999999, -80.349999999999994, -60.039999999999999]
        rpy_deg: [0, 0, 87]
      motion:
        type: static
    - name: rock_25
      type: mesh
      mesh: /work/main/meshes/rock_b.obj
      scale: [3.0800000000000001, 8.4199999999999999, 5.2300000000000004]
      pose:
        position: [126.95999999999999, 132.34, -59.140000000000001]
        rpy_deg: [0, 0, 98]
      motion:
        type: static
    - name: pillar_0
      type: cylinder
      radius_m: 2.6373799999999998
      length_m: 54.9724
      pose:
        position: [-22.649999999999999, -19.780000000000001, -34.390000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_1
      type: cylinder
      radius_m: 2.8591799999999998
      length_m: 44.0593
      pose:
        position: [53.100000000000001, -36.07, -34.700000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_2
      type: cylinder
      radius_m: 3.4835699999999998
      length_m: 56.246000000000002
      pose:
        position: [34.109999999999999, -124.25, -37.57]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_3
      type: cylinder
      radius_m: 2.6377199999999998
      length_m: 57.507399999999997
      pose:
        position: [-86.090000000000003, 104.59, -34.409999999999997]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_4
      type: cylinder
      radius_m: 4.7443900000000001
      length_m: 55.488500000000002
      pose:
        position: [41.619999999999997, -67.950000000000003, -35.689999999999998]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_5
      type: cylinder
      radius_m: 4.6624100000000004
      length_m: 50.143799999999999
      pose:
        position: [110.14, 35.539999999999999, -37.100000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_6
      type: cylinder
      radius_m: 2.6674600000000002
      length_m: 51.864400000000003
      pose:
        position: [-40.200000000000003, 127.73, -35.380000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_7
      type: cylinder
      radius_m: 4.6752900000000004
      length_m: 54.0794
      pose:
        position: [-40.390000000000001, -126.93000000000001, -38.840000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_8
      type: cylinder
      radius_m: 2.2842600000000002
      length_m: 55.7483
      pose:
        position: [35.560000000000002, -105.48, -36.509999999999998]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_9
      type: cylinder
      radius_m: 4.5885800000000003
      length_m: 49.893099999999997
      pose:
        position: [-123.34, 113.27, -37.060000000000002]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_10
      type: cylinder
      radius_m: 4.4655399999999998
      length_m: 57.440100000000001
      pose:
        position: [24.739999999999998, 111.12, -35.880000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_11
      type: cylinder
      radius_m: 4.4469799999999999
      length_m: 47.244300000000003
      pose:
        position: [110.73, -44.719999999999999, -28.800000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_12
      type: cylinder
      radius_m: 2.40144
      length_m: 26.146999999999998
      pose:
        position: [-68.230000000000004, 49.210000000000001, -26.949999999999999]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_13
      type: cylinder
      radius_m: 4.84938
      length_m: 51.201000000000001
      pose:
        position: [70.689999999999998, -37.130000000000003, -29.710000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_14
      type: cylinder
      radius_m: 4.2031299999999998
      length_m: 55.154000000000003
      pose:
        position: [67, -73.730000000000004, -35.579999999999998]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_15
      type: cylinder
      radius_m: 3.52136
      length_m: 51.504600000000003
      pose:
        position: [62.009999999999998, 49.090000000000003, -39.460000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_16
      type: cylinder
      radius_m: 3.4810400000000001
      length_m: 74.0886
      pose:
        position: [-0.080000000000000002, -110.91, -43.960000000000001]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_17
      type: cylinder
      radius_m: 2.2850999999999999
      length_m: 56.844799999999999
      pose:
        position: [-26.300000000000001, 127.56, -34.399999999999999]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_18
      type: cylinder
      radius_m: 2.2983199999999999
      length_m: 57.119199999999999
      pose:
        position: [-46.030000000000001, -60.969999999999999, -35]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_19
      type: cylinder
      radius_m: 3.4003199999999998
      length_m: 61.372300000000003
      pose:
        position: [-12.41, -88.140000000000001, -35.450000000000003]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_20
      type: cylinder
      radius_m: 2.7806799999999998
      length_m: 54.745600000000003
      pose:
        position: [44.590000000000003, 118.12, -39.060000000000002]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: pillar_21
      type: cylinder
      radius_m: 3.5797400000000001
      length_m: 59.045299999999997
      pose:
        position: [-20.350000000000001, 102.26000000000001, -35.57]
        rpy_deg: [0, 0, 0]
      motion:
        type: static
    - name: wreck_0
      type: box
      size: [22, 6, 7]
      pose:
        position: [55.479999999999997, -7.9900000000000002, -37.159999999999997]
        rpy_deg: [0, 8, 58]
      motion:
        type: static
    - name: wreck_1
      type: box
      size: [22, 6, 7]
      pose:
        position: [81.819999999999993, 86.010000000000005, -61.520000000000003]
        rpy_deg: [0, 8, 168]
      motion:
        type: static
    - name: wreck_2
      type: box
      size: [22, 6, 7]
      pose:
        position: [-0, 71.989999999999995, -56.82]
        rpy_deg: [0, 8, 117]
      motion:
        type: static
    - name: wreck_3
      type: box
      size: [22, 6, 7]
      pose:
        position: [-45.979999999999997, 45.32, -35.479999999999997]
        rpy_deg: [0, 8, 165]
      motion:
        type: static
    - name: drifter_0
      type: sphere
      radius_m: 3
      pose:
        position: [64.920000000000002, -21.02, -22.510000000000002]
        rpy_deg: [0, 0, 0]
      motion:
        type: drift
        velocity_mps: [0.22, -0.20999999999999999, 0]
    - name: drifter_1
      type: sphere
      radius_m: 3
      pose:
        position: [-11.630000000000001, 21.460000000000001, -19.489999999999998]
        rpy_deg: [0, 0, 0]
      motion:
        type: drift
        velocity_mps: [0.22, -0.17000000000000001, 0]
    - name: drifter_2
      type: sphere
      radius_m: 3
      pose:
        position: [-47.619999999999997, 5.7800000000000002, -29]
        rpy_deg: [0, 0, 0]
      motion:
        type: drift
        velocity_mps: [0.13, 0.29999999999999999, 0]
    - name: patrol_0
      type: box
      size: [4, 4, 4]
      pose:
        position: [-40, 40, -20]
        rpy_deg: [0, 0, 0]
      motion:
        type: waypoints
        waypoints:
          - [-40, 40, -20]
          - [40, 40, -20]
          - [40, -40, -20]
          - [-40, -40, -20]
        speed_mps: 0.5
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
    preset: 36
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
  scene_file: /work/main/scenes/tracking_dense.yaml
  agent: greedy
  supervisor: off
  seed: 1
  overrides:
    - episode.max_steps=120
  checkpoint: ""
  episodes: 1
  git_revision: 7c572ab39053c399f479529f53b1f4b19742cf1c-dirty
  openblas_kernels: not loaded (OPENBLAS_CORETYPE=Haswell)
  dnnl_kernels: not loaded
  auvlab_version: 0.1.0
