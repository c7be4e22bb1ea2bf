#include "auvlab/run/slurm_backend.h"

#include <spdlog/spdlog.h>

#include <cctype>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/process.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
fs::path slurmDir(const ExperimentOptions& o) {
  return fs::absolute(o.out_dir) / "slurm";
}

std::string joinQuoted(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) out += (out.empty() ? "" : " ") + shellQuote(a);
  return out;
}

/// A Slurm job name from the experiment's name (anything but [A-Za-z0-9._-] becomes '_').
std::string jobName(const std::string& name) {
  std::string out = "auvlab-" + name;
  for (char& ch : out)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-') ch = '_';
  return out;
}

/// The #SBATCH lines every script shares: the user's --slurm-arg options come last, so they win.
std::string commonHeader(const SlurmOptions& slurm) {
  std::string out;
  for (const auto& arg : slurm.sbatch_args) out += "#SBATCH " + arg + "\n";
  return out;
}

void checkSbatchArgs(const SlurmOptions& slurm) {
  for (const auto& arg : slurm.sbatch_args)
    if (arg.empty() || arg[0] != '-' || arg.find_first_of("\n\r") != std::string::npos)
      throw ConfigError("--slurm-arg '" + arg +
                        "': give one sbatch option per --slurm-arg, as --slurm-arg=--partition=P");
  if (slurm.max_parallel < 0) throw ConfigError("--max-parallel must be at least 0 (0: no limit)");
}

/// The job id in sbatch --parsable's output ("123" or "123;cluster").
std::string parsedJobId(const CommandResult& r, const std::string& what) {
  std::string id = r.out.substr(0, r.out.find_first_of(";\n"));
  if (r.exit_code != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw ConfigError("sbatch refused the " + what + " (exit " + std::to_string(r.exit_code) + "): " + r.err +
                      r.out);
  return id;
}

nlohmann::json readSubmissions(const fs::path& file) {
  const std::string text = readTextFile(file.string());
  return text.empty() ? nlohmann::json::array() : nlohmann::json::parse(text);
}
}  // namespace

std::string slurmArrayScript(const ExperimentOptions& o, const SlurmOptions& slurm, const std::string& name,
                             const std::vector<std::string>& cell_ids, const std::string& plugin_path) {
  const fs::path logs = slurmDir(o) / "logs";
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# auvlab experiment '" << jobName(name).substr(7)
    << "': one Slurm array task per cell (task i runs cells[i]).\n"
    << "# Written by `auvlab experiment --backend slurm` at revision " << gitRevision() << ".\n"
    << "# Submitting the same command again skips finished cells; interrupted ones resume.\n"
    << "#SBATCH --job-name=" << jobName(name) << "\n"
    << "#SBATCH --array=0-" << cell_ids.size() - 1
    << (slurm.max_parallel > 0 ? "%" + std::to_string(slurm.max_parallel) : "") << "\n"
    << "#SBATCH --output=" << (logs / "%A_%a.out").string() << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "# Warned " << kSlurmGraceSeconds
    << " s before its time limit, a cell finishes its episode and checkpoints;\n"
    << "# preempted or requeued, the task starts again and the cell resumes from that checkpoint.\n"
    << "#SBATCH --signal=B:TERM@" << kSlurmGraceSeconds << "\n"
    << "#SBATCH --requeue\n"
    << commonHeader(slurm) << "set -euo pipefail\n"
    << "export AUVLAB_PLUGIN_PATH=" << shellQuote(plugin_path) << "\n"
    << "export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}\n"
    << "cells=(\n";
  for (const auto& id : cell_ids) s << "  " << id << "\n";
  s << ")\n"
    << "exec " << joinQuoted(cellCommand(o)) << " \"${cells[$SLURM_ARRAY_TASK_ID]}\"\n";
  return s.str();
}

std::string slurmReportScript(const ExperimentOptions& o, const SlurmOptions& slurm,
                              const std::string& name) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# auvlab experiment '" << jobName(name).substr(7)
    << "': the report, once every array task has ended (afterany).\n"
    << "#SBATCH --job-name=" << jobName(name) << "-report\n"
    << "#SBATCH --output=" << (slurmDir(o) / "logs" / "report-%j.out").string() << "\n"
    << "#SBATCH --cpus-per-task=1\n"
    << commonHeader(slurm) << "set -euo pipefail\n"
    << "exec " << joinQuoted({selfExecutable(), "report", fs::absolute(o.out_dir).string()}) << "\n";
  return s.str();
}

int submitExperimentToSlurm(const ExperimentOptions& o, const SlurmOptions& slurm,
                            const PluginRegistry& registry) {
  checkSbatchArgs(slurm);
  // A dry run writes nothing: it checks the file and lists the cells, as --check does.
  ExperimentConfig config;
  std::vector<ExperimentCell> cells;
  if (slurm.dry_run) {
    config = loadExperiment(o.file, registry);
    cells = experimentCells(config, registry, o.out_dir);
  } else {
    cells = prepareExperiment(o, registry, config);
  }
  const auto queued = slurm.dry_run ? std::map<std::string, SlurmTaskState>{} : slurmTaskStates(o.out_dir);
  std::vector<std::string> ids;
  int done = 0, in_slurm = 0;
  for (const auto& c : cells) {
    if (fs::exists(fs::path(c.dir) / "cell.json")) {
      ++done;
    } else if (const auto it = queued.find(c.id());
               it != queued.end() && (it->second.queued() || it->second.running())) {
      ++in_slurm;
    } else {
      ids.push_back(c.id());
    }
  }
  std::cerr << "experiment " << config.name << ": " << cells.size() << " cells, " << done << " done, "
            << in_slurm << " queued or running in Slurm, " << ids.size() << " to submit\n";
  if (ids.empty()) return kExitOk;

  std::string plugin_path;
  for (const auto& dir : registry.searchPath())
    plugin_path += (plugin_path.empty() ? "" : ":") + fs::absolute(dir).string();
  const fs::path dir = slurmDir(o), record = dir / "submissions.json";
  nlohmann::json submissions = readSubmissions(record);
  const std::string k = std::to_string(submissions.size() + 1);
  const fs::path array_script = dir / ("array-" + k + ".sbatch"),
                 report_script = dir / ("report-" + k + ".sbatch");
  const std::string array_text = slurmArrayScript(o, slurm, config.name, ids, plugin_path);
  const std::string report_text = slurmReportScript(o, slurm, config.name);
  const std::vector<std::string> array_cmd{"sbatch", "--parsable", array_script.string()};
  if (slurm.dry_run) {
    std::cout << "# " << array_script.string() << "\n"
              << array_text << "\n# " << report_script.string() << "\n"
              << report_text << "\n# submitted with\n"
              << joinQuoted(array_cmd) << "\n"
              << "sbatch --parsable --dependency=afterany:<array job id> "
              << shellQuote(report_script.string()) << "\n";
    return kExitOk;
  }
  fs::create_directories(dir / "logs");
  writeFileAtomic(array_script.string(), array_text);
  writeFileAtomic(report_script.string(), report_text);
  const std::string array_job = parsedJobId(runCommand(array_cmd), "array job " + array_script.string());
  const std::string report_job = parsedJobId(
      runCommand({"sbatch", "--parsable", "--dependency=afterany:" + array_job, report_script.string()}),
      "report job " + report_script.string());
  submissions.push_back({{"array_job", array_job},
                         {"report_job", report_job},
                         {"array_script", array_script.string()},
                         {"report_script", report_script.string()},
                         {"cells", ids}});
  writeFileAtomic(record.string(), submissions.dump(2) + "\n");
  std::cout << "submitted array job " << array_job << " (" << ids.size() << " tasks) and report job "
            << report_job << "; follow it with: auvlab experiment " << o.out_dir << " --status\n";
  return kExitOk;
}

std::map<std::string, SlurmTaskState> slurmTaskStates(const std::string& out_dir, bool* available) {
  std::map<std::string, SlurmTaskState> out;
  if (available) *available = false;
  const fs::path dir = fs::absolute(out_dir) / "slurm";
  const nlohmann::json submissions = readSubmissions(dir / "submissions.json");
  if (submissions.empty()) return out;
  // "<array>_<task>" -> cell id, newest submission last so that it wins.
  std::map<std::string, std::string> cell_of;
  std::set<std::string> arrays;
  for (const auto& s : submissions) {
    const std::string job = s["array_job"];
    arrays.insert(job);
    for (std::size_t i = 0; i < s["cells"].size(); ++i)
      cell_of[job + "_" + std::to_string(i)] = s["cells"][i];
  }
  auto note = [&](const std::string& task, const std::string& state, const std::string& reason) {
    const auto it = cell_of.find(task);
    if (it == cell_of.end()) return;
    out[it->second] = {task, state, reason, (dir / "logs" / (task + ".out")).string()};
  };
  // sacct first (finished tasks, where accounting is on), then squeue (queued and running) over it.
  for (const auto& job : arrays) {
    const CommandResult acct = runCommand({"sacct", "-n", "-P", "-X", "-j", job, "-o", "JobID,State"});
    if (acct.exit_code != 0) continue;
    std::stringstream lines(acct.out);
    for (std::string line; std::getline(lines, line);) {
      const auto bar = line.find('|');
      if (bar != std::string::npos)
        note(line.substr(0, bar), line.substr(bar + 1, line.find(' ', bar) - bar - 1), "");
    }
  }
  const CommandResult queue = runCommand({"squeue", "-h", "-r", "-o", "%i|%T|%R"});
  if (queue.exit_code != 0) return out;
  if (available) *available = true;
  std::stringstream lines(queue.out);
  for (std::string line; std::getline(lines, line);) {
    std::stringstream fields(line);
    std::string task, state, reason;
    std::getline(fields, task, '|');
    std::getline(fields, state, '|');
    std::getline(fields, reason);  // for a running task, its node list
    if (state != "PENDING" || reason == "(None)") reason.clear();
    if (reason.size() > 2 && reason.front() == '(') reason = reason.substr(1, reason.size() - 2);
    note(task, state, reason);
  }
  return out;
}

}  // namespace auvlab
