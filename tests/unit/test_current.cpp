// The RBF ocean current of Sec. 3.1 against Eq. 1-2, and the exactness of its OU weight process.
#include <gtest/gtest.h>

#include <cmath>

#include "auvlab/world/ocean_current.h"

using namespace auvlab;

namespace {
CurrentConfig twoCentres() {
  CurrentConfig c;
  c.centres = {Vec3(0, 0, 0), Vec3(10, 0, 0)};
  c.scales_m = {5.0, 2.0};
  c.mean_flow_mps = Vec3(0.1, -0.2, 0.05);
  c.ou.sigma_mps = 0.0;
  return c;
}
}  // namespace

TEST(OceanCurrent, BasisFollowsEquationOne) {
  OceanCurrent oc(twoCentres(), WorkspaceConfig{});
  EXPECT_DOUBLE_EQ(oc.basis(0, Vec3(0, 0, 0)), 1.0);
  EXPECT_NEAR(oc.basis(0, Vec3(0, 5, 0)), std::exp(-0.5), 1e-15);
  EXPECT_NEAR(oc.basis(1, Vec3(10, 0, 4)), std::exp(-16.0 / 8.0), 1e-15);
}

TEST(OceanCurrent, VelocityIsPhiTheta) {
  CurrentConfig c = twoCentres();
  c.ou.sigma_mps = 0.1;
  OceanCurrent oc(c, WorkspaceConfig{});
  oc.reset(4);
  for (const Vec3& r : {Vec3(1, 2, 3), Vec3(8, -1, 0), Vec3(30, 0, 0)}) {
    const Eigen::MatrixXd phi = oc.regressionMatrix(r);
    ASSERT_EQ(phi.rows(), 3);
    ASSERT_EQ(phi.cols(), 6);
    const Vec3 expected = phi * oc.weights();
    EXPECT_LT((oc.velocity(r) - expected).norm(), 1e-14);
  }
  // With zero weight noise, theta stays at the mean flow of every centre.
  OceanCurrent still(twoCentres(), WorkspaceConfig{});
  still.reset(1);
  still.step(100);
  EXPECT_LT((still.velocity(Vec3(0, 0, 0)) - (1.0 + std::exp(-100.0 / 8.0)) * Vec3(0.1, -0.2, 0.05)).norm(),
            1e-12);
}

TEST(OceanCurrent, OuStatisticsDoNotDependOnTheStep) {
  CurrentConfig c = twoCentres();
  c.ou.sigma_mps = 0.1;
  c.ou.time_constant_s = 10.0;
  for (double dt : {0.1, 2.0}) {
    OceanCurrent oc(c, WorkspaceConfig{});
    oc.reset(8);
    // Lag-T autocorrelation of a weight must be exp(-T/tau) whatever dt is.
    const int lag = static_cast<int>(std::lround(5.0 / dt));
    std::vector<double> x;
    for (int i = 0; i < 200000; ++i) {
      oc.step(dt);
      x.push_back(oc.weights()[0] - 0.1);
    }
    double var = 0, acc = 0;
    for (double v : x) var += v * v;
    var /= x.size();
    for (std::size_t i = lag; i < x.size(); ++i) acc += x[i] * x[i - lag];
    acc /= (x.size() - lag);
    EXPECT_NEAR(var, 0.01, 0.0015) << "dt " << dt;
    EXPECT_NEAR(acc / var, std::exp(-lag * dt / 10.0), 0.03) << "dt " << dt;
  }
}

TEST(OceanCurrent, GridCentresCoverTheWorkspaceAndDisableWorks) {
  CurrentConfig c;
  c.grid_counts = Vec3(3, 2, 1);
  WorkspaceConfig ws;
  ws.min = Vec3(0, 0, -10);
  ws.max = Vec3(30, 20, 0);
  OceanCurrent oc(c, ws);
  ASSERT_EQ(oc.basisCount(), 6);
  EXPECT_LT((oc.centres()[0] - Vec3(5, 5, -5)).norm(), 1e-12);
  c.enabled = false;
  OceanCurrent off(c, ws);
  off.reset(1);
  EXPECT_EQ(off.velocity(Vec3(5, 5, -5)).norm(), 0.0);
}
