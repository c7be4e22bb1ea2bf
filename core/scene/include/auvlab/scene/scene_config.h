#pragma once
// The scene schema: each scene struct (scene/scene_types.h) lists its fields once in describe() (see
// config/schema.h), which reads them from YAML with FILE:LINE:COL errors, writes the resolved
// configuration and generates the key reference; docs/scenes.md explains them with examples.

#include <limits>

#include "auvlab/config/schema.h"
#include "auvlab/scene/scene_types.h"

namespace auvlab {

// --- descriptions ----------------------------------------------------------------------------------
inline constexpr double kInf = std::numeric_limits<double>::infinity();

template <class V>
void describe(V& v, Pose3Config& c) {
  v.field("position", c.position, {.unit = "m", .doc = "position in the world frame"});
  v.field("rpy_deg", c.rpy_deg, {.min = -360, .max = 360, .unit = "deg", .doc = "roll, pitch, yaw"});
}

template <class V>
void describe(V& v, WorkspaceConfig& c) {
  v.field("min", c.min, {.min = -1e6, .max = 1e6, .unit = "m", .doc = "lower corner", .required = true});
  v.field("max", c.max, {.min = -1e6, .max = 1e6, .unit = "m", .doc = "upper corner", .required = true});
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
  enumField(v, "type", c.type, obstacleMotionNames());
  if (c.type == ObstacleMotionType::Drift)
    v.field("velocity_mps", c.velocity_mps, {.min = -5, .max = 5, .unit = "m/s"});
  if (c.type == ObstacleMotionType::Waypoints) {
    v.field("waypoints", c.waypoints, {.unit = "m", .required = true});
    v.field("speed_mps", c.speed_mps, {.min = 0, .max = 5, .unit = "m/s", .exclusive_min = true});
    v.check(c.waypoints.size() >= 2, "waypoints", "needs at least 2 points");
  }
}

template <class V>
void describe(V& v, ObstacleConfig& c) {
  v.field("name", c.name, {.doc = "name in logs and golden files"});
  enumField(v, "type", c.type, obstacleTypeNames(),
            {.doc = "mesh needs mesh/scale; box size; sphere radius_m; cylinder radius_m, length_m (axis z)",
             .required = true});
  if (c.type == ObstacleType::Mesh) {
    v.field("mesh", c.mesh, {.required = true, .path = true, .at = &c.mesh_at});
    v.field("scale", c.scale, {.min = 0, .exclusive_min = true});
  }
  if (c.type == ObstacleType::Box) v.field("size", c.size, {.min = 0, .unit = "m", .exclusive_min = true});
  if (c.type == ObstacleType::Sphere || c.type == ObstacleType::Cylinder)
    v.field("radius_m", c.radius_m, {.min = 0, .max = 1e3, .unit = "m", .exclusive_min = true});
  if (c.type == ObstacleType::Cylinder)
    v.field("length_m", c.length_m, {.min = 0, .max = 1e4, .unit = "m", .exclusive_min = true});
  v.section("pose", c.pose);
  v.section("motion", c.motion);
}

template <class V>
void describe(V& v, AuvShapeConfig& c) {
  enumField(v, "type", c.type, hullShapeNames());
  if (c.type == HullShape::Capsule) {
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
  enumField(v, "buoyancy", c.buoyancy, buoyancyNames());
  if (c.buoyancy == Buoyancy::Gravity)
    v.field("buoyancy_n", c.buoyancy_n, {.min = 0, .max = 1e6, .unit = "N"});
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
  enumField(v, "type", c.type, targetMotionNames());
  v.field("speed_mps", c.speed_mps, {.min = 0, .max = 10, .unit = "m/s"});
  if (c.type == TargetMotionType::ConstantVelocity) {
    v.field("turn_rate_dps", c.turn_rate_dps, {.min = 0, .max = 180, .unit = "deg/s"});
    v.field("turn_interval_s", c.turn_interval_s, {.min = 0, .max = 1e4, .unit = "s", .exclusive_min = true});
  }
  if (c.type == TargetMotionType::Evasive) {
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
