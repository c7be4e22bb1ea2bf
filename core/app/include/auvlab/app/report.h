#pragma once
// `auvlab report DIR`: figures and tables of an experiment directory (written by `auvlab experiment`).
// The plotting is matplotlib (Debian's python3-matplotlib), driven by tools/report/auvlab_report.py;
// this side finds the script and the interpreter and reports failures as errors. Output, in
// DIR/report/: convergence.{png,svg}, path_length.{png,svg} (and table), rates.{png,svg},
// ablation.{png,svg}, trajectories_*.{png,svg}, cells.csv (one row per cell, the numbers of its
// summary.json), report.md and report.html.

#include <string>

namespace auvlab {

struct ReportOptions {
  std::string experiment_dir;
  std::string python = "/usr/bin/python3";  // Debian's, with python3-matplotlib
};

/// Where the report script is: $AUVLAB_REPORT_SCRIPT, the source tree, or the install tree.
std::string reportScript();
/// The `auvlab` binary the report script calls: this process when it is auvlab, else the one of the same
/// build or installed tree.
std::string auvlabBinary();

/// Writes DIR/report/. Throws ConfigError when DIR is not an experiment directory, and
/// std::runtime_error when the script fails.
void writeReport(const ReportOptions& options);

}  // namespace auvlab
