#pragma once
// Experiments: scenes x agents x seeds, each cell trained (learners) and evaluated, from one YAML file.
//
//   name: demo
//   train_seeds: [1, 2]        # one cell per training seed (never in the tuning range: seed_roles.h)
//   eval_seed: 700001           # every cell is evaluated on episodes 0 .. eval_episodes-1 of this seed
//   eval_at: [30]               # learners are also evaluated at these training budgets (eval-30/)
//   train_episodes: 60          # per learner cell (an agent entry may override it)
//   eval_episodes: 20           # greedy evaluation episodes per cell
//   scenes:
//     - {file: ../scenes/default.yaml, label: default, set: {episode.max_steps: 400}}
//   agents:
//     - {label: dhea_mecd, name: dhea_mecd, params: {experts: 5}}
//     - {label: flat, name: dhea_mecd, params: {encoder: flat}}   # an ablation is an agent too
//     - {label: greedy, name: greedy}                              # not a learner: evaluated only
//
// `auvlab experiment FILE --out DIR` checks the whole file first (every scene loads, every agent exists
// with valid parameters), writes DIR/experiment.json (the grid) and runs each cell not yet done through
// the per-cell entry point `auvlab experiment FILE --out DIR --cell ID`, which both backends start:
//   --backend local (default)  child processes of this binary, --jobs N cells at a time;
//   --backend slurm            one Slurm job array, one task per cell (app/slurm_backend.h).
// A cell runs its stages as child processes and writes into DIR/cells/<scene>/<agent>/seed-<S>/:
//   train/      `auvlab train` (learners only)
//   eval/       `auvlab run` (the final checkpoint for learners)
//   log.txt     both stages' output
//   cell.json   written last: the cell is done (a cell with cell.json is skipped)
//   failed.json the stage that failed, its exit code and log (removed when the cell starts again)
// An interrupted cell resumes from its checkpoint (train --resume, run --resume), so an interrupted
// experiment rerun gives the same files as an uninterrupted one. On a stop signal (SIGTERM, SIGINT,
// SIGHUP) the experiment passes it to its cells and a cell to its stage, which finishes its episode and
// checkpoints (common/stop_signal.h); the cell exits with kExitInterrupted. A cell or stage whose
// parent ends outright is told to stop the same way. Training uses seed S (and the learner's `seed`
// parameter S unless set); evaluation uses `eval_seed` for every cell (the legacy `seeds:` form: seed
// S + kEvalSeedOffset per cell), so evaluation episodes never
// repeat training episodes.
//
// A directory holds one grid: a run or submission into a DIR whose experiment.json records another
// grid (another file, or this one changed) is refused naming what differs, and one process at a time
// runs or submits a grid (DIR/.lock); the cells' own processes lock their cell directories.
//
// Thread safety: runExperiment() is meant for the main thread of the process (it forks).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvlab/plugin_api/params.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/run_lock.h"

namespace auvlab {

inline constexpr std::uint64_t kEvalSeedOffset = 100000;

struct ExperimentScene {
  std::string file;  // resolved against the experiment file
  std::string label;
  std::vector<ParamValue> set;  // scene overrides, as with --set
  SourceLocation at, label_at;  // where the file names the entry (its file:) and its label
};

struct ExperimentAgent {
  std::string label;
  std::string name;
  std::vector<ParamValue> params;
  int train_episodes = -1;      // -1: the experiment's
  std::string supervisor;       // non-empty: evaluate with the supervisor on with this planner
  SourceLocation at, label_at;  // where the file names the entry (its name:) and its label
};

struct ExperimentConfig {
  std::string name = "experiment";
  std::string description;
  std::string source_file;
  std::vector<double> seeds;        // the training seeds (`train_seeds`, or the legacy `seeds`)
  std::vector<double> train_seeds;  // as written; moved into `seeds` by loadExperiment
  double eval_seed = -1;            // -1: the legacy rule, seed + kEvalSeedOffset per cell
  std::vector<double> eval_at;      // training budgets of the stage evaluations (eval-N/), ascending
  int train_episodes = 100;
  int eval_episodes = 20;
  int checkpoint_every = 10;
  std::vector<ExperimentScene> scenes;
  std::vector<ExperimentAgent> agents;
  SourceLocation scenes_at, agents_at;
};

/// One (scene, agent, seed) of the grid, with what its child processes are given.
struct ExperimentCell {
  const ExperimentScene* scene = nullptr;
  const ExperimentAgent* agent = nullptr;
  std::uint64_t seed = 1;       // the training seed
  std::uint64_t eval_seed = 1;  // the evaluation seed
  std::vector<int> eval_at;     // stage evaluations: the budgets below train_episodes (learners only)
  bool learner = false;
  int train_episodes = 0;
  std::string dir;                     // DIR/cells/<scene>/<agent>/seed-<S>
  std::vector<std::string> overrides;  // --set arguments (scene overrides and agent parameters)
  // A learner cell whose training is that of an earlier cell (same scene, agent, parameters, seed and
  // budget; e.g. the same learner evaluated under the supervisor) shares it: the id of that cell, whose
  // DIR/train is this cell's too (DIR/train a relative symlink to it). Empty: the cell trains its own.
  std::string trains_with;
  std::string trains_with_dir;  // that cell's DIR (empty when trains_with is)
  std::string id() const;       // <scene>/<agent>/seed-<S>
  /// The id of the cell that owns this cell's training: trains_with, or the cell itself.
  std::string trainingOwner() const { return trains_with.empty() ? id() : trains_with; }
};

/// Reads and checks an experiment file (FILE:LINE:COL errors, exit 2): every scene loads with its
/// overrides, every agent exists with valid parameters, labels are unique.
ExperimentConfig loadExperiment(const std::string& file, const PluginRegistry& registry);

/// The cells of the grid in a fixed order: scenes, then agents, then seeds. With `only_scene` set, the
/// cells of that scene label only (a cell's process builds its own scene, not the whole grid's). A
/// learner cell whose training equals an earlier cell's gets that cell's id in `trains_with`.
std::vector<ExperimentCell> experimentCells(const ExperimentConfig& config, const PluginRegistry& registry,
                                            const std::string& out_dir, const std::string& only_scene = "");

struct ExperimentOptions {
  std::string file;
  std::string out_dir;
  int jobs = 0;  // 0: the number of cores
  bool progress = true;
  std::vector<std::string> plugin_libraries;  // passed on to the child processes
};

/// The command line of the per-cell entry point without the cell id, which comes last: this binary, the
/// plugin libraries, `experiment FILE --out DIR --quiet --cell`, with absolute paths (a Slurm task may
/// start in another directory).
std::vector<std::string> cellCommand(const ExperimentOptions& options);

/// Refuses (ConfigError naming DIR and what differs) a DIR whose experiment.json holds another grid than
/// `config`'s: another experiment file, or this one changed since it ran. The same grid (a resume) passes.
void checkExperimentDirectory(const ExperimentOptions& options, const ExperimentConfig& config,
                              const std::vector<ExperimentCell>& cells);

/// Checks the file, takes DIR's lock into `owner` (one process per grid directory: a second one is
/// refused while the caller keeps it), refuses a DIR that holds another grid, writes DIR/experiment.json
/// (the resolved grid) and DIR/experiment.yaml, and returns the cells. Both backends start with it.
std::vector<ExperimentCell> prepareExperiment(const ExperimentOptions& options,
                                              const PluginRegistry& registry, ExperimentConfig& config,
                                              std::optional<RunDirectoryLock>& owner);

/// The per-cell entry point: runs the cell `cell_id` (its stages as child processes, then cell.json) and
/// returns kExitOk, kExitCellsFailed (failed.json names the stage and log) or kExitInterrupted.
/// Throws ConfigError for an unknown cell id or a cell another process is running.
int runExperimentCell(const ExperimentOptions& options, const std::string& cell_id,
                      const PluginRegistry& registry);

/// Where a cell stands, from its run directories: the evaluation once its table exists (and always
/// for a non-learner), the training otherwise. The progress line and `--status` both show it.
struct CellProgress {
  std::string stage;     // "train" or "eval"
  int rows = 0;          // episodes in that stage's episodes.csv
  int of = 0;            // episodes the stage runs in all
  bool started = false;  // that stage's episodes.csv exists
  std::string text() const { return stage + " " + std::to_string(rows) + "/" + std::to_string(of); }
};
CellProgress cellProgress(const std::string& cell_dir, bool learner, int train_episodes, int eval_episodes);

/// The local backend: runs every cell not yet done, --jobs at a time; returns the number that failed.
int runExperiment(const ExperimentOptions& options, const PluginRegistry& registry);

}  // namespace auvlab
