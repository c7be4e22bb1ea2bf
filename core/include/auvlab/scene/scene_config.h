#pragma once
// The scene file's content: everything about an experiment's world and task. Each struct lists its
// fields once in describe() (see config/schema.h); docs/scenes.md explains them with examples.
// Units are SI; positions are in the world frame W (ENU, z up); angles in scene files are degrees.

#include <cstdint>
#include <string>
#include <vector>

#include "auvlab/config/schema.h"
#include "auvlab/plugin/params.h"

namespace auvlab {

struct Pose3Config {
  Vec3 position = Vec3::Zero();  // m, world frame
  Vec3 rpy_deg = Vec3::Zero();   // roll, pitch, yaw in degrees
};

struct WorkspaceConfig {
  Vec3 min{-150, -150, -80};  // m
  Vec3 max{150, 150, 0};
};

struct SeabedConfig {
  std::string mesh;          // empty: no seabed (open water)
  SourceLocation mesh_at{};  // where the scene names it (errors about the mesh's content point there)
  Vec3 scale{1, 1, 1};
  Pose3Config pose;
  double tile_size_m = 80.0;  // the mesh is cut into tiles so distance queries visit only nearby ones
};

struct ObstacleMotionConfig {
  std::string type = "static";       // static | drift | waypoints
  Vec3 velocity_mps = Vec3::Zero();  // drift: constant velocity, reflected at the workspace bounds
  std::vector<Vec3> waypoints;       // waypoints: positions visited in a loop
  double speed_mps = 0.2;
};

struct ObstacleConfig {
  std::string name;
  std::string type = "box";  // mesh | box | sphere | cylinder
  std::string mesh;          // type mesh
  SourceLocation mesh_at{};  // where the scene names it
  Vec3 scale{1, 1, 1};       // type mesh
  Vec3 size{1, 1, 1};        // type box: edge lengths, m
  double radius_m = 1.0;     // sphere, cylinder
  double length_m = 1.0;     // cylinder, along its local z
  Pose3Config pose;
  ObstacleMotionConfig motion;
};

struct AuvShapeConfig {
  std::string type = "capsule";  // capsule (axis along body x) | box
  double radius_m = 0.1;
  double length_m = 1.33;       // capsule: tip to tip
  Vec3 size{1.33, 0.19, 0.19};  // box: edge lengths
};

struct AuvStartConfig {
  Vec3 position{0, 0, -30};
  double yaw_deg = 0.0;
  double pitch_deg = 0.0;
  double speed_mps = 0.0;  // initial surge speed (and speed set-point): a mission already under way
  bool sample = false;     // true: uniform in [region_min, region_max] and yaw in [-180, 180)
  Vec3 region_min{0, 0, 0};
  Vec3 region_max{0, 0, 0};
};

struct AuvConfig {
  double mass_kg = 30.48;
  Vec3 inertia_kgm2{0.177, 3.45, 3.45};
  Vec3 added_mass_kg{0.93, 35.5, 35.5};             // body x, y, z (magnitudes of X_udot, Y_vdot, Z_wdot)
  Vec3 linear_damping_nspm{2.0, 10.0, 10.0};        // N per (m/s), body axes
  Vec3 quadratic_damping_kgpm{1.62, 131.0, 131.0};  // N per (m/s)^2, body axes
  double max_thrust_n = 12.0;
  double max_reverse_thrust_n = 6.0;
  double max_speed_mps = 2.0;
  double max_accel_mps2 = 0.4;
  double max_brake_mps2 = 0.8;
  double speed_gain_per_s = 2.0;  // surge autopilot: thrust = drag(u_sp) + gain m_eff (u_sp - u)
  double max_yaw_rate_dps = 25.0;
  double max_pitch_rate_dps = 15.0;
  double max_pitch_deg = 40.0;
  double attitude_time_constant_s = 0.5;  // first-order lag of the attitude rate loop
  std::string buoyancy = "neutral";       // neutral (zero net weight) | gravity (weight and buoyancy)
  double buoyancy_n = 306.0;              // buoyancy with mode gravity
  AuvShapeConfig shape;
  double capture_radius_m = 5.0;
  AuvStartConfig start;
};

struct TargetMotionConfig {
  std::string type = "random_waypoint";  // random_waypoint | constant_velocity | evasive
  double speed_mps = 0.4;
  double turn_rate_dps = 10.0;    // constant_velocity: the largest random turn rate
  double turn_interval_s = 20.0;  // constant_velocity: mean time between turn-rate changes
  double evade_radius_m = 25.0;   // evasive: flee when the AUV is closer than this
  double evade_speed_mps = 0.8;
};

struct TargetsConfig {
  int count = 3;
  double radius_m = 0.5;  // keeps targets this far (plus margin) from obstacles
  Vec3 spawn_min{-120, -120, -50};
  Vec3 spawn_max{120, 120, -15};
  double min_start_distance_m = 60.0;  // from the AUV's start
  double clearance_margin_m = 2.0;
  TargetMotionConfig motion;
};

struct OuConfig {
  double time_constant_s = 300.0;  // mean reversion time of each weight
  double sigma_mps = 0.02;         // stationary standard deviation of each weight
};

struct CurrentConfig {
  bool enabled = true;
  std::vector<Vec3> centres;  // RBF centres mu_l; empty: a grid of grid_counts over the workspace
  Vec3 grid_counts{3, 3, 2};
  std::vector<double> scales_m;         // lambda_l per centre; empty: the grid spacing
  Vec3 mean_flow_mps{0.04, 0.02, 0.0};  // mean of each centre's weight triple
  OuConfig ou;
};

struct VehicleNoiseConfig {
  double sigma0 = 0.3;
  double v0_mps = 1.5;
  double alpha_v = 1.5;
  double density = 1.0;
  double rho0 = 1.0;
  double alpha_rho = 1.0;
};
struct BiologicalNoiseConfig {
  double alpha = 1.7;   // impulsiveness, (1, 2]
  double gamma = 0.05;  // scale
};
struct GeologicalNoiseConfig {
  double beta = 1.0;   // PSD ~ omega^-beta, (0, 2]
  double sigma = 0.1;  // scale of the white excitation
  int filter_length = 256;
};
struct TurbulenceNoiseConfig {
  double rho = 0.9;
  double sigma0 = 0.1;
  double u0_mps = 0.2;
  double alpha_u = 1.0;
  double u_min_mps = 0.02;  // floor of the intensity indicator (the local current speed)
};
struct NoiseConfig {
  bool enabled = true;
  VehicleNoiseConfig vehicle;
  BiologicalNoiseConfig biological;
  GeologicalNoiseConfig geological;
  TurbulenceNoiseConfig turbulence;
  double sensing_gain_m = 1.0;    // metres of range error per unit of the acoustic noise n(t)
  double actuation_gain_n = 2.0;  // newtons of f_d per unit of summed noise
  double clip = 5.0;              // each summed noise channel is clipped to +-clip (alpha-stable tails)
};

struct SensingConfig {
  double range_m = 40.0;         // obstacles and seabed are sensed within this distance
  double target_range_m = 60.0;  // scale of target relative positions in the observation
};

struct ObservationConfig {
  int preset = 36;  // 9 | 18 | 27 | 36
};

struct RewardConfig {
  double alpha_d = 1.0;    // per metre of approach
  double alpha_g = 50.0;   // per target captured
  double alpha_c = 100.0;  // on collision
  double alpha_b = 100.0;  // on leaving the workspace
};

struct EpisodeConfig {
  double dt_s = 0.5;          // decision step
  double physics_dt_s = 0.1;  // Bullet sub-step
  int max_steps = 800;
  std::uint64_t seed = 1;
};

/// Which agent a scene or experiment runs by default, and its parameters (checked against the agent's
/// declared parameters when it is created). The command line's --agent wins over `name`.
struct AgentConfig {
  std::string name = "greedy";
  std::vector<ParamValue> params;
};

/// The execution layer's fallback supervisor (off by default for training comparisons).
struct SupervisorConfig {
  bool enabled = false;
  std::string planner = "rrtconnect";
  double margin_m = 1.5;   // clearance the predicted hull must keep
  double horizon_s = 8.0;  // backup horizon: stopping, turning away and settling (docs/supervisor.md)
  double plan_time_s = 0.05;
};

struct CollisionConfig {
  std::string backend = "fcl";  // fcl (built in) or a collision-backend plugin alias (bullet)
};

struct SceneConfig {
  std::string name = "unnamed";
  std::string description;
  std::string source_file;  // set by the loader (not a key)
  WorkspaceConfig workspace;
  SeabedConfig seabed;
  std::vector<ObstacleConfig> obstacles;
  AuvConfig auv;
  TargetsConfig targets;
  CurrentConfig current;
  NoiseConfig noise;
  SensingConfig sensing;
  ObservationConfig observation;
  RewardConfig reward;
  EpisodeConfig episode;
  CollisionConfig collision;
  AgentConfig agent;
  SupervisorConfig supervisor;
};

// --- descriptions ----------------------------------------------------------------------------------
inline constexpr double kInf = std::numeric_limits<double>::infinity();

template <class V>
void describe(V& v, Pose3Config& c) {
  v.field("position", c.position, {.unit = "m", .doc = "position in the world frame"});
  v.field("rpy_deg", c.rpy_deg, {.min = -360, .max = 360, .unit = "deg", .doc = "roll, pitch, yaw"});
}

template <class V>
void describe(V& v, WorkspaceConfig& c) {
  v.field("min", c.min, {.unit = "m", .doc = "lower corner", .required = true});
  v.field("max", c.max, {.unit = "m", .doc = "upper corner", .required = true});
  v.check((c.max - c.min).minCoeff() > 0, "max", "must exceed min on every axis");
}

template <class V>
void describe(V& v, SeabedConfig& c) {
  v.field("mesh", c.mesh, {.doc = "terrain mesh (Wavefront OBJ or STL)", .path = true, .at = &c.mesh_at});
  v.field("scale", c.scale, {.min = 0, .exclusive_min = true});
  v.section("pose", c.pose);
  v.field("tile_size_m", c.tile_size_m,
          {.min = 1,
           .max = 1e4,
           .unit = "m",
           .doc = "edge of the x-y tiles the seabed is cut into for distance queries"});
}

template <class V>
void describe(V& v, ObstacleMotionConfig& c) {
  v.field("type", c.type, {.choices = {"static", "drift", "waypoints"}});
  if (c.type == "drift") v.field("velocity_mps", c.velocity_mps, {.min = -5, .max = 5, .unit = "m/s"});
  if (c.type == "waypoints") {
    v.field("waypoints", c.waypoints, {.unit = "m", .required = true});
    v.field("speed_mps", c.speed_mps, {.min = 0, .max = 5, .unit = "m/s", .exclusive_min = true});
    v.check(c.waypoints.size() >= 2, "waypoints", "needs at least 2 points");
  }
}

template <class V>
void describe(V& v, ObstacleConfig& c) {
  v.field("name", c.name, {.doc = "name in logs and golden files"});
  v.field("type", c.type,
          {.doc = "mesh needs mesh/scale; box size; sphere radius_m; cylinder radius_m, length_m (axis z)",
           .choices = {"mesh", "box", "sphere", "cylinder"},
           .required = true});
  if (c.type == "mesh") {
    v.field("mesh", c.mesh, {.required = true, .path = true, .at = &c.mesh_at});
    v.field("scale", c.scale, {.min = 0, .exclusive_min = true});
  }
  if (c.type == "box") v.field("size", c.size, {.min = 0, .unit = "m", .exclusive_min = true});
  if (c.type == "sphere" || c.type == "cylinder")
    v.field("radius_m", c.radius_m, {.min = 0, .max = 1e3, .unit = "m", .exclusive_min = true});
  if (c.type == "cylinder")
    v.field("length_m", c.length_m, {.min = 0, .max = 1e4, .unit = "m", .exclusive_min = true});
  v.section("pose", c.pose);
  v.section("motion", c.motion);
}

template <class V>
void describe(V& v, AuvShapeConfig& c) {
  v.field("type", c.type, {.choices = {"capsule", "box"}});
  if (c.type == "capsule") {
    v.field("radius_m", c.radius_m, {.min = 0.01, .max = 5, .unit = "m"});
    v.field("length_m", c.length_m, {.min = 0.05, .max = 20, .unit = "m"});
    v.check(c.length_m > 2 * c.radius_m, "length_m", "must exceed twice the radius");
  } else {
    v.field("size", c.size, {.min = 0.01, .max = 20, .unit = "m"});
  }
}

template <class V>
void describe(V& v, AuvStartConfig& c) {
  v.field("position", c.position, {.unit = "m"});
  v.field("yaw_deg", c.yaw_deg, {.min = -360, .max = 360, .unit = "deg"});
  v.field("pitch_deg", c.pitch_deg, {.min = -60, .max = 60, .unit = "deg"});
  v.field("speed_mps", c.speed_mps,
          {.min = 0, .max = 20, .unit = "m/s", .doc = "initial surge speed and set-point"});
  v.field("sample", c.sample, {.doc = "sample the start uniformly in [region_min, region_max]"});
  if (c.sample) {
    v.field("region_min", c.region_min, {.unit = "m", .required = true});
    v.field("region_max", c.region_max, {.unit = "m", .required = true});
    v.check((c.region_max - c.region_min).minCoeff() >= 0, "region_max", "must not be below region_min");
  }
}

template <class V>
void describe(V& v, AuvConfig& c) {
  v.field("mass_kg", c.mass_kg,
          {.min = 0.1, .max = 1e5, .unit = "kg", .doc = "dry mass m (Bullet body mass)"});
  v.field("inertia_kgm2", c.inertia_kgm2, {.min = 0, .unit = "kg m^2", .exclusive_min = true});
  v.field("added_mass_kg", c.added_mass_kg,
          {.min = 0, .max = 1e5, .unit = "kg", .doc = "added mass per body axis x, y, z"});
  v.field(
      "linear_damping_nspm", c.linear_damping_nspm,
      {.min = 0, .max = 1e5, .unit = "N s/m", .doc = "D_l per body axis, on the velocity through the water"});
  v.field("quadratic_damping_kgpm", c.quadratic_damping_kgpm,
          {.min = 0, .max = 1e5, .unit = "kg/m", .doc = "D_q per body axis"});
  v.field("max_thrust_n", c.max_thrust_n, {.min = 0, .max = 1e5, .unit = "N", .exclusive_min = true});
  v.field("max_reverse_thrust_n", c.max_reverse_thrust_n, {.min = 0, .max = 1e5, .unit = "N"});
  v.field("max_speed_mps", c.max_speed_mps, {.min = 0, .max = 20, .unit = "m/s", .exclusive_min = true});
  v.field("max_accel_mps2", c.max_accel_mps2, {.min = 0, .max = 20, .unit = "m/s^2", .exclusive_min = true});
  v.field("max_brake_mps2", c.max_brake_mps2, {.min = 0, .max = 20, .unit = "m/s^2", .exclusive_min = true});
  v.field("speed_gain_per_s", c.speed_gain_per_s, {.min = 0, .max = 100, .unit = "1/s"});
  v.field("max_yaw_rate_dps", c.max_yaw_rate_dps,
          {.min = 0, .max = 360, .unit = "deg/s", .exclusive_min = true});
  v.field("max_pitch_rate_dps", c.max_pitch_rate_dps,
          {.min = 0, .max = 360, .unit = "deg/s", .exclusive_min = true});
  v.field("max_pitch_deg", c.max_pitch_deg, {.min = 0, .max = 89, .unit = "deg"});
  v.field("attitude_time_constant_s", c.attitude_time_constant_s, {.min = 0, .max = 100, .unit = "s"});
  v.field("buoyancy", c.buoyancy, {.choices = {"neutral", "gravity"}});
  if (c.buoyancy == "gravity") v.field("buoyancy_n", c.buoyancy_n, {.min = 0, .max = 1e6, .unit = "N"});
  v.section("shape", c.shape);
  v.field("capture_radius_m", c.capture_radius_m,
          {.min = 0,
           .max = 1e3,
           .unit = "m",
           .doc = "a target closer than this is captured",
           .exclusive_min = true});
  v.section("start", c.start);
}

template <class V>
void describe(V& v, TargetMotionConfig& c) {
  v.field("type", c.type, {.choices = {"random_waypoint", "constant_velocity", "evasive"}});
  v.field("speed_mps", c.speed_mps, {.min = 0, .max = 10, .unit = "m/s"});
  if (c.type == "constant_velocity") {
    v.field("turn_rate_dps", c.turn_rate_dps, {.min = 0, .max = 180, .unit = "deg/s"});
    v.field("turn_interval_s", c.turn_interval_s, {.min = 0, .max = 1e4, .unit = "s", .exclusive_min = true});
  }
  if (c.type == "evasive") {
    v.field("evade_radius_m", c.evade_radius_m, {.min = 0, .max = 1e4, .unit = "m"});
    v.field("evade_speed_mps", c.evade_speed_mps, {.min = 0, .max = 10, .unit = "m/s"});
  }
}

template <class V>
void describe(V& v, TargetsConfig& c) {
  v.field("count", c.count, {.min = 1, .max = 16, .doc = "targets to capture"});
  v.field("radius_m", c.radius_m, {.min = 0, .max = 100, .unit = "m"});
  v.field("spawn_min", c.spawn_min, {.unit = "m"});
  v.field("spawn_max", c.spawn_max, {.unit = "m"});
  v.check((c.spawn_max - c.spawn_min).minCoeff() >= 0, "spawn_max", "must not be below spawn_min");
  v.field("min_start_distance_m", c.min_start_distance_m, {.min = 0, .max = 1e4, .unit = "m"});
  v.field("clearance_margin_m", c.clearance_margin_m, {.min = 0, .max = 100, .unit = "m"});
  v.section("motion", c.motion);
}

template <class V>
void describe(V& v, OuConfig& c) {
  v.field("time_constant_s", c.time_constant_s, {.min = 0, .max = 1e7, .unit = "s", .exclusive_min = true});
  v.field("sigma_mps", c.sigma_mps, {.min = 0, .max = 5, .unit = "m/s"});
}

template <class V>
void describe(V& v, CurrentConfig& c) {
  v.field("enabled", c.enabled, {.doc = "currents are on by default"});
  v.field("centres", c.centres, {.unit = "m", .doc = "RBF centres mu_l (Eq. 1); empty: a grid"});
  v.field("grid_counts", c.grid_counts,
          {.min = 1, .max = 20, .doc = "centres per axis when centres is empty"});
  v.field("scales_m", c.scales_m,
          {.min = 0,
           .unit = "m",
           .doc = "lambda_l: one value, or one per centre; empty: the grid spacing",
           .exclusive_min = true});
  v.check(c.scales_m.empty() || c.centres.empty() || c.scales_m.size() == c.centres.size() ||
              c.scales_m.size() == 1,
          "scales_m", "must have one entry, or one per centre");
  v.field("mean_flow_mps", c.mean_flow_mps,
          {.min = -5, .max = 5, .unit = "m/s", .doc = "mean of every centre's weight triple theta_l"});
  v.section("ou", c.ou);
}

template <class V>
void describe(V& v, VehicleNoiseConfig& c) {
  v.field("sigma0", c.sigma0, {.min = 0, .max = 100});
  v.field("v0_mps", c.v0_mps, {.min = 0, .max = 100, .unit = "m/s", .exclusive_min = true});
  v.field("alpha_v", c.alpha_v, {.min = 0, .max = 10, .exclusive_min = true});
  v.field("density", c.density, {.min = 0, .max = 1e6});
  v.field("rho0", c.rho0, {.min = 0, .max = 1e6, .exclusive_min = true});
  v.field("alpha_rho", c.alpha_rho, {.min = 0, .max = 10, .exclusive_min = true});
}
template <class V>
void describe(V& v, BiologicalNoiseConfig& c) {
  v.field("alpha", c.alpha, {.min = 1, .max = 2, .exclusive_min = true});
  v.field("gamma", c.gamma, {.min = 0, .max = 100, .exclusive_min = true});
}
template <class V>
void describe(V& v, GeologicalNoiseConfig& c) {
  v.field("beta", c.beta, {.min = 0, .max = 2, .exclusive_min = true});
  v.field("sigma", c.sigma, {.min = 0, .max = 100});
  v.field("filter_length", c.filter_length, {.min = 8, .max = 65536});
}
template <class V>
void describe(V& v, TurbulenceNoiseConfig& c) {
  v.field("rho", c.rho, {.min = -0.999, .max = 0.999});
  v.field("sigma0", c.sigma0, {.min = 0, .max = 100});
  v.field("u0_mps", c.u0_mps, {.min = 0, .max = 100, .unit = "m/s", .exclusive_min = true});
  v.field("alpha_u", c.alpha_u, {.min = 0, .max = 10, .exclusive_min = true});
  v.field("u_min_mps", c.u_min_mps, {.min = 0, .max = 100, .unit = "m/s"});
}
template <class V>
void describe(V& v, NoiseConfig& c) {
  v.field("enabled", c.enabled);
  v.section("vehicle", c.vehicle);
  v.section("biological", c.biological);
  v.section("geological", c.geological);
  v.section("turbulence", c.turbulence);
  v.field(
      "sensing_gain_m", c.sensing_gain_m,
      {.min = 0, .max = 100, .unit = "m", .doc = "range error of every sensed distance per unit of n(t)"});
  v.field("actuation_gain_n", c.actuation_gain_n,
          {.min = 0, .max = 1e4, .unit = "N", .doc = "disturbance force per unit of each actuation channel"});
  v.field("clip", c.clip, {.min = 0, .max = 1e6, .exclusive_min = true});
}

template <class V>
void describe(V& v, SensingConfig& c) {
  v.field("range_m", c.range_m,
          {.min = 1, .max = 1e4, .unit = "m", .doc = "obstacles and seabed are sensed within this distance"});
  v.field(
      "target_range_m", c.target_range_m,
      {.min = 1,
       .max = 1e5,
       .unit = "m",
       .doc = "scale of target positions in the observation (offsets clip at +-scale, keeping their sign)"});
}

template <class V>
void describe(V& v, ObservationConfig& c) {
  v.field("preset", c.preset, {.min = 9, .max = 36, .doc = "9, 18, 27 or 36 features (docs/observation.md)"});
  v.check(c.preset == 9 || c.preset == 18 || c.preset == 27 || c.preset == 36, "preset",
          "must be 9, 18, 27 or 36");
}

template <class V>
void describe(V& v, RewardConfig& c) {
  v.field("alpha_d", c.alpha_d, {.min = 0, .max = 1e6});
  v.field("alpha_g", c.alpha_g, {.min = 0, .max = 1e6});
  v.field("alpha_c", c.alpha_c, {.min = 0, .max = 1e6});
  v.field("alpha_b", c.alpha_b, {.min = 0, .max = 1e6});
}

template <class V>
void describe(V& v, EpisodeConfig& c) {
  v.field("dt_s", c.dt_s, {.min = 0.001, .max = 10, .unit = "s", .doc = "decision step"});
  v.field("physics_dt_s", c.physics_dt_s, {.min = 0.0001, .max = 1, .unit = "s", .doc = "Bullet sub-step"});
  v.check(c.physics_dt_s <= c.dt_s, "physics_dt_s", "must not exceed dt_s");
  v.field("max_steps", c.max_steps, {.min = 1, .max = 10000000, .doc = "T_max, steps per episode"});
  v.field("seed", c.seed, {.doc = "default seed (the command line's --seed wins)"});
}

template <class V>
void describe(V& v, AgentConfig& c) {
  v.field("name", c.name, {.doc = "built-in agent or plugin alias (auvlab plugins lists them)"});
  v.field("params", c.params, {.doc = "the agent's declared parameters"});
}

template <class V>
void describe(V& v, SupervisorConfig& c) {
  v.field("enabled", c.enabled,
          {.doc = "on for deployment runs; --supervisor PLANNER turns it on for one run"});
  v.field("planner", c.planner, {.doc = "planner alias for escape plans"});
  v.field("margin_m", c.margin_m,
          {.min = 0, .max = 100, .unit = "m", .doc = "clearance the predicted hull must keep"});
  v.field("horizon_s", c.horizon_s,
          {.min = 0,
           .max = 120,
           .unit = "s",
           .doc = "horizon over which a backup must keep the inflated hull clear after an accepted action",
           .exclusive_min = true});
  v.field("plan_time_s", c.plan_time_s,
          {.min = 0.001, .max = 60, .unit = "s", .doc = "time budget of an escape plan"});
}

template <class V>
void describe(V& v, CollisionConfig& c) {
  v.field("backend", c.backend,
          {.doc = "collision backend: fcl (built in) or a plugin alias such as bullet"});
}

template <class V>
void describe(V& v, SceneConfig& c) {
  v.field("name", c.name);
  v.field("description", c.description);
  v.section("workspace", c.workspace);
  v.section("seabed", c.seabed);
  v.list("obstacles", c.obstacles);
  v.section("auv", c.auv);
  v.section("targets", c.targets);
  v.section("current", c.current);
  v.section("noise", c.noise);
  v.section("sensing", c.sensing);
  v.section("observation", c.observation);
  v.section("reward", c.reward);
  v.section("episode", c.episode);
  v.section("collision", c.collision);
  v.section("agent", c.agent);
  v.section("supervisor", c.supervisor);
  // Checks across sections, reported at the section that holds the offending value.
  auto inside = [&](const Vec3& p) {
    return (p.array() >= c.workspace.min.array()).all() && (p.array() <= c.workspace.max.array()).all();
  };
  v.check(c.auv.start.sample || inside(c.auv.start.position), "auv",
          "start.position lies outside the workspace");
  v.check(!c.auv.start.sample || (inside(c.auv.start.region_min) && inside(c.auv.start.region_max)), "auv",
          "start.region_min/region_max must lie inside the workspace");
  v.check(inside(c.targets.spawn_min) && inside(c.targets.spawn_max), "targets",
          "spawn_min/spawn_max must lie inside the workspace");
}

}  // namespace auvlab
