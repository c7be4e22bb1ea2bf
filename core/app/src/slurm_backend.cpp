#include "auvlab/app/slurm_backend.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/process.h"
#include "json_record.h"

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

bool isControl(unsigned char ch) {
  return ch < 0x20 || ch == 0x7f;
}

/// `text` for a message: control characters as \n, \r, \t or \xNN.
std::string visible(const std::string& text) {
  std::string out;
  for (const unsigned char ch : text) {
    if (!isControl(ch)) {
      out += static_cast<char>(ch);
      continue;
    }
    char code[8];
    std::snprintf(code, sizeof code, "\\x%02x", ch);
    out += ch == '\n' ? "\\n" : ch == '\r' ? "\\r" : ch == '\t' ? "\\t" : code;
  }
  return out;
}

/// Refuses a string for a batch script that holds a control character: a newline ends an #SBATCH line
/// and starts a shell line, sbatch refuses a script with a CR ("DOS line breaks"), and none has a use in
/// a path or an option.
void checkPrintable(const std::string& what, const std::string& text) {
  if (std::any_of(text.begin(), text.end(),
                  [](char ch) { return isControl(static_cast<unsigned char>(ch)); }))
    throw ConfigError(what + " '" + visible(text) +
                      "': holds a control character (a newline, CR, tab ...), which a batch script cannot "
                      "hold safely");
}

/// `value` as sbatch's #SBATCH parser (Slurm 22.05) reads it back as one argument: bare when it holds
/// only characters that parser copies as they are, else in double quotes with '\' and '"' escaped by a
/// backslash. Inside the quotes a space, tab, '#', '\'' or the word "hetjob" is plain text; outside
/// them a backslash escapes no space, and "hetjob" alone separates the components of a
/// heterogeneous job. Measured with `sbatch --test-only -vvv` (tests/slurm/test_slurm.cpp).
std::string directiveValue(const std::string& value) {
  static const std::string kBare = "._/:@,+=%-";
  const bool bare = std::all_of(value.begin(), value.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || kBare.find(ch) != std::string::npos;
  });
  if (bare) return value;
  std::string out = "\"";
  for (const char ch : value) {
    if (ch == '\\' || ch == '"') out += '\\';
    out += ch;
  }
  return out + "\"";
}

/// An #SBATCH --output line: `dir` (a path, its '%' doubled: a single one starts a replacement such as
/// %A) and the file name `pattern` (whose replacements are meant).
std::string outputDirective(const fs::path& dir, const std::string& pattern) {
  std::string path;
  for (const char ch : dir.string()) path += ch == '%' ? std::string("%%") : std::string(1, ch);
  return "#SBATCH --output=" + directiveValue(path + "/" + pattern) + "\n";
}

/// Whether `name` names an sbatch option: --word[-word...] or -x (a letter).
bool isOptionName(const std::string& name) {
  const auto letter = [](char ch) { return std::isalpha(static_cast<unsigned char>(ch)) != 0; };
  const auto word = [](char ch) { return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-'; };
  if (name.size() == 2) return name[0] == '-' && letter(name[1]);
  return name.size() > 2 && name.rfind("--", 0) == 0 && letter(name[2]) &&
         std::all_of(name.begin() + 2, name.end(), word);
}

/// Whether `name` is, or abbreviates (sbatch takes a unique prefix of a long option), one of the options
/// the backend sets itself: the task array, and where the tasks' logs go and how.
bool isBackendOption(const std::string& name) {
  static const char* const kOwn[] = {"--array", "--output", "--error", "--open-mode", "--wrap"};
  if (name.size() == 2) return name == "-a" || name == "-o" || name == "-e";
  return std::any_of(std::begin(kOwn), std::end(kOwn),
                     [&](const char* own) { return std::string(own).rfind(name, 0) == 0; });
}

/// One --slurm-arg as an #SBATCH line: the option's name as given (--name or -x), its value quoted so
/// that the line is exactly one sbatch option whatever the value holds.
std::string slurmArgDirective(const std::string& arg) {
  const bool is_long = arg.rfind("--", 0) == 0;
  const std::size_t name_end = is_long ? std::min(arg.find('='), arg.size()) : 2;
  const std::string name = arg.substr(0, name_end);
  if (!isOptionName(name))
    throw ConfigError("--slurm-arg '" + visible(arg) +
                      "': give one sbatch option per --slurm-arg, as --slurm-arg=--partition=P");
  // sbatch reads a short option without a value followed by more letters as several options (getopt):
  // -Ha0-3 is -H -a 0-3, which would set the array after all.
  static const std::string kFlags = "HOQsvWhV";
  if (!is_long && arg.size() > 2 && kFlags.find(arg[1]) != std::string::npos)
    throw ConfigError("--slurm-arg '" + visible(arg) + "': " + name +
                      " takes no value; give one sbatch option per --slurm-arg, as --slurm-arg=" + name);
  if (isBackendOption(name))
    throw ConfigError("--slurm-arg '" + visible(arg) + "': " + name +
                      " is the backend's own (the task array, the tasks' logs); "
                      "give other sbatch options");
  if (name_end >= arg.size()) return "#SBATCH " + name + "\n";
  const std::string value = arg.substr(is_long ? name_end + 1 : name_end);
  return "#SBATCH " + name + (is_long ? "=" : "") + directiveValue(value) + "\n";
}

/// The #SBATCH lines every script shares: the user's --slurm-arg options come last, so they win.
std::string commonHeader(const SlurmOptions& slurm) {
  std::string out;
  for (const auto& arg : slurm.sbatch_args) out += slurmArgDirective(arg);
  return out;
}

void checkSbatchArgs(const SlurmOptions& slurm) {
  for (const auto& arg : slurm.sbatch_args) {
    checkPrintable("--slurm-arg", arg);
    slurmArgDirective(arg);
  }
  if (slurm.max_parallel < 0) throw ConfigError("--max-parallel must be at least 0 (0: no limit)");
}

/// Every string of a user's that the scripts hold, checked before anything is written. Quoting takes
/// care of the rest (shellQuote for bash, directiveValue for sbatch), but not of a control character,
/// nor of a backslash in --out: in sbatch's file name pattern a backslash turns every replacement
/// (%A_%a) off and is dropped, so every task's log would go to one file in a folder that is not there
/// (the job fails to start; seen on Slurm 22.05).
void checkScriptStrings(const ExperimentOptions& o, const std::string& plugin_path) {
  const std::string out = fs::absolute(o.out_dir).string();
  checkPrintable("--out", out);
  if (out.find('\\') != std::string::npos)
    throw ConfigError("--out '" + out +
                      "': holds a backslash, which Slurm's output file names cannot hold (it turns off the "
                      "%A_%a of the tasks' logs); give a directory without one");
  checkPrintable("the experiment file", fs::absolute(o.file).string());
  for (const auto& lib : o.plugin_libraries) checkPrintable("--plugin", fs::absolute(lib).string());
  checkPrintable("the plugin search path (AUVLAB_PLUGIN_PATH)", plugin_path);
  checkPrintable("the auvlab binary's path", selfExecutable());
}

std::string pluginSearchPath(const PluginRegistry& registry) {
  std::string path;
  for (const auto& dir : registry.searchPath())
    path += (path.empty() ? "" : ":") + fs::absolute(dir).string();
  return path;
}

/// Slurm's largest job array (MaxArraySize in `scontrol show config`: one array's indices run below
/// it); Slurm's default, 1001, when scontrol does not say (a dry run without a cluster).
std::size_t maxArraySize() {
  const CommandResult r = runCommand({"scontrol", "show", "config"});
  std::stringstream lines(r.exit_code == 0 ? r.out : "");
  for (std::string line; std::getline(lines, line);) {
    const auto eq = line.find('=');
    if (line.rfind("MaxArraySize", 0) != 0 || eq == std::string::npos) continue;
    char* end = nullptr;
    const unsigned long long most = std::strtoull(line.c_str() + eq + 1, &end, 10);
    if (end != line.c_str() + eq + 1 && *end == '\0') return static_cast<std::size_t>(most);
  }
  return 1001;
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
  nlohmann::json j = readJsonRecord(file, nlohmann::json::array());
  if (!j.is_array()) throw ConfigError(SourceLocation{file.string(), 0, 0}, "not a list of submissions");
  return j;
}

/// The cells to submit: neither done nor queued or running in Slurm (a dry run does not ask Slurm).
std::vector<std::string> cellsToSubmit(const ExperimentOptions& o, const SlurmOptions& slurm,
                                       const ExperimentConfig& config,
                                       const std::vector<ExperimentCell>& cells) {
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
  return ids;
}

/// The cells in arrays of at most MaxArraySize tasks. Without --max-parallel they are queued at once;
/// with it, each array waits for the one before it (afterany), so that N tasks at most run at a time.
std::vector<std::vector<std::string>> arrayParts(const std::vector<std::string>& ids,
                                                 const SlurmOptions& slurm) {
  const std::size_t most = maxArraySize();
  if (most == 0)
    throw ConfigError(
        "this cluster runs no job arrays (MaxArraySize = 0 in `scontrol show config`); the "
        "Slurm backend submits one array task per cell");
  std::vector<std::vector<std::string>> parts;
  for (std::size_t i = 0; i < ids.size(); i += most)
    parts.emplace_back(ids.begin() + static_cast<long>(i),
                       ids.begin() + static_cast<long>(std::min(ids.size(), i + most)));
  if (parts.size() > 1)
    std::cerr << ids.size() << " cells are more than one job array holds on this cluster (MaxArraySize "
              << most << "): " << parts.size() << " arrays"
              << (slurm.max_parallel > 0 ? ", each after the one before it, so that --max-parallel holds"
                                         : "")
              << "\n";
  return parts;
}

/// One batch script of a submission and, for an array, its cells.
struct Batch {
  fs::path script;
  std::string text;
  std::vector<std::string> cells;
};

/// The arrays' scripts, numbered on from the submissions DIR holds, and the report's (the last number).
std::vector<Batch> plannedBatches(const ExperimentOptions& o, const SlurmOptions& slurm,
                                  const std::string& name, const std::vector<std::vector<std::string>>& parts,
                                  const std::string& plugin_path, std::size_t submitted) {
  std::vector<Batch> batches;
  for (const auto& part : parts) {
    const std::string k = std::to_string(submitted + batches.size() + 1);
    batches.push_back({slurmDir(o) / ("array-" + k + ".sbatch"),
                       slurmArrayScript(o, slurm, name, part, plugin_path), part});
  }
  batches.push_back({slurmDir(o) / ("report-" + std::to_string(submitted + parts.size()) + ".sbatch"),
                     slurmReportScript(o, slurm, name),
                     {}});
  return batches;
}

/// sbatch's command line for batch `i`: an array (after the one before it when --max-parallel chains
/// them) or, the last batch, the report (after every array). The dependencies are given to sbatch, not
/// written in the scripts, so `sbatch SCRIPT` submits a script again as it is.
std::vector<std::string> sbatchCommand(const std::vector<Batch>& batches, std::size_t i,
                                       const std::vector<std::string>& jobs, const SlurmOptions& slurm) {
  std::vector<std::string> cmd{"sbatch", "--parsable"};
  std::string after;
  if (i + 1 == batches.size()) {
    for (const auto& job : jobs) after += ":" + job;
  } else if (i > 0 && slurm.max_parallel > 0) {
    after = ":" + jobs[i - 1];
  }
  if (!after.empty()) cmd.push_back("--dependency=afterany" + after);
  cmd.push_back(batches[i].script.string());
  return cmd;
}

void printDryRun(const std::vector<Batch>& batches, const SlurmOptions& slurm) {
  for (const auto& b : batches) std::cout << "# " << b.script.string() << "\n" << b.text << "\n";
  std::cout << "# submitted with\n";
  const std::size_t arrays = batches.size() - 1;
  std::vector<std::string> jobs;
  for (std::size_t i = 0; i < arrays; ++i)
    jobs.push_back(arrays == 1 ? "<array job id>"
                               : "<job id of " + batches[i].script.filename().string() + ">");
  for (std::size_t i = 0; i < batches.size(); ++i) {  // the placeholders unquoted, the scripts quoted
    std::vector<std::string> cmd = sbatchCommand(batches, i, jobs, slurm);
    for (std::size_t k = 0; k + 1 < cmd.size(); ++k) std::cout << cmd[k] << " ";
    std::cout << shellQuote(cmd.back()) << "\n";
  }
}

/// Writes the scripts and submits them, each array's job recorded in DIR/slurm/submissions.json as soon
/// as sbatch takes it (a refusal after it must not leave a queued array unrecorded, or resubmitting
/// would run its cells twice); returns the job ids, the report's last.
std::vector<std::string> submitBatches(const ExperimentOptions& o, const SlurmOptions& slurm,
                                       const std::vector<Batch>& batches) {
  const fs::path record = slurmDir(o) / "submissions.json";
  nlohmann::json submissions = readSubmissions(record);
  requireWithin(o.out_dir, slurmDir(o) / "logs");  // a link planted at DIR/slurm must not take the scripts
  fs::create_directories(slurmDir(o) / "logs");
  for (const auto& b : batches) writeFileAtomic(b.script.string(), b.text);
  std::vector<std::string> jobs;
  for (std::size_t i = 0; i + 1 < batches.size(); ++i) {
    jobs.push_back(parsedJobId(runCommand(sbatchCommand(batches, i, jobs, slurm)),
                               "array job " + batches[i].script.string()));
    submissions.push_back({{"array_job", jobs.back()},
                           {"report_job", ""},
                           {"array_script", batches[i].script.string()},
                           {"report_script", batches.back().script.string()},
                           {"cells", batches[i].cells}});
    writeFileAtomic(record.string(), submissions.dump(2) + "\n");
  }
  const std::string report = parsedJobId(runCommand(sbatchCommand(batches, batches.size() - 1, jobs, slurm)),
                                         "report job " + batches.back().script.string());
  for (std::size_t i = submissions.size() - jobs.size(); i < submissions.size(); ++i)
    submissions[i]["report_job"] = report;
  writeFileAtomic(record.string(), submissions.dump(2) + "\n");
  jobs.push_back(report);
  return jobs;
}
}  // namespace

std::string slurmArrayScript(const ExperimentOptions& o, const SlurmOptions& slurm, const std::string& name,
                             const std::vector<std::string>& cell_ids, const std::string& plugin_path) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# auvlab experiment '" << jobName(name).substr(7)
    << "': one Slurm array task per cell (task i runs cells[i]).\n"
    << "# Written by `auvlab experiment --backend slurm` at revision " << gitRevision() << ".\n"
    << "# Submitting the same command again skips finished cells; interrupted ones resume.\n"
    << "#SBATCH --job-name=" << jobName(name) << "\n"
    << "#SBATCH --array=0-" << cell_ids.size() - 1
    << (slurm.max_parallel > 0 ? "%" + std::to_string(slurm.max_parallel) : "") << "\n"
    << outputDirective(slurmDir(o) / "logs", "%A_%a.out") << "#SBATCH --open-mode=append\n"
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
  for (const auto& id : cell_ids) s << "  " << shellQuote(id) << "\n";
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
    << outputDirective(slurmDir(o) / "logs", "report-%j.out") << "#SBATCH --cpus-per-task=1\n"
    << commonHeader(slurm) << "set -euo pipefail\n"
    << "exec " << joinQuoted({selfExecutable(), "report", fs::absolute(o.out_dir).string()}) << "\n";
  return s.str();
}

int submitExperimentToSlurm(const ExperimentOptions& o, const SlurmOptions& slurm,
                            const PluginRegistry& registry) {
  checkSbatchArgs(slurm);
  const std::string plugin_path = pluginSearchPath(registry);
  checkScriptStrings(o, plugin_path);
  // A dry run writes nothing: it checks the file and lists the cells, as --check does.
  ExperimentConfig config;
  std::vector<ExperimentCell> cells;
  std::optional<RunDirectoryLock> owner;  // held through the submission: one submitting process per DIR
  if (slurm.dry_run) {
    config = loadExperiment(o.file, registry);
    cells = experimentCells(config, registry, o.out_dir);
    checkExperimentDirectory(o, config, cells);
  } else {
    cells = prepareExperiment(o, registry, config, owner);
  }
  const std::vector<std::string> ids = cellsToSubmit(o, slurm, config, cells);
  if (ids.empty()) return kExitOk;
  const auto parts = arrayParts(ids, slurm);
  const std::size_t submitted = readSubmissions(slurmDir(o) / "submissions.json").size();
  const std::vector<Batch> batches = plannedBatches(o, slurm, config.name, parts, plugin_path, submitted);
  if (slurm.dry_run) {
    printDryRun(batches, slurm);
    return kExitOk;
  }
  const std::vector<std::string> jobs = submitBatches(o, slurm, batches);
  std::cout << "submitted array job" << (parts.size() > 1 ? "s " : " ");
  for (std::size_t i = 0; i < parts.size(); ++i)
    std::cout << (i ? ", " : "") << jobs[i] << " (" << parts[i].size() << " tasks)";
  std::cout << " and report job " << jobs.back() << "; follow it with: auvlab experiment " << o.out_dir
            << " --status\n";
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
  usingRecord(dir / "submissions.json", [&] {
    for (const auto& s : submissions) {
      const std::string job = s.at("array_job");
      arrays.insert(job);
      for (std::size_t i = 0; i < s.at("cells").size(); ++i)
        cell_of[job + "_" + std::to_string(i)] = s.at("cells").at(i);
    }
  });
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
