#pragma once
// Collision-regression suites (`auvlab regress`): a YAML file of cases, each a scene (with overrides),
// an agent (built-in, planner, plugin alias with parameters, or a learner checkpoint), optionally the
// supervisor, a seed and an episode count, and what must hold of its episodes:
//
//   name: my-planner
//   cases:
//     - name: dense-greedy
//       scene: ../scenes/tracking_dense.yaml
//       set: {episode.max_steps: 300}
//       agent: {name: greedy}                # or {name: rrtconnect, params: {margin_m: 2}}
//       # checkpoint: ../runs/dhea/checkpoints   (a learner's; its agent comes from the manifest)
//       supervisor: rrtconnect               # optional
//       seed: 1
//       episodes: 10
//       expect:
//         max_collisions: 0
//         max_out_of_bounds: 0
//         min_clearance_m: 0.5
//         min_success_rate: 0.8
//         max_path_length_m: 600
//         same_as_record: true               # episodes and trajectories as recorded (tolerances below)
//         max_collision_increase: 0.05       # paired on the recorded episodes (McNemar, exact)
//
// `--record DIR` runs every case into DIR/cases/<name>/ (a run directory) and writes DIR/record.json:
// the suite, each case's resolved command, and the identities of the binary and of the plugin that
// played the agent. `--check DIR` reruns every case into a work directory and compares: the
// expectations on the new episodes, and, against the record, the episodes' rows and trajectories
// (same_as_record) and the paired collision and boundary-exit rates. Exit 0 when every case holds,
// kExitRegression when one regresses, 2 for bad input.
//
// Thread safety: the functions fork cases as child processes of this binary; call from one thread.

#include <optional>
#include <string>
#include <vector>

#include "auvlab/common/error.h"  // kExitRegression
#include "auvlab/plugin_api/params.h"
#include "auvlab/plugin_api/registry.h"

namespace auvlab {

/// How far a rerun may differ from the record and still be "the same": absolute, per quantity. Zero
/// (the default) demands the recorded text, which a deterministic run on the same build reproduces.
struct RecordTolerance {
  double position_m = 0;    // x, y, z of the vehicle and targets, path length
  double velocity_mps = 0;  // vx, vy, vz, speed set-point
  double angle_rad = 0;     // yaw, pitch
  double action = 0;        // c0..c3
  double reward = 0;        // return and reward terms
  double clearance_m = 0;   // clearance and minimum clearance
};

struct RegressionExpect {
  std::optional<double> max_collisions, max_out_of_bounds, min_clearance_m, min_success_rate,
      max_path_length_m, max_collision_increase, max_out_of_bounds_increase;
  bool same_as_record = false;
  RecordTolerance tolerance;
};

struct RegressionAgent {
  std::string name;
  std::vector<ParamValue> params;
  SourceLocation name_at;  // where the suite names it (errors about the agent point there)
};

struct RegressionCase {
  std::string name;
  std::string scene;  // resolved against the suite file
  std::vector<ParamValue> set;
  RegressionAgent agent;
  std::string checkpoint;  // resolved against the suite file; empty: none
  std::string supervisor;
  double seed = 1;
  int episodes = 10;
  RegressionExpect expect;
  SourceLocation name_at, supervisor_at;  // where the suite names the case and its supervisor
};

struct RegressionSuite {
  std::string name = "suite";
  std::string source_file;
  double alpha = 0.05;  // significance of the paired rate comparisons
  std::vector<RegressionCase> cases;
  SourceLocation cases_at;
};

/// Reads and checks a suite file (FILE:LINE:COL errors, exit 2): every scene loads, every agent exists
/// with valid parameters, case names are unique labels.
RegressionSuite loadRegressionSuite(const std::string& file, const PluginRegistry& registry);

/// The case names of a suite file, in order, read without checking its scenes or agents (what a build
/// system asks when it configures, before the plugins the cases need are built).
std::vector<std::string> regressionCaseNames(const std::string& file);

struct RegressOptions {
  std::string suite_file;
  std::string record_dir;
  std::string work_dir;  // --check: where the cases rerun (default: DIR.check beside the record)
  std::string junit_file;
  std::vector<std::string> only_cases;        // empty: every case
  std::vector<std::string> plugin_libraries;  // passed on to the cases' processes
  int jobs = 1;
};

/// `regress --record`: returns the exit code (0; kExitRegression, the record unchanged, when a run breaks
/// its own case's limits); a case that could not run is a ConfigError (2).
int recordRegressionSuite(const RegressOptions& options, const PluginRegistry& registry);
/// `regress --check`: returns 0 when every case holds, kExitRegression when one regresses.
int checkRegressionSuite(const RegressOptions& options, const PluginRegistry& registry);

/// One finding of a check: the case, the expectation, and what was measured where.
struct RegressionFinding {
  std::string expectation;  // e.g. "max_collisions 0", "same_as_record"
  std::string measured;     // e.g. "2 collisions (episodes 3, 7)"
  std::string replay;       // the command that replays the episode alone ("" when none)
};

/// The exact one-sided McNemar p-value that the rerun is worse: P(X >= worse) for X ~ Bin(n, 1/2),
/// n = worse + better discordant pairs (1 when there are none).
double mcnemarOneSided(int worse, int better);

}  // namespace auvlab
