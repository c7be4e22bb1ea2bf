#include "auvlab/env/observation.h"

#include <cmath>
#include <stdexcept>

namespace auvlab {

const char* groupName(FeatureGroup g) {
  switch (g) {
    case FeatureGroup::Space:
      return "s_sp";
    case FeatureGroup::Motion:
      return "s_mot";
    case FeatureGroup::Barrier:
      return "s_bar";
    case FeatureGroup::Noise:
      return "s_noise";
  }
  return "?";
}

const std::vector<FeatureInfo>& allFeatures() {
  using F = Feature;
  using G = FeatureGroup;
  static const std::vector<FeatureInfo> table = {
      {F::AuvX, G::Space, "auv_x", "AUV x in the workspace, (x - min) / (max - min)"},
      {F::AuvY, G::Space, "auv_y", "AUV y in the workspace"},
      {F::AuvZ, G::Space, "auv_z", "AUV z (depth) in the workspace"},
      {F::T1Bx, G::Space, "tgt1_bx", "nearest uncaptured target, body x, 0.5 + 0.5 x / target_range"},
      {F::T1By, G::Space, "tgt1_by", "nearest uncaptured target, body y"},
      {F::T1Bz, G::Space, "tgt1_bz", "nearest uncaptured target, body z"},
      {F::T1Dist, G::Space, "tgt1_dist", "distance to it / target_range (1: none left)"},
      {F::T2Bx, G::Space, "tgt2_bx", "second nearest uncaptured target, body x"},
      {F::T2By, G::Space, "tgt2_by", "second nearest uncaptured target, body y"},
      {F::T2Bz, G::Space, "tgt2_bz", "second nearest uncaptured target, body z"},
      {F::T2Dist, G::Space, "tgt2_dist", "distance to it / target_range (1: none)"},
      {F::CapturedFraction, G::Space, "captured_frac", "targets captured / targets (capture indicator)"},
      {F::Speed, G::Motion, "speed", "inertial speed / (1.5 max_speed)"},
      {F::VBx, G::Motion, "v_bx", "inertial velocity, body x, 0.5 + 0.5 v / (1.5 max_speed)"},
      {F::VBy, G::Motion, "v_by", "inertial velocity, body y"},
      {F::VBz, G::Motion, "v_bz", "inertial velocity, body z"},
      {F::SinYaw, G::Motion, "sin_yaw", "(sin(yaw) + 1) / 2"},
      {F::CosYaw, G::Motion, "cos_yaw", "(cos(yaw) + 1) / 2"},
      {F::SinPitch, G::Motion, "sin_pitch", "(sin(pitch) + 1) / 2"},
      {F::CosPitch, G::Motion, "cos_pitch", "(cos(pitch) + 1) / 2"},
      {F::TimeRatio, G::Motion, "t_ratio", "step / max_steps"},
      {F::CurrentBx, G::Barrier, "current_bx", "local current v_c, body x, 0.5 + 0.5 v / 1 m/s"},
      {F::CurrentBy, G::Barrier, "current_by", "local current, body y"},
      {F::CurrentBz, G::Barrier, "current_bz", "local current, body z"},
      {F::O1Bx, G::Barrier, "obs1_bx", "nearest point of the nearest obstacle, body x, 0.5 + 0.5 x / range"},
      {F::O1By, G::Barrier, "obs1_by", "same, body y"},
      {F::O1Bz, G::Barrier, "obs1_bz", "same, body z"},
      {F::O1Dist, G::Barrier, "obs1_dist", "clearance to it / sensing range (1: none in range)"},
      {F::O2Bx, G::Barrier, "obs2_bx", "second nearest obstacle, body x"},
      {F::O2By, G::Barrier, "obs2_by", "second nearest obstacle, body y"},
      {F::O2Bz, G::Barrier, "obs2_bz", "second nearest obstacle, body z"},
      {F::O2Dist, G::Barrier, "obs2_dist", "clearance to it / sensing range (1: none)"},
      {F::SeabedDist, G::Barrier, "seabed_dist", "clearance to the seabed / sensing range (1: out of range)"},
      {F::NoiseVeh, G::Noise, "n_veh", "vehicle noise, 0.5 + 0.5 tanh(n / (2 sigma_veh0))"},
      {F::NoiseBio, G::Noise, "n_bio", "biological noise, 0.5 + 0.5 tanh(n / (2 gamma))"},
      {F::NoiseGeo, G::Noise, "n_geo", "geological noise, 0.5 + 0.5 tanh(n / (2 x its stationary std))"},
      {F::NoiseTurb, G::Noise, "n_turb",
       "turbulence noise, 0.5 + 0.5 tanh(n / (2 x its stationary std at U0))"},
  };
  return table;
}

const FeatureInfo& featureInfo(Feature f) {
  return allFeatures()[static_cast<std::size_t>(f)];
}

std::vector<std::string> ObservationLayout::names() const {
  std::vector<std::string> out;
  for (Feature f : features) out.emplace_back(featureInfo(f).name);
  return out;
}

ObservationLayout presetLayout(int preset) {
  using F = Feature;
  std::array<std::vector<Feature>, kFeatureGroups> groups;
  switch (preset) {
    case 9:
      groups = {{{F::T1Bx, F::T1By, F::T1Bz},
                 {F::Speed, F::TimeRatio},
                 {F::O1Dist, F::SeabedDist},
                 {F::NoiseVeh, F::NoiseTurb}}};
      break;
    case 18:
      groups = {{{F::T1Bx, F::T1By, F::T1Bz, F::T1Dist, F::CapturedFraction},
                 {F::VBx, F::VBy, F::VBz, F::TimeRatio},
                 {F::O1Bx, F::O1By, F::O1Bz, F::O1Dist, F::SeabedDist},
                 {F::NoiseVeh, F::NoiseBio, F::NoiseGeo, F::NoiseTurb}}};
      break;
    case 27:
      groups = {
          {{F::T1Bx, F::T1By, F::T1Bz, F::T1Dist, F::T2Bx, F::T2By, F::T2Bz, F::T2Dist, F::CapturedFraction},
           {F::VBx, F::VBy, F::VBz, F::SinPitch, F::TimeRatio},
           {F::CurrentBx, F::CurrentBy, F::CurrentBz, F::O1Bx, F::O1By, F::O1Bz, F::O1Dist, F::O2Dist,
            F::SeabedDist},
           {F::NoiseVeh, F::NoiseBio, F::NoiseGeo, F::NoiseTurb}}};
      break;
    case 36:
      groups = {{{F::AuvX, F::AuvY, F::AuvZ, F::T1Bx, F::T1By, F::T1Bz, F::T1Dist, F::T2Bx, F::T2By, F::T2Bz,
                  F::T2Dist, F::CapturedFraction},
                 {F::VBx, F::VBy, F::VBz, F::SinYaw, F::CosYaw, F::SinPitch, F::CosPitch, F::TimeRatio},
                 {F::CurrentBx, F::CurrentBy, F::CurrentBz, F::O1Bx, F::O1By, F::O1Bz, F::O1Dist, F::O2Bx,
                  F::O2By, F::O2Bz, F::O2Dist, F::SeabedDist},
                 {F::NoiseVeh, F::NoiseBio, F::NoiseGeo, F::NoiseTurb}}};
      break;
    default:
      throw std::invalid_argument("observation preset must be 9, 18, 27 or 36, got " +
                                  std::to_string(preset));
  }
  ObservationLayout layout;
  for (int g = 0; g < kFeatureGroups; ++g) {
    layout.offset[static_cast<std::size_t>(g)] = layout.dim();
    layout.size[static_cast<std::size_t>(g)] = static_cast<int>(groups[static_cast<std::size_t>(g)].size());
    for (Feature f : groups[static_cast<std::size_t>(g)]) layout.features.push_back(f);
  }
  return layout;
}

namespace {
double unitTanh(double x, double scale) {
  return 0.5 + 0.5 * std::tanh(x / scale);
}
double angleUnit(double trig) {
  return 0.5 * (trig + 1.0);
}
}  // namespace

// One case per feature of the 36: a table, not logic; split across functions it would read worse.
// NOLINTNEXTLINE(readability-function-size)
void buildObservation(const ObservationLayout& layout, const FeatureScales& s, const PerceptionInput& in,
                      double* out) {
  const double tr = s.target_range_m, sr = s.sensing_range_m;
  auto targetAxis = [&](int k, int axis) {
    return in.target_valid[k] ? signedToUnit(in.target_B[k][axis], tr) : 0.5;
  };
  auto targetDist = [&](int k) { return in.target_valid[k] ? toUnit(in.target_B[k].norm(), 0, tr) : 1.0; };
  auto obstacleAxis = [&](int k, int axis) {
    return in.obstacle_valid[k] ? signedToUnit(in.obstacle_B[k][axis], sr) : 0.5;
  };
  auto obstacleDist = [&](int k) {
    return in.obstacle_valid[k] ? toUnit(in.obstacle_distance[k], 0, sr) : 1.0;
  };

  for (int i = 0; i < layout.dim(); ++i) {
    double v = 0.0;
    switch (layout.features[static_cast<std::size_t>(i)]) {
      case Feature::AuvX:
        v = toUnit(in.p_W.x(), s.workspace_min.x(), s.workspace_max.x());
        break;
      case Feature::AuvY:
        v = toUnit(in.p_W.y(), s.workspace_min.y(), s.workspace_max.y());
        break;
      case Feature::AuvZ:
        v = toUnit(in.p_W.z(), s.workspace_min.z(), s.workspace_max.z());
        break;
      case Feature::T1Bx:
        v = targetAxis(0, 0);
        break;
      case Feature::T1By:
        v = targetAxis(0, 1);
        break;
      case Feature::T1Bz:
        v = targetAxis(0, 2);
        break;
      case Feature::T1Dist:
        v = targetDist(0);
        break;
      case Feature::T2Bx:
        v = targetAxis(1, 0);
        break;
      case Feature::T2By:
        v = targetAxis(1, 1);
        break;
      case Feature::T2Bz:
        v = targetAxis(1, 2);
        break;
      case Feature::T2Dist:
        v = targetDist(1);
        break;
      case Feature::CapturedFraction:
        v = std::clamp(in.captured_fraction, 0.0, 1.0);
        break;
      case Feature::Speed:
        v = toUnit(in.speed, 0, s.speed_mps);
        break;
      case Feature::VBx:
        v = signedToUnit(in.v_B.x(), s.speed_mps);
        break;
      case Feature::VBy:
        v = signedToUnit(in.v_B.y(), s.speed_mps);
        break;
      case Feature::VBz:
        v = signedToUnit(in.v_B.z(), s.speed_mps);
        break;
      case Feature::SinYaw:
        v = angleUnit(std::sin(in.yaw));
        break;
      case Feature::CosYaw:
        v = angleUnit(std::cos(in.yaw));
        break;
      case Feature::SinPitch:
        v = angleUnit(std::sin(in.pitch));
        break;
      case Feature::CosPitch:
        v = angleUnit(std::cos(in.pitch));
        break;
      case Feature::TimeRatio:
        v = std::clamp(in.time_ratio, 0.0, 1.0);
        break;
      case Feature::CurrentBx:
        v = signedToUnit(in.current_B.x(), s.current_mps);
        break;
      case Feature::CurrentBy:
        v = signedToUnit(in.current_B.y(), s.current_mps);
        break;
      case Feature::CurrentBz:
        v = signedToUnit(in.current_B.z(), s.current_mps);
        break;
      case Feature::O1Bx:
        v = obstacleAxis(0, 0);
        break;
      case Feature::O1By:
        v = obstacleAxis(0, 1);
        break;
      case Feature::O1Bz:
        v = obstacleAxis(0, 2);
        break;
      case Feature::O1Dist:
        v = obstacleDist(0);
        break;
      case Feature::O2Bx:
        v = obstacleAxis(1, 0);
        break;
      case Feature::O2By:
        v = obstacleAxis(1, 1);
        break;
      case Feature::O2Bz:
        v = obstacleAxis(1, 2);
        break;
      case Feature::O2Dist:
        v = obstacleDist(1);
        break;
      case Feature::SeabedDist:
        v = in.seabed_valid ? toUnit(in.seabed_distance, 0, sr) : 1.0;
        break;
      case Feature::NoiseVeh:
        v = unitTanh(in.noise[0], s.noise[0]);
        break;
      case Feature::NoiseBio:
        v = unitTanh(in.noise[1], s.noise[1]);
        break;
      case Feature::NoiseGeo:
        v = unitTanh(in.noise[2], s.noise[2]);
        break;
      case Feature::NoiseTurb:
        v = unitTanh(in.noise[3], s.noise[3]);
        break;
    }
    out[i] = v;
  }
}

}  // namespace auvlab
