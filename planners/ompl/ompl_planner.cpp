#include "ompl_planner.h"

#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/objectives/StateCostIntegralObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/terminationconditions/IterationTerminationCondition.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <atomic>
#include <mutex>
#include <optional>

#include <chrono>
#include <cmath>
#include "auvlab/common/rng.h"

namespace auvlab::ompl_plugin {
namespace ob = ompl::base;
namespace og = ompl::geometric;

const char* aliasOf(OmplAlgorithm algorithm) {
  for (const OmplPlannerInfo& p : kOmplPlanners)
    if (p.algorithm == algorithm) return p.alias;
  throw std::logic_error("an OMPL algorithm without an alias in kOmplPlanners");
}

std::vector<ParamDecl> declaredParams(OmplAlgorithm algorithm) {
  OmplPlannerParams defaults;
  defaults.algorithm = algorithm;
  return declareParams(defaults);
}

OmplPlannerParams paramsFrom(OmplAlgorithm algorithm, const ParamSet& p) {
  OmplPlannerParams base;
  base.algorithm = algorithm;
  return readParams(p, base);
}

namespace {

// The request's budget scaled by `fraction`: iterations when it names them (a seeded plan then repeats
// exactly), else time.
ob::PlannerTerminationCondition budget(const PlanningRequest& request, double fraction) {
  if (request.iteration_budget > 0) {
    const auto n = static_cast<unsigned>(
        std::max<double>(1.0, std::round(fraction * static_cast<double>(request.iteration_budget))));
    return ob::IterationTerminationCondition(n);
  }
  return ob::timedPlannerTerminationCondition(fraction * request.time_budget_s);
}

Vec3 toVec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1], r->values[2]};
}

/// Checks a sphere of the planning radius with FCL; counts the checks. PRM* grows its roadmap in a
/// second thread, and a collision world serves one thread at a time, hence the lock.
class SphereChecker {
 public:
  SphereChecker(const SceneAssets& assets, double radius)
      : world_(assets.makeCollisionWorld()), radius_(radius), top_z_(assets.scene().workspace.max.z()) {
    query_ = world_->addQuery(CollisionShape::sphere(radius));
    world_->update();
  }
  bool free(const Vec3& p) const {
    ++checks_;
    std::lock_guard<std::mutex> lock(mutex_);
    return !world_->inCollision(query_, Iso3(Eigen::Translation3d(p))) && !world_->underSeabed(p, top_z_);
  }
  bool freeMotion(const Vec3& a, const Vec3& b) const {
    ++checks_;
    std::lock_guard<std::mutex> lock(mutex_);
    return !world_->sweptSphereInCollision(a, b, radius_);
  }
  /// Clearance of the sphere, capped (a bounded FCL query: cheap far from everything).
  double clearance(const Vec3& p, double cap) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const Surroundings s = world_->surroundings(query_, Iso3(Eigen::Translation3d(p)), cap, 1);
    return std::min(cap, s.clearance());
  }
  void placeMovingObstacles(const SceneAssets& assets, double t) { assets.placeMovingObstacles(*world_, t); }
  const CollisionWorld& world() const { return *world_; }
  int query() const { return query_; }
  long checks() const { return checks_; }
  void resetChecks() { checks_ = 0; }

 private:
  std::unique_ptr<CollisionWorld> world_;
  int query_ = -1;
  double radius_;
  double top_z_;
  mutable std::atomic<long> checks_{0};
  mutable std::mutex mutex_;
};

class MotionValidator final : public ob::MotionValidator {
 public:
  MotionValidator(const ob::SpaceInformationPtr& si, const SphereChecker& checker, double resolution)
      : ob::MotionValidator(si), checker_(checker), resolution_(resolution) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    if (!si_->isValid(s2)) {
      ++invalid_;
      return false;
    }
    const bool ok = checker_.freeMotion(toVec(s1), toVec(s2));
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // Walk the segment at the resolution to report the last valid point.
    const Vec3 a = toVec(s1), b = toVec(s2);
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / resolution_)));
    int k = 1;
    for (; k <= n; ++k)
      if (!checker_.freeMotion(a + (b - a) * (static_cast<double>(k - 1) / n),
                               a + (b - a) * (static_cast<double>(k) / n)))
        break;
    last_valid.second = static_cast<double>(k - 1) / n;
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
    return false;
  }

 private:
  const SphereChecker& checker_;
  double resolution_;
};

/// Integral of 1 / (clearance + 0.1 m) along the path.
class ClearanceObjective final : public ob::StateCostIntegralObjective {
 public:
  ClearanceObjective(const ob::SpaceInformationPtr& si, const SphereChecker& checker, double cap)
      : ob::StateCostIntegralObjective(si, true), checker_(checker), cap_(cap) {}
  ob::Cost stateCost(const ob::State* s) const override {
    return ob::Cost(1.0 / (checker_.clearance(toVec(s), cap_) + 0.1));
  }

 private:
  const SphereChecker& checker_;
  double cap_;
};

/// Real-vector sampler with its own seed, so each plan's samples follow from the request's seed.
class SeededSampler final : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, std::uint32_t seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

/// The position space: the workspace shrunk by the sphere's radius (the sphere stays inside), sampled
/// with its own seed.
std::shared_ptr<ob::RealVectorStateSpace> makeSpace(const WorkspaceConfig& ws, double radius,
                                                    std::uint32_t sampler_seed) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int k = 0; k < 3; ++k) {
    bounds.setLow(k, ws.min[k] + radius);
    bounds.setHigh(k, ws.max[k] - radius);
  }
  space->setBounds(bounds);
  space->setStateSamplerAllocator(
      [sampler_seed](const ob::StateSpace* s) { return std::make_shared<SeededSampler>(s, sampler_seed); });
  return space;
}

/// `p_W` clamped into the workspace if the sphere is free there, else the first free point found on
/// spheres of growing radius around it (a start or goal near an obstacle: the vehicle is allowed within
/// the margin, a target may sit near a rock), or nothing within 12 m.
std::optional<Vec3> nearestFree(const SphereChecker& checker, const WorkspaceConfig& ws, double radius,
                                Rng& rng, const Vec3& p_W) {
  const Vec3 lo = ws.min + Vec3::Constant(radius), hi = ws.max - Vec3::Constant(radius);
  const Vec3 q = p_W.cwiseMax(lo).cwiseMin(hi);
  if (checker.free(q)) return q;
  for (double r = 0.5; r <= 12.0; r += 0.5)
    for (int i = 0; i < 40; ++i) {
      const Vec3 c =
          (q + r * Vec3(rng.normal(), rng.normal(), rng.normal()).normalized()).cwiseMax(lo).cwiseMin(hi);
      if (checker.free(c)) return c;
    }
  return std::nullopt;
}

/// Path length plus the weighted clearance integral. Straight-line distance to the goal bounds the cost
/// from below (the clearance term is positive), so informed samplers may use it.
ob::OptimizationObjectivePtr makeObjective(const ob::SpaceInformationPtr& si, const SphereChecker& checker,
                                           const OmplPlannerParams& params) {
  auto objective = std::make_shared<ob::MultiOptimizationObjective>(si);
  objective->addObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si), 1.0);
  if (params.clearance_weight > 0)
    objective->addObjective(std::make_shared<ClearanceObjective>(si, checker, params.clearance_cap_m),
                            params.clearance_weight);
  objective->setCostToGoHeuristic(&ob::goalRegionCostToGo);
  return objective;
}

ob::PlannerPtr makePlanner(const ob::SpaceInformationPtr& si, const OmplPlannerParams& params) {
  switch (params.algorithm) {
    case OmplAlgorithm::RrtConnect: {
      auto p = std::make_shared<og::RRTConnect>(si);
      if (params.range_m > 0) p->setRange(params.range_m);
      return p;
    }
    case OmplAlgorithm::RrtStar:
    case OmplAlgorithm::InformedRrtStar: {
      std::shared_ptr<og::RRTstar> p = params.algorithm == OmplAlgorithm::RrtStar
                                           ? std::make_shared<og::RRTstar>(si)
                                           : std::make_shared<og::InformedRRTstar>(si);
      if (params.range_m > 0) p->setRange(params.range_m);
      p->setGoalBias(params.goal_bias);
      return p;
    }
    case OmplAlgorithm::PrmStar:
      return std::make_shared<og::PRMstar>(si);
    case OmplAlgorithm::BitStar: {
      auto p = std::make_shared<og::BITstar>(si, "kBITstar");  // OMPL's default is the k-nearest variant
      p->setSamplesPerBatch(static_cast<unsigned>(params.samples_per_batch));
      return p;
    }
  }
  throw std::invalid_argument("unknown OMPL algorithm");
}

}  // namespace

struct OmplPlanner::Impl {
  Impl(const SceneAssets& assets, double radius) : checker(assets, radius) {}
  SphereChecker checker;
};

OmplPlanner::OmplPlanner(std::shared_ptr<const SceneAssets> assets, OmplPlannerParams params)
    : assets_(std::move(assets)), params_(params) {
  static const bool quiet = [] {
    ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    ompl::RNG::setSeed(20260213);  // OMPL's process-wide seed (see the header on determinism)
    return true;
  }();
  (void)quiet;
  const AuvShapeConfig& hull = assets_->scene().auv.shape;
  const double half_length = hullHalfLength(hull);
  radius_ = half_length + params_.margin_m;
  impl_ = std::make_unique<Impl>(*assets_, radius_);
}

OmplPlanner::~OmplPlanner() = default;

PlanResult OmplPlanner::plan(const PlanningRequest& request) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  PlanResult result;
  SphereChecker& checker = impl_->checker;
  checker.placeMovingObstacles(*assets_, request.time_s);
  checker.resetChecks();
  const WorkspaceConfig& ws = assets_->scene().workspace;

  Rng rng(request.seed);
  const std::uint32_t sampler_seed = static_cast<std::uint32_t>(rng.next() >> 32) | 1u;
  auto space = makeSpace(ws, radius_, sampler_seed);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&checker](const ob::State* s) { return checker.free(toVec(s)); });
  auto si = ss.getSpaceInformation();
  si->setMotionValidator(
      std::make_shared<MotionValidator>(si, checker, 0.25 * std::max(0.1, params_.margin_m)));

  // Start or goal too close to an obstacle for the sphere: plan from the nearest free point and
  // connect to it.
  const auto start = nearestFree(checker, ws, radius_, rng, request.start_W);
  const auto goal = nearestFree(checker, ws, radius_, rng, request.goal_W);
  if (!start || !goal) {
    result.status = !start ? "no free start near the vehicle" : "no free goal near the target";
    result.planning_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    result.validity_checks = checker.checks();
    return result;
  }
  ob::ScopedState<> s(space), g(space);
  for (int k = 0; k < 3; ++k) {
    s[k] = (*start)[k];
    g[k] = (*goal)[k];
  }
  ss.setStartAndGoalStates(s, g, 0.5);
  ss.setOptimizationObjective(makeObjective(si, checker, params_));
  ob::PlannerPtr planner = makePlanner(si, params_);
  ss.setPlanner(planner);
  ss.setup();
  // Optimizing planners report solutions through this callback long before solve() returns; it also
  // stops them at the first solution when the request asks for that.
  std::atomic<bool> found{false};
  ss.getProblemDefinition()->setIntermediateSolutionCallback(
      [&](const ob::Planner*, const std::vector<const ob::State*>&, const ob::Cost cost) {
        result.solution_costs.push_back(cost.value());
        if (result.first_solution_time_s < 0)
          result.first_solution_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
        found = true;
      });
  const bool stop_first = request.stop_at_first_solution;
  const ob::ProblemDefinitionPtr pdef = ss.getProblemDefinition();
  ob::PlannerTerminationCondition ptc = ob::plannerOrTerminationCondition(
      budget(request, 1.0),
      ob::PlannerTerminationCondition([&] { return stop_first && (found || pdef->hasExactSolution()); }));
  ob::PlannerStatus status = ss.solve(ptc);
  result.status = status.asString();
  if (status == ob::PlannerStatus::EXACT_SOLUTION) {
    if (result.first_solution_time_s < 0)
      result.first_solution_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (params_.simplify) ss.simplifySolution(budget(request, 0.1));
    og::PathGeometric path = ss.getSolutionPath();
    result.solved = true;
    if ((request.start_W - *start).norm() > 1e-9) result.path_W.push_back(request.start_W);
    for (const ob::State* st : path.getStates()) result.path_W.push_back(toVec(st));
    if ((request.goal_W - *goal).norm() > 1e-9) result.path_W.push_back(request.goal_W);
    result.length_m = pathLength(result.path_W);
  }
  result.planning_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  result.validity_checks = checker.checks();
  if (result.solved) {
    // Clearance of the hull-radius sphere along the planned part, sampled finer than the margin.
    std::vector<Vec3> planned;
    for (const ob::State* st : ss.getSolutionPath().getStates()) planned.push_back(toVec(st));
    result.min_clearance_m =
        pathClearance(checker.world(), checker.query(), planned, 0.25) + params_.margin_m;
  }
  return result;
}

}  // namespace auvlab::ompl_plugin
