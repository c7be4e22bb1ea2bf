#include "auvlab/world/ocean_current.h"

#include <cmath>

namespace auvlab {
namespace {
/// Index of basis l's first weight in theta (three per basis: x, y, z in the world frame).
Eigen::Index firstWeight(int l) {
  return 3 * static_cast<Eigen::Index>(l);
}
/// Length of theta for `bases` bases (one past the last basis' weights).
Eigen::Index weightCount(int bases) {
  return firstWeight(bases);
}
}  // namespace

OceanCurrent::OceanCurrent(const CurrentConfig& config, const WorkspaceConfig& workspace) : config_(config) {
  centres_ = config.centres;
  Vec3 spacing = Vec3::Zero();
  if (centres_.empty()) {
    // A regular grid of centres over the workspace, one cell centre per grid cell.
    const Eigen::Vector3i n = config.grid_counts.cast<int>();
    const Vec3 extent = workspace.max - workspace.min;
    spacing = extent.cwiseQuotient(n.cast<double>());
    for (int i = 0; i < n.x(); ++i)
      for (int j = 0; j < n.y(); ++j)
        for (int k = 0; k < n.z(); ++k)
          centres_.push_back(workspace.min +
                             Vec3((i + 0.5) * spacing.x(), (j + 0.5) * spacing.y(), (k + 0.5) * spacing.z()));
  }
  const double default_scale = centres_.size() > 1 && spacing.maxCoeff() > 0
                                   ? std::max(spacing.x(), spacing.y())
                                   : (workspace.max - workspace.min).norm() / 2.0;
  for (std::size_t l = 0; l < centres_.size(); ++l) {
    double lambda = default_scale;
    if (config.scales_m.size() == 1) lambda = config.scales_m[0];
    if (config.scales_m.size() == centres_.size()) lambda = config.scales_m[l];
    scales_.push_back(lambda);
    inv_two_lambda_sq_.push_back(1.0 / (2.0 * lambda * lambda));
  }
  theta_mean_.resize(weightCount(basisCount()));
  for (int l = 0; l < basisCount(); ++l) theta_mean_.segment<3>(firstWeight(l)) = config.mean_flow_mps;
  theta_ = theta_mean_;
}

void OceanCurrent::reset(std::uint64_t seed) {
  rng_.reseed(Rng::derive(seed, "current"));
  for (int i = 0; i < theta_.size(); ++i) theta_[i] = theta_mean_[i] + config_.ou.sigma_mps * rng_.normal();
}

void OceanCurrent::step(double dt) {
  const double decay = std::exp(-dt / config_.ou.time_constant_s);
  const double noise = config_.ou.sigma_mps * std::sqrt(1.0 - decay * decay);
  for (int i = 0; i < theta_.size(); ++i)
    theta_[i] = theta_mean_[i] + decay * (theta_[i] - theta_mean_[i]) + noise * rng_.normal();
}

double OceanCurrent::basis(int l, const Vec3& r_W) const {
  return std::exp(-(r_W - centres_[static_cast<std::size_t>(l)]).squaredNorm() *
                  inv_two_lambda_sq_[static_cast<std::size_t>(l)]);
}

Eigen::MatrixXd OceanCurrent::regressionMatrix(const Vec3& r_W) const {
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(3, weightCount(basisCount()));
  for (int l = 0; l < basisCount(); ++l)
    phi.block<3, 3>(0, firstWeight(l)) = basis(l, r_W) * Mat3::Identity();
  return phi;
}

Vec3 OceanCurrent::velocity(const Vec3& r_W) const {
  if (!config_.enabled) return Vec3::Zero();
  Vec3 v = Vec3::Zero();
  for (int l = 0; l < basisCount(); ++l) v += basis(l, r_W) * theta_.segment<3>(firstWeight(l));
  return v;
}

}  // namespace auvlab
