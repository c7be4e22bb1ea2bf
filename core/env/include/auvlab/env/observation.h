#pragma once
// The embodied perception layer (Sec. 4, Sec. 5.1 Step 2): it turns what the vehicle senses into the
// normalized observation s = [s_sp; s_mot; s_bar; s_noise], every feature in [0, 1], and tells learners
// where each sub-vector starts so they can split it. docs/observation.md lists every feature, its
// bounds and the four presets (9, 18, 27, 36 features).

#include <array>
#include <string>
#include <vector>

#include "auvlab/common/math.h"

namespace auvlab {

enum class FeatureGroup { Space = 0, Motion = 1, Barrier = 2, Noise = 3 };
inline constexpr int kFeatureGroups = 4;
const char* groupName(FeatureGroup g);

enum class Feature {
  // space: s_sp
  AuvX,
  AuvY,
  AuvZ,
  T1Bx,
  T1By,
  T1Bz,
  T1Dist,
  T2Bx,
  T2By,
  T2Bz,
  T2Dist,
  CapturedFraction,
  // motion: s_mot
  Speed,
  VBx,
  VBy,
  VBz,
  SinYaw,
  CosYaw,
  SinPitch,
  CosPitch,
  TimeRatio,
  // barrier: s_bar
  CurrentBx,
  CurrentBy,
  CurrentBz,
  O1Bx,
  O1By,
  O1Bz,
  O1Dist,
  O2Bx,
  O2By,
  O2Bz,
  O2Dist,
  SeabedDist,
  // noise: s_noise
  NoiseVeh,
  NoiseBio,
  NoiseGeo,
  NoiseTurb,
};

struct FeatureInfo {
  Feature id;
  FeatureGroup group;
  const char* name;
  const char* meaning;  // what is measured and how it maps to [0, 1]
};
const FeatureInfo& featureInfo(Feature f);
const std::vector<FeatureInfo>& allFeatures();

/// The feature list of an observation, grouped in the order space, motion, barrier, noise.
struct ObservationLayout {
  std::vector<Feature> features;
  std::array<int, kFeatureGroups> offset{};
  std::array<int, kFeatureGroups> size{};
  int dim() const { return static_cast<int>(features.size()); }
  std::vector<std::string> names() const;
};

/// Layout of preset 9, 18, 27 or 36 (throws std::invalid_argument otherwise).
ObservationLayout presetLayout(int preset);

/// Everything the perception layer reads, already in the body frame where it matters. Positions of
/// targets and obstacles are as sensed (with sensing noise).
struct PerceptionInput {
  Vec3 p_W = Vec3::Zero();
  Vec3 v_B = Vec3::Zero();
  double speed = 0.0;
  double yaw = 0.0, pitch = 0.0;
  double time_ratio = 0.0;
  std::array<Vec3, 2> target_B{Vec3::Zero(), Vec3::Zero()};  // k-th nearest uncaptured target, relative
  std::array<bool, 2> target_valid{false, false};
  double captured_fraction = 0.0;
  Vec3 current_B = Vec3::Zero();
  std::array<Vec3, 2> obstacle_B{Vec3::Zero(), Vec3::Zero()};  // nearest point of k-th nearest obstacle
  std::array<double, 2> obstacle_distance{0.0, 0.0};
  std::array<bool, 2> obstacle_valid{false, false};
  double seabed_distance = 0.0;
  bool seabed_valid = false;
  std::array<double, 4> noise{};  // n_veh, n_bio, n_geo, n_turb
};

/// Scales that map physical values to [0, 1] (documented in docs/observation.md).
struct FeatureScales {
  Vec3 workspace_min = Vec3::Zero(), workspace_max = Vec3::Ones();
  double target_range_m = 60.0;
  double sensing_range_m = 40.0;
  double speed_mps = 3.0;  // 1.5 x the vehicle's top speed
  double current_mps = 1.0;
  std::array<double, 4> noise{1, 1, 1, 1};  // each source's own standard scale
};

/// Writes the observation for `layout` into out[0 .. layout.dim()).
void buildObservation(const ObservationLayout& layout, const FeatureScales& scales, const PerceptionInput& in,
                      double* out);

}  // namespace auvlab
