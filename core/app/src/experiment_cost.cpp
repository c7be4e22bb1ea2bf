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
  if (!j.is_object() || j.value("format", "") != "auvlab-rates" || !j.contains("rates") ||
      !j["rates"].is_object())
    throw ConfigError(SourceLocation{file, 0, 0}, "not an auvlab rates file");
  return j;
}

/// The rate entry of an agent at an observation size: exact, else the same agent at the nearest
/// size (marked approximate); null when the agent was never measured.
const nlohmann::json* findRate(const nlohmann::json& rates, const std::string& key, int dim,
                               bool* approximate) {
  const std::string exact = key + "/" + std::to_string(dim);
  if (rates.contains(exact)) return &rates[exact];
  const nlohmann::json* best = nullptr;
  int best_gap = 1 << 30;
  for (const auto& [k, v] : rates.items()) {
    const auto slash = k.rfind('/');
    if (slash == std::string::npos || k.substr(0, slash) != key ||
        k.find_first_not_of("0123456789", slash + 1) != std::string::npos || slash + 1 == k.size())
      continue;
    const int gap = std::abs(std::stoi(k.substr(slash + 1)) - dim);
    if (gap < best_gap) best = &v, best_gap = gap;
  }
  *approximate = best != nullptr;
  return best;
}

struct CellCost {
  double train_s = 0, eval_s = 0;
  bool measured = false, approximate = false;
};

CellCost cellCost(const ExperimentConfig& config, const ExperimentCell& c, const nlohmann::json& rates) {
  CellCost cost;
  const CellScene scene = cellScene(c);
  const nlohmann::json* r = findRate(rates, rateKey(*c.agent), scene.dim, &cost.approximate);
  if (!r) return cost;
  cost.measured = true;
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
    out << "  " << label << ": " << v.first << " cells, " << hours(v.second) << " core-hours\n";
  out << "  total: " << hours(total) << " core-hours; wall time at least "
      << hours(std::max(total / cores, longest)) << " h on " << cores << " cores, "
      << hours(std::max(total / 64, longest))
      << " h on a 64-core partition (the longest cell: " << hours(longest) << " h)\n";
  for (const auto& label : approximate)
    out << "  note: " << label << " was measured at another observation size; its nearest is used\n";
  for (const auto& label : missing)
    out << "  not counted: " << label << " has no measured rate (--measure-rates measures it)\n";
  return out.str();
}

namespace {
/// Steps per second and the mean episode length over the step limit, from a run directory.
std::pair<double, double> measured(const fs::path& run, int max_steps) {
  const auto summary = nlohmann::json::parse(readTextFile((run / "summary.json").string()), nullptr, false);
  std::ifstream rows(run / "episodes.csv");
  std::string line;
  std::getline(rows, line);
  double steps = 0;
  int n = 0;
  while (std::getline(rows, line)) {
    std::stringstream fields(line);
    std::string episode, ret, s;
    std::getline(fields, episode, ',');
    std::getline(fields, ret, ',');
    std::getline(fields, s, ',');
    steps += std::stod(s);
    ++n;
  }
  return {summary.is_object() ? summary.value("env_steps_per_second", 0.0) : 0.0,
          n ? steps / n / std::max(1, max_steps) : 1.0};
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
    const auto [rate_s, fraction] = measured(dir / "train", scene.max_steps);
    rate["train_steps_per_s"] = rate_s;
    rate["train_fraction"] = fraction;
    eval.checkpoint = (dir / "train" / "checkpoints").string();
  }
  if (runSelfLogged(runArgs(eval), log) != 0)
    throw ConfigError(SourceLocation{log, 0, 0}, "the rate probe of " + rateKey(*c.agent) + " failed");
  const auto [rate_s, fraction] = measured(dir / "eval", scene.max_steps);
  rate["eval_steps_per_s"] = rate_s;
  rate["eval_fraction"] = fraction;
  return rate;
}
}  // namespace

int measureAgentRates(const ExperimentOptions& o, const ExperimentConfig& config,
                      const PluginRegistry& registry, const std::string& rates_file, int episodes) {
  if (o.out_dir.empty())
    throw ConfigError("--measure-rates: --out WORK is required (the probes' runs go there)");
  if (episodes < 2) throw ConfigError("--rate-episodes must be at least 2");
  nlohmann::json file = readRates(rates_file, /*must_exist=*/false);
  std::map<std::string, const ExperimentCell*> probes;  // key/dim -> a cell of it
  const auto cells = experimentCells(config, registry, o.out_dir);
  for (const auto& c : cells) probes.emplace(rateKey(*c.agent) + "/" + std::to_string(cellScene(c).dim), &c);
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
