#include "auvlab/app/experiment_cost.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#include "auvlab/app/seed_roles.h"
#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/process.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/env/observation.h"
#include "auvlab/scene/scene_loader.h"
#include "child_commands.h"

namespace auvlab {
namespace fs = std::filesystem;

std::string rateKey(const ExperimentAgent& a) {
  std::vector<std::string> params;
  for (const auto& p : a.params)
    if (p.key != "seed") params.push_back(p.key + "=" + p.value);
  std::sort(params.begin(), params.end());
  std::string key = a.name;
  if (!params.empty()) {
    key += "{";
    for (std::size_t i = 0; i < params.size(); ++i) key += (i ? "," : "") + params[i];
    key += "}";
  }
  return a.supervisor.empty() ? key : key + "+" + a.supervisor;
}

std::string defaultRatesFile(const std::string& experiment_file) {
  return (fs::absolute(experiment_file).parent_path() / "rates.json").string();
}

namespace {
/// The scene of a cell as its processes load it: step limit and observation size.
struct CellScene {
  int max_steps = 0;
  int dim = 0;
};

CellScene cellScene(const ExperimentCell& c) {
  std::vector<std::string> overrides;
  for (const auto& p : c.scene->set) overrides.push_back(p.key + "=" + p.value);
  const SceneConfig scene = loadScene(c.scene->file, overrides);
  return {scene.episode.max_steps, presetLayout(scene.observation.preset).dim()};
}

nlohmann::json readRates(const std::string& file, bool must_exist) {
  if (pathKind(file) != PathKind::File) {
    if (!must_exist) return {{"format", "auvlab-rates"}, {"version", 1}, {"rates", nlohmann::json::object()}};
    throw ConfigError(
        SourceLocation{file, 0, 0},
        "no measured rates (measure them: `auvlab experiment FILE --measure-rates --out WORK`)");
  }
  nlohmann::json j = nlohmann::json::parse(readTextFile(file), nullptr, false);
  if (!j.is_object() || !j.value("format", nlohmann::json()).is_string() ||
      j.value("format", "") != "auvlab-rates" || !j.contains("rates") || !j["rates"].is_object())
    throw ConfigError(SourceLocation{file, 0, 0}, "not an auvlab rates file");
  // Each entry as the estimate reads it: a mapping whose rates and fractions are numbers, its source text.
  for (const auto& [key, r] : j["rates"].items()) {
    bool ok = r.is_object() && (!r.contains("source") || r["source"].is_string());
    for (const char* number : {"train_steps_per_s", "eval_steps_per_s", "train_fraction", "eval_fraction"})
      ok = ok && (!r.contains(number) || r[number].is_number());
    if (!ok)
      throw ConfigError(SourceLocation{file, 0, 0},
                        "rates." + key + ": not a rate entry (a mapping of numbers; edited by hand?)");
  }
  return j;
}

/// The rate entry of an agent at an observation size: exact, else the same agent at the nearest
/// size (marked approximate); null when the agent was never measured.
/// A rates entry's key: the agent's rate key and the observation size, "key/dim".
std::string rateEntry(const std::string& key, int dim) {
  return key + "/" + std::to_string(dim);
}

/// The agent's rate key and the observation size of an entry's key; nothing without a "/dim" suffix.
std::optional<std::pair<std::string, int>> splitRateEntry(const std::string& entry) {
  const auto slash = entry.rfind('/');
  if (slash == std::string::npos || slash + 1 == entry.size() ||
      entry.find_first_not_of("0123456789", slash + 1) != std::string::npos)
    return std::nullopt;
  return std::pair{entry.substr(0, slash), std::stoi(entry.substr(slash + 1))};
}

const nlohmann::json* findRate(const nlohmann::json& rates, const std::string& key, int dim,
                               bool* approximate) {
  const std::string exact = rateEntry(key, dim);
  if (rates.contains(exact)) return &rates[exact];
  const nlohmann::json* best = nullptr;
  int best_gap = 1 << 30;
  for (const auto& [k, v] : rates.items()) {
    const auto entry = splitRateEntry(k);
    if (!entry || entry->first != key) continue;
    const int gap = std::abs(entry->second - dim);
    if (gap < best_gap) best = &v, best_gap = gap;
  }
  *approximate = best != nullptr;
  return best;
}

struct CellCost {
  double train_s = 0, eval_s = 0;
  bool measured = false, approximate = false, from_cells = false;
};

CellCost cellCost(const ExperimentConfig& config, const ExperimentCell& c, const nlohmann::json& rates) {
  CellCost cost;
  const CellScene scene = cellScene(c);
  const nlohmann::json* r = findRate(rates, rateKey(*c.agent), scene.dim, &cost.approximate);
  if (!r) return cost;
  cost.measured = true;
  cost.from_cells = r->value("source", std::string()).rfind("cells", 0) == 0;
  if (c.learner && c.trains_with.empty())
    cost.train_s = c.train_episodes * r->value("train_fraction", 1.0) * scene.max_steps /
                   std::max(1e-9, r->value("train_steps_per_s", 1.0));
  const double evals = 1.0 + static_cast<double>(c.eval_at.size());
  cost.eval_s = evals * config.eval_episodes * r->value("eval_fraction", 1.0) * scene.max_steps /
                std::max(1e-9, r->value("eval_steps_per_s", 1.0));
  return cost;
}

std::string hours(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", seconds / 3600.0);
  return buf;
}
}  // namespace

std::string gridCostEstimate(const ExperimentConfig& config, const std::vector<ExperimentCell>& cells,
                             const std::string& rates_file, int cores) {
  const nlohmann::json file = readRates(rates_file, /*must_exist=*/true);
  std::map<std::string, std::pair<int, double>> by_agent;  // label -> cells, seconds
  std::vector<std::string> missing, approximate;
  std::set<std::string> from_cells;
  double total = 0, longest = 0;
  for (const auto& c : cells) {
    const CellCost cost = cellCost(config, c, file["rates"]);
    if (!cost.measured) {
      if (std::find(missing.begin(), missing.end(), c.agent->label) == missing.end())
        missing.push_back(c.agent->label);
      continue;
    }
    if (cost.approximate &&
        std::find(approximate.begin(), approximate.end(), c.agent->label) == approximate.end())
      approximate.push_back(c.agent->label);
    if (cost.from_cells) from_cells.insert(c.agent->label);
    auto& [n, s] = by_agent[c.agent->label];
    ++n;
    s += cost.train_s + cost.eval_s;
    total += cost.train_s + cost.eval_s;
    longest = std::max(longest, cost.train_s + cost.eval_s);
  }
  std::ostringstream out;
  out << "estimated cost of " << config.name << " (" << cells.size() << " cells), from the rates in "
      << rates_file << " (revision " << file.value("revision", std::string("?")) << "):\n";
  for (const auto& [label, v] : by_agent)
    out << "  " << label << ": " << v.first << " cells, " << hours(v.second) << " core-hours"
        << (from_cells.count(label) ? " (rates of finished cells)" : "") << "\n";
  out << "  total: " << hours(total) << " core-hours; wall time at least "
      << hours(std::max(total / cores, longest)) << " h on " << cores << " cores, "
      << hours(std::max(total / 64, longest))
      << " h on a 64-core partition (the longest cell: " << hours(longest) << " h)\n";
  for (const auto& label : approximate)
    out << "  note: " << label << " was measured at another observation size; its nearest is used\n";
  if (!from_cells.empty())
    out << "  note: rates of finished cells are wall-clock rates; where the machine was shared they are "
           "lower than the cores give, and those agents' hours an upper bound\n";
  for (const auto& label : missing)
    out << "  not counted: " << label << " has no measured rate (--measure-rates measures it)\n";
  return out.str();
}

namespace {
/// What one run directory measured: its steps per second, mean episode length over the step limit and
/// episodes.
struct RunRate {
  double steps_per_s = 0, fraction = 1, steps = 0;
  int episodes = 0;
  std::string revision;  // of the binary that ran it
};

RunRate measured(const fs::path& run, int max_steps) {
  const auto summary = nlohmann::json::parse(readTextFile((run / "summary.json").string()), nullptr, false);
  std::ifstream rows(run / "episodes.csv");
  std::string line;
  std::getline(rows, line);
  RunRate r;
  while (std::getline(rows, line)) {
    std::stringstream fields(line);
    std::string episode, ret, s;
    std::getline(fields, episode, ',');
    std::getline(fields, ret, ',');
    std::getline(fields, s, ',');
    r.steps += std::stod(s);
    ++r.episodes;
  }
  r.steps_per_s = summary.is_object() ? summary.value("env_steps_per_second", 0.0) : 0.0;
  r.revision = summary.is_object() ? summary.value("git_revision", std::string()) : std::string();
  if (r.episodes > 0) r.fraction = r.steps / r.episodes / std::max(1, max_steps);
  return r;
}

/// One probe: a short training (learners) and a short greedy evaluation of `c`'s agent on its scene.
nlohmann::json probeRate(const ExperimentCell& c, const ExperimentOptions& o, const fs::path& dir,
                         int episodes) {
  const CellScene scene = cellScene(c);
  const std::string log = (dir / "log.txt").string();
  nlohmann::json rate = {{"episodes", episodes}};
  RunChild eval{o.plugin_libraries, c.scene->file, kTuningEvalSeed, std::max(2, episodes / 2),
                (dir / "eval").string()};
  eval.flags = {"--no-trajectories", "--overwrite"};
  eval.supervisor = c.agent->supervisor;
  eval.overrides = c.overrides;
  if (c.learner) {
    TrainChild train{o.plugin_libraries, c.scene->file, kTuningTrainSeedFirst, episodes,
                     (dir / "train").string()};
    train.checkpoint_every = episodes;
    train.overrides = c.overrides;
    fs::remove_all(dir / "train");
    if (runSelfLogged(trainArgs(train), log) != 0)
      throw ConfigError(SourceLocation{log, 0, 0}, "the rate probe of " + rateKey(*c.agent) + " failed");
    const RunRate train_rate = measured(dir / "train", scene.max_steps);
    rate["train_steps_per_s"] = train_rate.steps_per_s;
    rate["train_fraction"] = train_rate.fraction;
    eval.checkpoint = (dir / "train" / "checkpoints").string();
  }
  if (runSelfLogged(runArgs(eval), log) != 0)
    throw ConfigError(SourceLocation{log, 0, 0}, "the rate probe of " + rateKey(*c.agent) + " failed");
  const RunRate eval_rate = measured(dir / "eval", scene.max_steps);
  rate["eval_steps_per_s"] = eval_rate.steps_per_s;
  rate["eval_fraction"] = eval_rate.fraction;
  return rate;
}

/// Totals of finished runs of one rate key: steps, seconds and the fraction's sum, training and
/// evaluation apart.
struct RunTotals {
  double steps = 0, seconds = 0, fraction = 0;
  int runs = 0;
  std::set<std::string> revisions;
  void add(const fs::path& run, int max_steps) {
    if (pathKind((run / "summary.json").string()) != PathKind::File) return;
    const RunRate r = measured(run, max_steps);
    if (r.steps_per_s <= 0) return;
    steps += r.steps;
    seconds += r.steps / r.steps_per_s;
    fraction += r.fraction;
    ++runs;
    revisions.insert(r.revision);
  }
};

/// The rate entry of finished cells: steps over seconds of all their runs (a wall-clock rate: on a
/// shared machine it is lower than the cores could give, so the estimate from it is an upper bound).
nlohmann::json cellsRate(const RunTotals& train, const RunTotals& eval, int cells) {
  std::set<std::string> revisions = eval.revisions;
  revisions.insert(train.revisions.begin(), train.revisions.end());
  nlohmann::json rate = {{"source", "cells"}, {"cells", cells}, {"revisions", revisions}};
  if (train.runs > 0) {
    rate["train_steps_per_s"] = train.steps / train.seconds;
    rate["train_fraction"] = train.fraction / train.runs;
  }
  rate["eval_steps_per_s"] = eval.steps / eval.seconds;
  rate["eval_fraction"] = eval.fraction / eval.runs;
  return rate;
}

/// The probe entries of an agent that has finished cells at another observation size scaled by what
/// the cells measured against the probe there: a probe's rate times (cells' rate / probe's rate) at the
/// nearest size with cells, the cells' fractions. Marked "cells-calibrated" with the size they scale from.
void calibrateProbes(nlohmann::json& rates) {
  std::map<std::string, std::vector<std::pair<int, std::string>>> cells_of;  // agent key -> (dim, entry key)
  for (const auto& [k, v] : rates.items()) {
    const auto entry = splitRateEntry(k);
    if (entry && v.value("source", std::string()) == "cells" && v.contains("probe"))
      cells_of[entry->first].emplace_back(entry->second, k);
  }
  for (auto& [k, v] : rates.items()) {
    const auto entry = splitRateEntry(k);
    const auto it = entry ? cells_of.find(entry->first) : cells_of.end();
    const std::string source = v.value("source", std::string());
    if (it == cells_of.end() || source == "cells") continue;
    const nlohmann::json probe = source == "cells-calibrated" ? v["probe"] : v;
    const int dim = entry->second;
    const auto& [from_dim, from] = *std::min_element(
        it->second.begin(), it->second.end(),
        [&](auto& a, auto& b) { return std::abs(a.first - dim) < std::abs(b.first - dim); });
    const nlohmann::json& measured = rates[from];
    nlohmann::json out = {{"source", "cells-calibrated"}, {"calibrated_from", from}, {"probe", probe}};
    for (const char* phase : {"train", "eval"}) {
      const std::string rate = std::string(phase) + "_steps_per_s",
                        fraction = std::string(phase) + "_fraction";
      if (!measured.contains(rate) || !probe.contains(rate)) continue;
      out[rate] =
          probe[rate].get<double>() * measured[rate].get<double>() / measured["probe"][rate].get<double>();
      out[fraction] = measured[fraction];
    }
    v = out;
  }
}
}  // namespace

int ratesFromCells(const ExperimentOptions& o, const ExperimentConfig& config, const PluginRegistry& registry,
                   const std::string& rates_file) {
  if (o.out_dir.empty())
    throw ConfigError("--rates-from-cells: --out DIR (the grid's directory) is required");
  const auto cells = experimentCells(config, registry, o.out_dir);
  checkExperimentDirectory(o, config, cells);
  std::map<std::string, std::tuple<RunTotals, RunTotals, int>> by_key;  // key/dim -> train, eval, cells
  for (const auto& c : cells) {
    const fs::path dir(c.dir);
    if (pathKind((dir / "cell.json").string()) != PathKind::File) continue;  // unfinished
    const CellScene scene = cellScene(c);
    auto& [train, eval, n] = by_key[rateEntry(rateKey(*c.agent), scene.dim)];
    ++n;
    if (c.learner && c.trains_with.empty()) train.add(dir / "train", scene.max_steps);
    eval.add(dir / "eval", scene.max_steps);
    for (const int budget : c.eval_at) eval.add(dir / ("eval-" + std::to_string(budget)), scene.max_steps);
  }
  nlohmann::json file = readRates(rates_file, /*must_exist=*/false);
  int written = 0;
  for (const auto& [key, totals] : by_key) {
    const auto& [train, eval, n] = totals;
    if (eval.runs == 0) continue;
    nlohmann::json rate = cellsRate(train, eval, n);
    if (file["rates"].contains(key) && file["rates"][key].value("source", std::string()) != "cells")
      rate["probe"] = file["rates"][key];  // what the probe of this key measured, kept beside it
    file["rates"][key] = rate;
    ++written;
  }
  calibrateProbes(file["rates"]);
  file["cells_command"] = "auvlab experiment " + o.file + " --rates-from-cells --out " + o.out_dir;
  writeFileAtomic(rates_file, file.dump(2) + "\n");
  std::cout << "wrote " << rates_file << " (" << written
            << " agents and observation sizes from the finished cells of " << o.out_dir << ")\n";
  return kExitOk;
}

int measureAgentRates(const ExperimentOptions& o, const ExperimentConfig& config,
                      const PluginRegistry& registry, const std::string& rates_file, int episodes) {
  if (o.out_dir.empty())
    throw ConfigError("--measure-rates: --out WORK is required (the probes' runs go there)");
  if (episodes < 2) throw ConfigError("--rate-episodes must be at least 2");
  if (pathKind(fs::path(o.out_dir) / "experiment.json") != PathKind::Missing)
    throw ConfigError(
        SourceLocation{o.out_dir, 0, 0},
        "--measure-rates: --out is a grid's directory; the probes' runs go into a scratch folder "
        "of their own (the grid's finished cells give rates with --rates-from-cells)");
  nlohmann::json file = readRates(rates_file, /*must_exist=*/false);
  std::map<std::string, const ExperimentCell*> probes;  // key/dim -> a cell of it
  const auto cells = experimentCells(config, registry, o.out_dir);
  for (const auto& c : cells) probes.emplace(rateEntry(rateKey(*c.agent), cellScene(c).dim), &c);
  int done = 0;
  for (const auto& [key, cell] : probes) {
    if (stopRequested())
      throw Interrupted("--measure-rates stopped by a signal; the rates measured so far are kept");
    std::string folder = key;
    for (char& ch : folder)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.') ch = '_';
    const fs::path dir = fs::path(o.out_dir) / "rates" / folder;
    makeRealDirectory(dir);
    spdlog::info("rates: {}/{} {} ...", ++done, probes.size(), key);
    file["rates"][key] = probeRate(*cell, o, dir, episodes);
    file["revision"] = gitRevision();
    file["command"] =
        "auvlab experiment " + o.file + " --measure-rates --rate-episodes " + std::to_string(episodes);
    writeFileAtomic(rates_file, file.dump(2) + "\n");  // after each probe: a stop keeps what was measured
  }
  std::cout << "wrote " << rates_file << " (" << probes.size() << " agents and observation sizes)\n";
  return kExitOk;
}

}  // namespace auvlab
