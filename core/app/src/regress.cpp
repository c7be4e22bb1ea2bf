#include "auvlab/app/regress.h"

#include <spdlog/spdlog.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "auvlab/common/file_io.h"
#include "auvlab/common/process.h"
#include "auvlab/common/stop_signal.h"
#include "auvlab/config/schema.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/run/run_lock.h"
#include "auvlab/scene/scene_loader.h"
#include "child_commands.h"
#include "entry_errors.h"
#include "json_record.h"
#include "regress_compare.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
/// A key that may be absent (an expectation not asked for): read when present, written when set.
template <class V>
void optionalField(V& v, const char* key, std::optional<double>& value, const Spec& spec) {
  if (v.reading() ? !v.has(key) : !value) return;
  double x = value.value_or(0.0);
  v.field(key, x, spec);
  if (v.reading()) value = x;
}
}  // namespace

template <class V>
void describe(V& v, RecordTolerance& t) {
  v.field("position_m", t.position_m, {.min = 0, .max = 1e6, .unit = "m", .doc = "positions, path length"});
  v.field("velocity_mps", t.velocity_mps, {.min = 0, .max = 1e6, .unit = "m/s", .doc = "velocities"});
  v.field("angle_rad", t.angle_rad, {.min = 0, .max = 10, .unit = "rad", .doc = "yaw, pitch"});
  v.field("action", t.action, {.min = 0, .max = 10, .doc = "continuous action parameters c0..c3"});
  v.field("reward", t.reward, {.min = 0, .max = 1e9, .doc = "return and reward terms"});
  v.field("clearance_m", t.clearance_m, {.min = 0, .max = 1e6, .unit = "m", .doc = "clearances"});
}

template <class V>
void describe(V& v, RegressionExpect& e) {
  optionalField(v, "max_collisions", e.max_collisions,
                {.min = 0, .max = 1e9, .doc = "episodes ending in a collision"});
  optionalField(v, "max_out_of_bounds", e.max_out_of_bounds,
                {.min = 0, .max = 1e9, .doc = "episodes leaving the workspace"});
  optionalField(v, "min_clearance_m", e.min_clearance_m,
                {.min = 0, .max = 1e6, .unit = "m", .doc = "over every episode"});
  optionalField(v, "min_success_rate", e.min_success_rate,
                {.min = 0, .max = 1, .doc = "fraction of episodes"});
  optionalField(v, "max_path_length_m", e.max_path_length_m,
                {.min = 0, .max = 1e9, .unit = "m", .doc = "of any episode"});
  optionalField(v, "max_collision_increase", e.max_collision_increase,
                {.min = 0, .max = 1, .doc = "over the record's rate, paired (McNemar, exact, one-sided)"});
  optionalField(v, "max_out_of_bounds_increase", e.max_out_of_bounds_increase,
                {.min = 0, .max = 1, .doc = "as max_collision_increase, for boundary exits"});
  v.field("same_as_record", e.same_as_record, {.doc = "rows and trajectories equal the record's"});
  v.section("tolerance", e.tolerance);
}

template <class V>
void describe(V& v, RegressionAgent& a) {
  v.field("name", a.name, {.doc = "agent alias (built-in, planner or plugin)", .at = &a.name_at});
  v.field("params", a.params, {.doc = "the agent's parameters"});
}

template <class V>
void describe(V& v, RegressionCase& c) {
  v.field("name", c.name,
          {.doc = "case name (letters, digits, '.', '_', '-')", .required = true, .at = &c.name_at});
  v.field("scene", c.scene, {.doc = "scene file", .required = true, .path = true});
  v.field("set", c.set, {.doc = "scene overrides, KEY.PATH: VALUE, as with --set"});
  v.section("agent", c.agent);
  v.field("checkpoint", c.checkpoint,
          {.doc = "a learner checkpoint (its agent is the manifest's)", .path = true});
  v.field("supervisor", c.supervisor,
          {.doc = "run under the fallback supervisor with this planner", .at = &c.supervisor_at});
  v.field("seed", c.seed, {.min = 0, .max = 1.8e19, .doc = "run seed"});
  v.field("episodes", c.episodes, {.min = 1, .max = 1e6, .doc = "episodes"});
  v.section("expect", c.expect);
  v.check(c.seed == std::floor(c.seed), "seed", "must be a whole number");
}

template <class V>
void describe(V& v, RegressionSuite& s) {
  v.field("name", s.name, {.doc = "suite name"});
  v.field("alpha", s.alpha,
          {.min = 0, .max = 0.5, .doc = "significance of paired rates", .exclusive_min = true});
  v.list("cases", s.cases, {.required = true, .at = &s.cases_at});
}

namespace {
std::vector<std::string> caseOverrides(const RegressionCase& c) {
  std::vector<std::string> out;
  for (const auto& p : c.set) out.push_back(p.key + "=" + p.value);
  for (const auto& p : c.agent.params) out.push_back("agent.params." + p.key + "=" + p.value);
  return out;
}
}  // namespace

namespace {
/// An error about a case's scene, overrides or agent, at the suite's entry that caused it: a `set:` entry
/// or agent parameter (the scene loader names them as `--set` overrides), else `fallback` (the agent's or
/// the case's name). An error inside another file (the scene, a checkpoint's manifest) keeps its place
/// there and says which case read it.
[[noreturn]] void rethrowAtCase(const ConfigError& e, const RegressionCase& c,
                                const SourceLocation& fallback) {
  rethrowAtEntry(e, {{"", &c.set}, {"agent.params.", &c.agent.params}}, "case '" + c.name + "'", c.name_at,
                 fallback);
}

void checkCase(RegressionCase& c, const PluginRegistry& registry) {
  const SourceLocation& agent_at = c.agent.name_at.line > 0 ? c.agent.name_at : c.name_at;
  SceneConfig scene;
  try {
    scene = loadScene(c.scene, caseOverrides(c));
    if (!c.checkpoint.empty()) {
      adoptCheckpointAgent(scene, c.checkpoint, c.agent.name);
    } else if (!c.agent.name.empty()) {
      scene.agent.name = c.agent.name;
    }
    const ParamSet checked(registry.agentParams(scene.agent.name), c.agent.params,
                           "case '" + c.name + "': agent '" + scene.agent.name + "'");
  } catch (const ConfigError& e) {
    rethrowAtCase(e, c, agent_at);
  }
  if (c.agent.name.empty()) c.agent.name = scene.agent.name;
  try {
    if (!c.supervisor.empty()) registry.require(c.supervisor, PluginKind::Planner);
  } catch (const ConfigError& e) {
    rethrowAtCase(e, c, c.supervisor_at);
  }
}

void checkCaseNames(const RegressionSuite& s) {
  if (s.cases.empty()) throw ConfigError(s.cases_at, "cases: the list is empty");
  std::set<std::string> names;
  for (const auto& c : s.cases) {
    if (!isLabel(c.name)) throw ConfigError(c.name_at, "case '" + c.name + "': a name is " + kLabelRule);
    if (!names.insert(c.name).second) throw ConfigError(c.name_at, "case '" + c.name + "' is named twice");
  }
}

bool checksSomething(const RegressionExpect& e) {
  return e.same_as_record || e.max_collisions || e.max_out_of_bounds || e.min_clearance_m ||
         e.min_success_rate || e.max_path_length_m || e.max_collision_increase ||
         e.max_out_of_bounds_increase;
}
}  // namespace

RegressionSuite loadRegressionSuite(const std::string& file, const PluginRegistry& registry) {
  RegressionSuite s = readConfig<RegressionSuite>(ConfigNode::loadFile(file, {}, "suite file"));
  s.source_file = file;
  checkCaseNames(s);
  for (auto& c : s.cases) {
    checkCase(c, registry);
    if (!checksSomething(c.expect))
      throw ConfigError(c.name_at,
                        "case '" + c.name +
                            "': its expect: names nothing to check, so it could never fail (give a "
                            "limit, same_as_record or a paired rate)");
  }
  return s;
}

std::vector<std::string> regressionCaseNames(const std::string& file) {
  const RegressionSuite s = readConfig<RegressionSuite>(ConfigNode::loadFile(file, {}, "suite file"));
  checkCaseNames(s);  // a build system makes a test of each name: none may be a path or a line break
  std::vector<std::string> names;
  for (const auto& c : s.cases) names.push_back(c.name);
  return names;
}

std::vector<std::string> caseRunArgs(const RegressionCase& c, const std::vector<std::string>& plugins,
                                     const std::string& out_dir, int first_episode, int episodes) {
  RunChild run{plugins, fs::absolute(c.scene).string(), static_cast<std::uint64_t>(c.seed), episodes,
               out_dir};
  run.first_episode = first_episode;
  if (c.checkpoint.empty())
    run.agent = c.agent.name;
  else
    run.checkpoint = fs::absolute(c.checkpoint).string();
  run.supervisor = c.supervisor;
  run.overrides = caseOverrides(c);
  return runArgs(run);
}

namespace {
std::vector<const RegressionCase*> selectedCases(const RegressionSuite& s, const RegressOptions& o) {
  std::vector<const RegressionCase*> out;
  for (const auto& name : o.only_cases)
    if (std::none_of(s.cases.begin(), s.cases.end(), [&](const RegressionCase& c) { return c.name == name; }))
      throw ConfigError("--case " + name + ": the suite " + s.source_file + " has no such case");
  for (const auto& c : s.cases)
    if (o.only_cases.empty() ||
        std::find(o.only_cases.begin(), o.only_cases.end(), c.name) != o.only_cases.end())
      out.push_back(&c);
  return out;
}

/// Runs every case into ROOT/cases/<name>/ (a fresh run directory: results there are replaced), `jobs`
/// at a time, each a child process of this binary with its output in ROOT/logs/<name>.log. Returns
/// each case's exit code.
std::map<std::string, int> runCases(const std::vector<const RegressionCase*>& cases, const RegressOptions& o,
                                    const fs::path& root, bool recording) {
  makeRealDirectory(root / "cases");
  makeRealDirectory(root / "logs");
  std::map<pid_t, const RegressionCase*> running;
  std::map<std::string, int> codes;
  std::size_t next = 0;
  while (next < cases.size() || !running.empty()) {
    while (next < cases.size() && static_cast<int>(running.size()) < std::max(1, o.jobs) &&
           !stopRequested()) {
      const RegressionCase& c = *cases[next++];
      std::vector<std::string> argv{selfExecutable()};
      for (auto& a : caseRunArgs(c, o.plugin_libraries, (root / "cases" / c.name).string(), 0, c.episodes))
        argv.push_back(a);
      argv.push_back("--overwrite");
      // A record keeps trajectories only where they are compared; a check writes them for its findings.
      if (recording && !c.expect.same_as_record) argv.push_back("--no-trajectories");
      const fs::path log = root / "logs" / (c.name + ".log");
      writeFileAtomic(log.string(), "");
      spdlog::info("regress: case {} started", c.name);
      running[spawnLogged(argv, log.string())] = &c;
    }
    if (running.empty()) break;
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    codes[it->second->name] = exitCode(status);
    running.erase(it);
  }
  if (stopRequested()) throw Interrupted("regress stopped by a signal; run it again");
  return codes;
}

/// A case that did not run (its run exited non-zero) is bad input: its log's last line says why.
void requireRan(const std::map<std::string, int>& codes, const fs::path& root) {
  for (const auto& [name, code] : codes) {
    if (code == 0) continue;
    const std::string log = readTextFile((root / "logs" / (name + ".log")).string());
    std::string last = log.substr(0, log.find_last_not_of('\n') + 1);
    last = last.substr(last.find_last_of('\n') + 1);
    throw ConfigError(SourceLocation{(root / "logs" / (name + ".log")).string(), 0, 0},
                      "case '" + name + "' did not run (exit " + std::to_string(code) + "): " + last);
  }
}
}  // namespace

nlohmann::json caseRecord(const RegressionCase& c, const RegressionSuite& suite,
                          const PluginRegistry& registry) {
  const fs::path base = fs::absolute(suite.source_file).parent_path();
  nlohmann::json set = nlohmann::json::object();
  for (const auto& p : c.set) set[p.key] = p.value;
  nlohmann::json params = nlohmann::json::object();
  for (const auto& p : c.agent.params) params[p.key] = p.value;
  return {{"scene", fs::relative(fs::absolute(c.scene), base).generic_string()},
          {"set", set},
          {"agent", {{"name", c.agent.name}, {"params", params}}},
          {"supervisor", c.supervisor},
          {"seed", static_cast<std::uint64_t>(c.seed)},
          {"episodes", c.episodes},
          {"identity", agentIdentity(c, registry)}};
}

namespace {
/// DIR without a trailing separator ("rec/" is "rec": its work folder is rec.check beside it).
fs::path normalDir(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();
  return p;
}
}  // namespace

namespace {
/// A check's work folder apart from its record: the rerun would otherwise overwrite what it is compared with.
void requireApart(const fs::path& work, const fs::path& record) {
  if (isWithin(record, work) || isWithin(work, record))
    throw ConfigError("--work " + work.string() + ": inside the record " + record.string() +
                      " or holding it; a check reruns its cases there and would overwrite the record (give a "
                      "folder apart from it, or leave --work out: " +
                      record.string() + ".check)");
}

/// --junit FILE: its folder made if need be (before any case runs, so a folder that cannot be made is
/// refused at once), and a file already there must be a JUnit report (an earlier check's), which is
/// removed at once, so that no report of an earlier check stands for this one.
void clearJunit(const std::string& file) {
  if (file.empty()) return;
  const fs::path parent = fs::absolute(file).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (pathKind(parent) != PathKind::Directory)
    throw ConfigError("--junit " + file + ": cannot make its folder " + parent.string() + ": " +
                      ec.message());
  if (pathKind(file) == PathKind::Missing) return;
  const std::string text = pathKind(file) == PathKind::File ? readTextFile(file) : std::string();
  if (text.rfind("<?xml", 0) != 0 || text.find("<testsuites>") == std::string::npos)
    throw ConfigError(SourceLocation{file, 0, 0},
                      "--junit names a file that is not a JUnit report; it is not replaced (name another)");
  fs::remove(file);
}

/// --record DIR: a new or empty folder, or the record of this suite (not of another, not other files).
void requireRecordOfSuite(const fs::path& root, const RegressionSuite& suite) {
  if (pathKind(root) != PathKind::Directory) return;
  const nlohmann::json record = readRecord(root, /*must_exist=*/false);
  if (record.empty()) {
    // What a first --record stopped before its record.json leaves is no one else's files.
    if (!holdsOnly(root, {".lock", ".staging", "cases", "logs"}))
      throw ConfigError(SourceLocation{root.string(), 0, 0},
                        "--record: the folder holds other files and no regression record; record into a new "
                        "or empty folder");
    return;
  }
  const nlohmann::json was = record.value("suite", nlohmann::json::object());
  const std::string file = fs::path(suite.source_file).filename().string();
  if (usingRecord(root / "record.json",
                  [&] { return was.value("name", "") != suite.name || was.value("file", "") != file; }))
    throw ConfigError(SourceLocation{(root / "record.json").string(), 0, 0},
                      "the record of suite '" + was.value("name", "") + "' (" + was.value("file", "") +
                          "), not of '" + suite.name + "' (" + file + "); record it into another folder");
}

/// The cases of a record that its suite no longer has, when the whole suite is recorded: dropped.
void dropStaleCases(nlohmann::json& record, const fs::path& root, const RegressionSuite& suite) {
  std::vector<std::string> stale;
  for (const auto& entry : record["cases"].items()) {
    const std::string& name = entry.key();
    if (std::none_of(suite.cases.begin(), suite.cases.end(),
                     [&](const RegressionCase& c) { return c.name == name; }))
      stale.push_back(name);
  }
  for (const auto& name : stale) {
    record["cases"].erase(name);
    // Only a name that can be a case's folder names one: a record's key is input ("../x", "/home").
    if (isLabel(name)) fs::remove_all(root / "cases" / name);
    std::cout << "regress: dropped case " << name << " from the record (no longer in the suite)\n";
  }
}

/// The recorded runs against the cases' own limits: a record that breaks them could never check clean.
bool recordHoldsItsLimits(const std::vector<const RegressionCase*>& cases, const fs::path& runs,
                          const RegressOptions& o, const fs::path& root) {
  bool holds = true;
  for (const RegressionCase* c : cases) {
    const CaseVerdict v = judgeLimits(*c, runs, fs::path(root.string() + ".check"), o);
    if (!v.ok()) printVerdict(v, std::cout);
    holds = holds && v.ok();
  }
  return holds;
}
}  // namespace

int recordRegressionSuite(const RegressOptions& o, const PluginRegistry& registry) {
  const RegressionSuite suite = loadRegressionSuite(o.suite_file, registry);
  const fs::path root = normalDir(o.record_dir);
  requireRecordOfSuite(root, suite);
  const RunDirectoryLock lock(root);
  const auto cases = selectedCases(suite, o);
  // Into a staging folder first: a case that fails, or breaks its own limits, leaves the record as it was.
  const fs::path staging = root / ".staging";
  fs::remove_all(staging);
  try {
    requireRan(runCases(cases, o, staging, /*recording=*/true), staging);
  } catch (...) {
    fs::remove_all(staging);
    throw;
  }
  if (!recordHoldsItsLimits(cases, staging, o, root)) {
    fs::remove_all(staging);
    std::cout << "regress: not recorded: the runs above break their own case's expectations, so the record "
                 "could never check clean (fix the agent or the expectations); "
              << root.string() << " is as it was\n";
    return kExitRegression;
  }
  makeRealDirectory(root / "cases");
  for (const RegressionCase* c : cases) {
    fs::remove_all(root / "cases" / c->name);
    fs::rename(staging / "cases" / c->name, root / "cases" / c->name);
  }
  fs::remove_all(staging);  // the logs of cases that ran are not part of the record
  nlohmann::json record = readRecord(root, /*must_exist=*/false);
  record["format"] = "auvlab-regression-record";
  record["version"] = 1;
  record["suite"] = {{"name", suite.name}, {"file", fs::path(suite.source_file).filename().string()}};
  record["binary"] = binaryIdentity();
  if (!record.contains("cases")) record["cases"] = nlohmann::json::object();
  for (const RegressionCase* c : cases) record["cases"][c->name] = caseRecord(*c, suite, registry);
  if (o.only_cases.empty()) dropStaleCases(record, root, suite);
  writeFileAtomic((root / "record.json").string(), record.dump(2) + "\n");
  std::cout << "regress: recorded " << cases.size() << " case(s) of " << suite.name << " in " << root.string()
            << "\n";
  return kExitOk;
}

int checkRegressionSuite(const RegressOptions& o, const PluginRegistry& registry) {
  // A JUnit file of an earlier check must not stand for this one if this one cannot run.
  clearJunit(o.junit_file);
  const RegressionSuite suite = loadRegressionSuite(o.suite_file, registry);
  const fs::path record_dir = normalDir(o.record_dir);
  const nlohmann::json record = readRecord(record_dir, /*must_exist=*/true);
  const fs::path work = o.work_dir.empty() ? fs::path(record_dir.string() + ".check") : normalDir(o.work_dir);
  requireApart(work, record_dir);
  const RunDirectoryLock lock(work);
  const auto cases = selectedCases(suite, o);
  requireRan(runCases(cases, o, work, /*recording=*/false), work);
  std::vector<CaseVerdict> verdicts;
  for (const RegressionCase* c : cases) {
    verdicts.push_back(usingRecord(record_dir / "record.json", [&] {
      return judgeCase(*c, suite, record, record_dir, work, o, registry);
    }));
    printVerdict(verdicts.back(), std::cout);
  }
  if (!o.junit_file.empty()) writeFileAtomic(o.junit_file, junitXml(suite, verdicts));
  const auto failed =
      std::count_if(verdicts.begin(), verdicts.end(), [](const CaseVerdict& v) { return !v.ok(); });
  std::cout << "regress: " << verdicts.size() - static_cast<std::size_t>(failed) << "/" << verdicts.size()
            << " case(s) hold";
  if (failed) std::cout << "; " << failed << " regressed (the runs are in " << work.string() << ")";
  std::cout << "\n";
  return failed ? kExitRegression : kExitOk;
}

double mcnemarOneSided(int worse, int better) {
  const int n = worse + better;
  if (n == 0) return 1.0;
  // P(X >= worse), X ~ Bin(n, 1/2), summed in logs (n may be in the thousands).
  double p = 0;
  for (int k = worse; k <= n; ++k)
    p += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) - n * std::log(2.0));
  return std::min(1.0, p);
}

}  // namespace auvlab
