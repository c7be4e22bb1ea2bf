#pragma once
// The execution layer's fallback supervisor: a shield with recursive feasibility. It wraps any agent.
// Before an action is executed it predicts the vehicle with the dynamics model the environment steps
// (the same execution layer, attitude-rate lag and thrust limits, the current at each predicted
// position, the moving obstacles at each predicted time): the action for one decision step, then a
// backup maneuver from a small fixed set over the horizon. The action is accepted when one backup keeps
// the hull, inflated by the margin, clear of every obstacle and inside the workspace over the whole
// horizon, so that a safe continuation still exists after it. Otherwise the supervisor executes the
// first step of a backup that it certifies the same way from the present state. That one exists is the
// induction of recursive feasibility: the backup certified at the previous step is, from the state the
// vehicle reached, safe over all of the horizon but its last step, as long as the model's error over
// one step stays inside the margin; the horizon is long enough for every backup to have settled by then
// (stopped, turned away, climbed clear), so its last step extends. That extension is not proved here but
// measured (docs/supervisor.md). A backup that grazes the margin by the model's error of one step is
// still the one to run, so when none keeps the whole margin the supervisor gives it up in steps (a half,
// a quarter, none: kMarginTiers) and runs the first backup certified so; when none is certified even
// with the bare hull, the one predicted safe the longest. Control goes back to the agent as soon as its
// own action is certified again, with the whole margin.
//
// The model's error is kept small by a disturbance observer: each step the supervisor predicts the
// step just taken, and the difference from where the vehicle went (the noise forces, which persist
// over several steps) enters every prediction as a drift velocity added to the current.
//
// Backups (feedback policies, run from any predicted state): hold course, brake, keep station (head
// into the drift and stem it: the vehicle has thrust only along its heading, so braking leaves it to
// the current), turn away from the nearest hazard (obstacle, seabed or wall), climb, and follow an
// OMPL escape plan toward the nearest target (planned when the supervisor takes over, checked for
// blockage, replanned when done). A turn wider than 90 degrees keeps the sense it started in, so that a
// small disturbance cannot flip it between one step's prediction and the next.
//
// What the guarantee assumes (checkSupervisorPreconditions() checks it when a job starts and warns at
// the scene line that breaks it): the vehicle can stop within the horizon; it makes headway against
// the strongest current the scene's field can produce; moving obstacles are slower than that headway;
// the predictor's error over one decision step (noise forces, the current's change) stays below the
// margin.
//
// Builds on: safety shields (Alshiekh, Bloem, Ehlers, Koenighofer, Niekum, Topcu, "Safe Reinforcement
// Learning via Shielding", AAAI 2018); backup sets (Gurriet, Singletary, Reher, Ciarletta, Feron, Ames,
// "Towards a Framework for Realizable Safety Critical Control through Active Set Invariance", ICCPS
// 2018); model-predictive shielding (Bastani, "Safe Reinforcement Learning with Nonlinear Dynamics via
// Model Predictive Shielding", ACC 2021).
//
// Thread safety: one instance per environment and thread.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "auvlab/agents/agent.h"
#include "auvlab/common/error.h"
#include "auvlab/execution/execution_layer.h"
#include "auvlab/plugin_api/planner_agent.h"

namespace auvlab {

class SupervisedAgent final : public Agent {
 public:
  SupervisedAgent(std::unique_ptr<Agent> inner, std::unique_ptr<Planner> escape_planner,
                  std::shared_ptr<const SceneAssets> assets);
  ~SupervisedAgent() override;
  std::string name() const override { return inner_->name() + "+supervisor"; }
  Agent& inner() { return *inner_; }
  void beginEpisode(const AgentView& env, std::uint64_t seed) override;
  HybridAction act(const AgentView& env) override;
  void fillRecord(EpisodeRecord& record) const override;
  void endEpisode(const EpisodeRecord& record) override { inner_->endEpisode(record); }

  /// The backup maneuvers, in the order they are tried when the supervisor takes over.
  enum class Backup { Escape, TurnAway, Climb, Station, Brake, Hold };
  static const char* backupName(Backup b);

  /// Predicted steps (up to 1 + horizonSteps()) that the inflated hull stays clear and inside the
  /// workspace when `first` is executed now and `backup` after it, aimed from the present state.
  int predictedSafeSteps(const AgentView& env, const HybridAction& first, Backup backup);
  int horizonSteps(const AgentView& env) const;
  /// True when some backup keeps the inflated hull clear over the horizon after `action`.
  bool certified(const AgentView& env, const HybridAction& action);
  /// Whether the last act() replaced the agent's action (training records the executed action).
  bool lastActionOverridden() const { return last_overridden_; }
  /// The drift velocity the disturbance observer estimates (world frame, m/s).
  const Vec3& estimatedDrift() const { return drift_W_; }
  /// Predictions run since construction (the open-water shortcut skips them), for tests and benchmarks.
  long predictions() const { return predictions_; }

 private:
  struct Predictor;
  /// A backup with its aim point (turn away, climb), fixed when it is certified: the policy certified
  /// at one step is then the same feedback policy at the next, as recursive feasibility needs.
  struct BackupPlan {
    Backup kind = Backup::Brake;
    Vec3 p_W_aim = Vec3::Zero();
    Vec3 v_W_stem = Vec3::Zero();  // station keeping: the drift (current and observed) to stem
    int turn_sense = 0;            // of a turn wider than 90 degrees under way (headAlong())
    /// The same maneuver and aim (the turning sense is the policy's memory, not its identity).
    bool operator==(const BackupPlan& o) const {
      return kind == o.kind && p_W_aim == o.p_W_aim && v_W_stem == o.v_W_stem;
    }
  };
  HybridAction choose(const AgentView& env);
  /// The backup to run when the agent's action is not certified (docs/supervisor.md, "How it decides").
  BackupPlan backupToRun(const AgentView& env);
  /// The backups aimed from the present state (turn away from the nearest hazard, climb ahead).
  std::vector<BackupPlan> freshPlans(const AgentView& env) const;
  /// With the margin of `tier` (kMarginTiers, 0: the whole margin). `backup` leaves with the turning
  /// sense it has in the prediction from the next step's state on.
  int predictedSafeSteps(const AgentView& env, const HybridAction& first, BackupPlan& backup,
                         std::size_t tier = 0);
  void planEscape(const AgentView& env);
  /// The backup's action from state `x`; an escape advances `escape` along its path (pass a copy to
  /// predict without moving the real follower).
  HybridAction backupAction(BackupPlan& plan, const VehicleState& x, double speed_setpoint,
                            const AuvConfig& auv, double dt, PathFollower& escape) const;
  bool provablyClear(const AgentView& env) const;
  void estimateDrift(const AgentView& env);

  std::unique_ptr<Agent> inner_;
  std::unique_ptr<Planner> planner_;
  std::shared_ptr<const SceneAssets> assets_;
  std::unique_ptr<Predictor> predictor_;
  PathFollower escape_;
  BackupPlan committed_;  // the backup that certified the last step
  // A disturbance observer: what the last step did that the model did not (noise forces), as a drift
  // velocity added to the current in every prediction.
  Vec3 drift_W_ = Vec3::Zero();
  struct LastStep {
    VehicleState x;
    ExecutionLayer execution;
    HybridAction action;
    double time_s = -1.0;
  };
  std::unique_ptr<LastStep> last_step_;
  bool overriding_ = false;
  bool last_overridden_ = false;
  int interventions_ = 0;
  int steps_overridden_ = 0;
  long predictions_ = 0;
  std::uint64_t seed_ = 0;
  int plans_ = 0;
};

/// One way a scene breaks what the supervisor's guarantee assumes, at the scene line responsible.
struct SupervisorPreconditionWarning {
  SourceLocation at;
  std::string message;
};
/// The physical preconditions of the supervisor's guarantee (see above), checked on the resolved scene;
/// `locate` maps a dotted key ("current.mean_flow_mps") to where the scene sets it.
std::vector<SupervisorPreconditionWarning> checkSupervisorPreconditions(
    const SceneConfig& scene, const std::function<SourceLocation(const std::string&)>& locate);
/// A bound on the current's speed anywhere in the workspace: the field's mean plus four standard
/// deviations of its Gaussian weights, per component (the precondition check uses it), m/s.
double currentSpeedBound(const SceneConfig& scene);

}  // namespace auvlab
