#pragma once
// Math vocabulary. Frames follow the Drake naming style: p_WA is the position of A in the world frame W,
// R_WB the rotation from body frame B to W, X_WB the pose of B in W, v_W a velocity in W.
// World frame W: ENU (x east, y north, z up), metres. Body frame B: x forward, y left, z up (FLU).
// Attitude is yaw psi about +z_W (0 = facing east, counter-clockwise positive) and pitch theta with
// positive = nose up; roll is held at zero by the vehicle's hydrostatic stability.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace auvlab {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Iso3 = Eigen::Isometry3d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;

/// Rotation R_WB for yaw psi and pitch theta (nose up positive) with zero roll, in the FLU body frame.
inline Mat3 rotationFromYawPitch(double yaw, double pitch) {
  // Pitching the nose up in FLU is a negative rotation about the body y axis (y points left).
  return (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(-pitch, Vec3::UnitY()))
      .toRotationMatrix();
}

/// Rotation from roll, pitch, yaw in degrees (extrinsic x, y, z: the usual "rpy" of scene files).
inline Mat3 rotationFromRpyDeg(const Vec3& rpy_deg) {
  const Vec3 r = rpy_deg * kDegToRad;
  return (Eigen::AngleAxisd(r.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(r.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(r.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

inline Iso3 makePose(const Vec3& p, const Mat3& R) {
  Iso3 X = Iso3::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

/// Wraps an angle to (-pi, pi].
inline double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

/// Maps x from [lo, hi] to [0, 1], clipped: the normalization every observation feature uses.
inline double toUnit(double x, double lo, double hi) {
  return std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
}
/// Maps a signed value in [-scale, scale] to [0, 1], clipped (0.5 is zero).
inline double signedToUnit(double x, double scale) {
  return std::clamp(0.5 + 0.5 * x / scale, 0.0, 1.0);
}

}  // namespace auvlab
