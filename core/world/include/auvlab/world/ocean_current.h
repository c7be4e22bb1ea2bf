#pragma once
// The ocean current of Sec. 3.1: a Gaussian-RBF field v_c(r, t) = Phi(r) theta(t) (Eq. 1-2), with the
// weights theta(t) in R^{3L} following a mean-reverting Ornstein-Uhlenbeck process around a mean flow.
// The OU step is discretised exactly (decay exp(-dt/tau), not Euler), so the statistics do not depend
// on the time step.
//
// Thread safety: const methods are safe to call concurrently; step()/reset() need exclusive access.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/scene/scene_types.h"

namespace auvlab {

class OceanCurrent {
 public:
  OceanCurrent(const CurrentConfig& config, const WorkspaceConfig& workspace);

  /// Draws theta from the stationary distribution of the OU process.
  void reset(std::uint64_t seed);
  /// Advances theta by dt seconds (exact OU transition).
  void step(double dt);

  /// phi_l(r) of Eq. 1.
  double basis(int l, const Vec3& r_W) const;
  /// The regression matrix Phi(r) of Eq. 2 (3 x 3L).
  Eigen::MatrixXd regressionMatrix(const Vec3& r_W) const;
  /// v_c(r, t) = Phi(r) theta(t), world frame, m/s (zero when disabled).
  Vec3 velocity(const Vec3& r_W) const;

  int basisCount() const { return static_cast<int>(centres_.size()); }
  const std::vector<Vec3>& centres() const { return centres_; }
  const std::vector<double>& scales() const { return scales_; }
  const Eigen::VectorXd& weights() const { return theta_; }
  bool enabled() const { return config_.enabled; }

 private:
  CurrentConfig config_;
  std::vector<Vec3> centres_;
  std::vector<double> scales_;
  std::vector<double> inv_two_lambda_sq_;
  Eigen::VectorXd theta_;
  Eigen::VectorXd theta_mean_;
  Rng rng_;
};

}  // namespace auvlab
