#pragma once
// The Slurm backend of `auvlab experiment`: the same cells, files and numbers as the local backend, run
// as one Slurm job array instead of child processes.
//
//   auvlab experiment FILE --out DIR --backend slurm [--slurm-arg=ARG ...] [--max-parallel N] [--dry-run]
//
// checks the whole file (as the local backend does), writes DIR/experiment.json and two batch scripts,
//   DIR/slurm/array-K.sbatch   one array task per cell not done and not already queued or running;
//                              task i runs cell i of its list through `auvlab experiment FILE --out DIR
//                              --cell ID`, with --signal=B:TERM@120 and --requeue, so a task told to stop
//                              (time limit, preemption) checkpoints and a requeued task resumes exactly;
//   DIR/slurm/report-K.sbatch  `auvlab report DIR`, submitted with --dependency=afterany on the array,
// submits both with sbatch and records the job ids in DIR/slurm/submissions.json (K counts submissions).
// Task output goes to DIR/slurm/logs/<array job>_<task>.out; each cell's own log is its log.txt.
// DIR, FILE, the binary and its plugins must be reachable at the same paths from every node.
//
// Every string of a user's in the scripts is one value to sbatch's #SBATCH parser and to bash, or is
// refused (exit 2, naming the option) before anything is written: --out, the experiment file, the
// plugin paths and each --slurm-arg value are quoted (shellQuote for bash; for #SBATCH lines double
// quotes, as Slurm 22.05's parser reads them back, and '%' doubled in the --output path); a control
// character (newline, CR, tab ...), a backslash in --out (it turns sbatch's %A_%a file name patterns
// off) and a --slurm-arg that is not one option are refused. Labels are names already (experiment.h).
// A grid of more cells than the cluster's MaxArraySize is submitted as several arrays of at most that
// many tasks (with --max-parallel, each after the one before it) and one report job after all of them.
// The submission holds DIR's lock, as the local backend does: one process per grid directory.
//
// Thread safety: functions of the main thread (they run sbatch and squeue as child processes).

#include <map>
#include <string>
#include <vector>

#include "auvlab/app/experiment.h"

namespace auvlab {

struct SlurmOptions {
  std::vector<std::string> sbatch_args;  // --slurm-arg: one #SBATCH line each (--name=value or -xvalue)
  int max_parallel = 0;                  // --max-parallel: array tasks running at once (%N); 0: no limit
  bool dry_run = false;                  // print the scripts and sbatch commands, submit nothing
};

/// Seconds between Slurm's warning signal and the end of a task's time (--signal=B:TERM@...).
inline constexpr int kSlurmGraceSeconds = 120;

/// The batch script of one array submission over `cell_ids` (task i runs cell_ids[i]; at most
/// MaxArraySize of them). Throws ConfigError for a --slurm-arg that is not one sbatch option.
std::string slurmArrayScript(const ExperimentOptions& options, const SlurmOptions& slurm,
                             const std::string& name, const std::vector<std::string>& cell_ids,
                             const std::string& plugin_path);

/// The batch script of the report job.
std::string slurmReportScript(const ExperimentOptions& options, const SlurmOptions& slurm,
                              const std::string& name);

/// Checks the experiment and every string the scripts would hold, writes the scripts and submits them
/// (or prints them with dry_run). Returns the process exit code; throws ConfigError for a bad file,
/// argument or directory (another grid's, or one another process holds), and when sbatch refuses.
int submitExperimentToSlurm(const ExperimentOptions& options, const SlurmOptions& slurm,
                            const PluginRegistry& registry);

/// A cell's task as squeue (and sacct, where accounting is on) reports it.
struct SlurmTaskState {
  std::string job;     // <array job>_<task>
  std::string state;   // PENDING, RUNNING, ... (squeue), or FAILED, TIMEOUT, ... (sacct)
  std::string reason;  // squeue's reason for a pending task
  std::string log;     // DIR/slurm/logs/<array job>_<task>.out
  bool running() const { return state == "RUNNING"; }
  /// Waiting in Slurm's queue (pending, requeued, or being set up on its node).
  bool queued() const { return state == "PENDING" || state == "REQUEUED" || state == "CONFIGURING"; }
};

/// The tasks Slurm knows of for the submissions recorded in DIR, by cell id (the newest submission
/// wins). Empty when DIR was never submitted or squeue is not available (`available` says which).
std::map<std::string, SlurmTaskState> slurmTaskStates(const std::string& out_dir, bool* available = nullptr);

}  // namespace auvlab
