#pragma once
// `auvlab experiment DIR --status`: where each cell of an experiment stands, from its run directories
// (cell.json done, failed.json failed, a held lock running, partial tables) and, for an experiment
// submitted to Slurm, from squeue / sacct (queued, running, the task's log).
//
// Thread safety: reads files and runs squeue; any thread.

#include <string>
#include <vector>

namespace auvlab {

enum class CellState { Done, Running, Queued, Failed, Pending };

struct CellStatus {
  std::string id;
  CellState state = CellState::Pending;
  std::string progress;  // "train 40/60", "eval 12/20"; empty before the first episode
  std::string detail;    // the Slurm task, the failed stage and its log, the holder's pid
};

/// The cells of the experiment in DIR (its experiment.json) in grid order. Throws ConfigError when
/// DIR holds no experiment.
std::vector<CellStatus> experimentStatus(const std::string& out_dir);

const char* cellStateName(CellState state);

/// The status as a table with a summary line, or as JSON ({"cells": [...], "counts": {...}}).
std::string formatExperimentStatus(const std::string& out_dir, const std::vector<CellStatus>& cells,
                                   bool json);

}  // namespace auvlab
