#pragma once
// The scene file's content as plain structs: everything about an experiment's world and task. The
// world layer includes only this header; the schema that reads and writes these structs from YAML is
// scene/scene_config.h (one describe() per struct; docs/scenes.md explains the keys with examples).
// Units are SI; positions are in the world frame W (ENU, z up); angles in scene files are degrees.
//
// Thread safety: value types.

#include <cstdint>
#include <string>
#include <vector>

#include "auvlab/common/enum_names.h"
#include "auvlab/common/error.h"
#include "auvlab/common/math.h"
#include "auvlab/config/params.h"

namespace auvlab {

enum class ObstacleMotionType { Static, Drift, Waypoints };
enum class ObstacleType { Mesh, Box, Sphere, Cylinder };
enum class HullShape { Capsule, Box };
enum class Buoyancy { Neutral, Gravity };
enum class TargetMotionType { RandomWaypoint, ConstantVelocity, Evasive };

inline const EnumNames<ObstacleMotionType>& obstacleMotionNames() {
  static const EnumNames<ObstacleMotionType> names = {{"static", ObstacleMotionType::Static},
                                                      {"drift", ObstacleMotionType::Drift},
                                                      {"waypoints", ObstacleMotionType::Waypoints}};
  return names;
}
inline const EnumNames<ObstacleType>& obstacleTypeNames() {
  static const EnumNames<ObstacleType> names = {{"mesh", ObstacleType::Mesh},
                                                {"box", ObstacleType::Box},
                                                {"sphere", ObstacleType::Sphere},
                                                {"cylinder", ObstacleType::Cylinder}};
  return names;
}
inline const EnumNames<HullShape>& hullShapeNames() {
  static const EnumNames<HullShape> names = {{"capsule", HullShape::Capsule}, {"box", HullShape::Box}};
  return names;
}
inline const EnumNames<Buoyancy>& buoyancyNames() {
  static const EnumNames<Buoyancy> names = {{"neutral", Buoyancy::Neutral}, {"gravity", Buoyancy::Gravity}};
  return names;
}
inline const EnumNames<TargetMotionType>& targetMotionNames() {
  static const EnumNames<TargetMotionType> names = {{"random_waypoint", TargetMotionType::RandomWaypoint},
                                                    {"constant_velocity", TargetMotionType::ConstantVelocity},
                                                    {"evasive", TargetMotionType::Evasive}};
  return names;
}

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
  ObstacleMotionType type = ObstacleMotionType::Static;
  Vec3 velocity_mps = Vec3::Zero();  // drift: constant velocity, reflected at the workspace bounds
  std::vector<Vec3> waypoints;       // waypoints: positions visited in a loop
  double speed_mps = 0.2;
};

struct ObstacleConfig {
  std::string name;
  ObstacleType type = ObstacleType::Box;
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
  HullShape type = HullShape::Capsule;  // capsule: axis along body x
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
  Buoyancy buoyancy = Buoyancy::Neutral;  // neutral: zero net weight; gravity: weight and buoyancy
  double buoyancy_n = 306.0;              // buoyancy with mode gravity
  AuvShapeConfig shape;
  double capture_radius_m = 5.0;
  AuvStartConfig start;
};

struct TargetMotionConfig {
  TargetMotionType type = TargetMotionType::RandomWaypoint;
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

}  // namespace auvlab
