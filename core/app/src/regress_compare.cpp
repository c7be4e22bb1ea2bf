#include "regress_compare.h"

#include <yaml-cpp/yaml.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/process.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/run/episode_runner.h"
#include "json_record.h"
#include "scene_difference.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
std::string formatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::vector<EpisodeRecord> readRows(const fs::path& csv) {
  std::ifstream in(csv);
  if (!in) throw ConfigError(SourceLocation{csv.string(), 0, 0}, "cannot read the case's episodes");
  std::vector<EpisodeRecord> rows;
  std::string line;
  std::getline(in, line);
  for (int n = 2; std::getline(in, line); ++n)
    if (!line.empty()) rows.push_back(parseEpisodeCsvRow(line, csv.string(), n));
  return rows;
}

/// The episodes whose record satisfies a predicate: how many, the first, and "3, 7, 12" (at most 8 named).
struct EpisodeSet {
  int count = 0;
  int first = -1;
  std::string named;
};
template <class P>
EpisodeSet episodesWhere(const std::vector<EpisodeRecord>& rows, P pred) {
  EpisodeSet out;
  for (const auto& r : rows) {
    if (!pred(r)) continue;
    if (out.count == 0) out.first = r.episode;
    if (++out.count <= 8) out.named += (out.named.empty() ? "" : ", ") + std::to_string(r.episode);
  }
  if (out.count > 8) out.named += ", ...";
  return out;
}

/// A word for a shell: as it is when it is plain, quoted otherwise.
std::string shellWord(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789_-+=./:,@%") == std::string::npos;
  return plain ? s : shellQuote(s);
}

/// The command that replays `episode` of a case alone (`run --first-episode`) and draws it.
std::string replayCommand(const RegressionCase& c, const RegressOptions& o, const fs::path& work,
                          int episode) {
  const std::string dir = fs::absolute(work / "replay" / c.name).string(), self = shellWord(selfExecutable());
  std::string cmd = self;
  for (const auto& a : caseRunArgs(c, o.plugin_libraries, dir, episode, episode + 1))
    cmd += " " + shellWord(a);
  return cmd + " --overwrite && " + self + " view " + shellWord(dir) + " --episode " +
         std::to_string(episode);
}
}  // namespace

nlohmann::json readRecord(const fs::path& dir, bool must_exist) {
  const fs::path file = dir / "record.json";
  if (pathKind(file) != PathKind::File) {
    if (!must_exist) return nlohmann::json::object();
    throw ConfigError(SourceLocation{file.string(), 0, 0},
                      "no regression record here (make one with `auvlab regress SUITE --record DIR`)");
  }
  nlohmann::json j = nlohmann::json::parse(readTextFile(file.string()), nullptr, false);
  const bool ours = usingRecord(file, [&] {
    return j.is_object() && j.value("format", "") == "auvlab-regression-record" &&
           j.value("cases", nlohmann::json::object()).is_object() &&
           j.value("suite", nlohmann::json::object()).is_object();
  });
  if (!ours) throw ConfigError(SourceLocation{file.string(), 0, 0}, "not an auvlab regression record");
  return j;
}

nlohmann::json binaryIdentity() {
  return {{"revision", gitRevision()}, {"abi", AUVLAB_ABI_TAG}};
}

nlohmann::json agentIdentity(const RegressionCase& c, const PluginRegistry& registry) {
  if (!c.checkpoint.empty()) {
    const fs::path ckpt = resolveCheckpoint(c.checkpoint);
    return {{"checkpoint", fs::absolute(ckpt).string()}, {"manifest", fileChecksum(ckpt / "manifest.json")}};
  }
  const PluginKind kind = registry.isLearner(c.agent.name) ? PluginKind::Learner : PluginKind::Agent;
  const PluginInfo* p = registry.find(c.agent.name, kind);
  if (!p) p = registry.find(c.agent.name, PluginKind::Planner);
  if (!p) return {{"alias", c.agent.name}};
  nlohmann::json id = {{"alias", p->alias}, {"library", p->library}, {"version", p->version}};
  if (pathKind(p->library) == PathKind::File) id["fnv1a64"] = fileChecksum(p->library);
  return id;
}

namespace {
/// The expectations that need no record: limits on the rerun's own episodes. Counting limits (episodes
/// with a flag) and extreme limits (the lowest or highest value of a column) each one table.
void judgeLimits(const RegressionCase& c, const std::vector<EpisodeRecord>& rows, const RegressOptions& o,
                 const fs::path& work, CaseVerdict& v) {
  const RegressionExpect& e = c.expect;
  auto fail = [&](const std::string& what, double limit, const std::string& measured, int episode) {
    v.findings.push_back({what + " " + formatNumber(limit), measured, replayCommand(c, o, work, episode)});
  };
  struct Count {
    const char* name;
    std::optional<double> limit;
    bool (*flag)(const EpisodeRecord&);
    const char* noun;
  };
  for (const Count& k : {Count{"max_collisions", e.max_collisions,
                               [](const EpisodeRecord& r) { return r.collision; }, "collision(s)"},
                         Count{"max_out_of_bounds", e.max_out_of_bounds,
                               [](const EpisodeRecord& r) { return r.out_of_bounds; }, "boundary exit(s)"}}) {
    const EpisodeSet which = episodesWhere(rows, k.flag);
    if (k.limit && which.count > *k.limit)
      fail(k.name, *k.limit, std::to_string(which.count) + " " + k.noun + " (episodes " + which.named + ")",
           which.first);
  }
  struct Extreme {
    const char* name;
    std::optional<double> limit;
    double (*value)(const EpisodeRecord&);
    bool at_least;  // the limit is a floor (else a ceiling)
  };
  for (const Extreme& x : {Extreme{"min_clearance_m", e.min_clearance_m,
                                   [](const EpisodeRecord& r) { return r.min_clearance_m; }, true},
                           Extreme{"max_path_length_m", e.max_path_length_m,
                                   [](const EpisodeRecord& r) { return r.path_length_m; }, false}}) {
    if (!x.limit || rows.empty()) continue;
    const auto worst = std::min_element(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
      return x.at_least ? x.value(a) < x.value(b) : x.value(a) > x.value(b);
    });
    const double value = x.value(*worst);
    if (x.at_least ? value < *x.limit : value > *x.limit)
      fail(x.name, *x.limit, formatNumber(value) + " m in episode " + std::to_string(worst->episode),
           worst->episode);
  }
  if (e.min_success_rate && !rows.empty()) {
    const EpisodeSet failed = episodesWhere(rows, [](const EpisodeRecord& r) { return !r.success; });
    const double rate = static_cast<double>(rows.size() - static_cast<std::size_t>(failed.count)) /
                        static_cast<double>(rows.size());
    if (rate < *e.min_success_rate)
      fail("min_success_rate", *e.min_success_rate,
           formatNumber(rate) + " (failed: episodes " + failed.named + ")", failed.first);
  }
}

/// A paired rate comparison on the same episodes: the rerun regresses when its rate exceeds the
/// record's by more than `max_increase` and McNemar's exact one-sided test says so at `alpha`.
template <class F>
void judgeIncrease(const char* what, std::optional<double> max_increase, double alpha, F flag,
                   const std::vector<EpisodeRecord>& before, const std::vector<EpisodeRecord>& now,
                   CaseVerdict& v) {
  if (!max_increase) return;
  int worse = 0, better = 0, rate_before = 0, rate_now = 0;
  const std::size_t n = std::min(before.size(), now.size());
  for (std::size_t i = 0; i < n; ++i) {
    rate_before += flag(before[i]);
    rate_now += flag(now[i]);
    worse += !flag(before[i]) && flag(now[i]);
    better += flag(before[i]) && !flag(now[i]);
  }
  if (n == 0) return;
  const double increase = static_cast<double>(rate_now - rate_before) / static_cast<double>(n);
  const double p = mcnemarOneSided(worse, better);
  if (increase > *max_increase && p < alpha)
    v.findings.push_back({std::string("max_") + what + "_increase " + formatNumber(*max_increase),
                          formatNumber(static_cast<double>(rate_before) / static_cast<double>(n)) + " -> " +
                              formatNumber(static_cast<double>(rate_now) / static_cast<double>(n)) +
                              " over " + std::to_string(n) + " paired episodes (" + std::to_string(worse) +
                              " worse, " + std::to_string(better) + " better; McNemar exact one-sided p = " +
                              formatNumber(p) + " < " + formatNumber(alpha) + ")",
                          ""});
}
}  // namespace

// The trajectory comparison: the first step and quantity where a rerun leaves the record.
namespace {
double toleranceOf(const std::string& column, const RecordTolerance& t) {
  static const std::regex position("x|y|z|t[0-9]+_[xyz]"), velocity("vx|vy|vz|speed_setpoint"),
      angle("yaw|pitch"), action("c[0-9]"), reward("r_[a-z]+"), clearance("clearance_m");
  if (std::regex_match(column, position)) return t.position_m;
  if (std::regex_match(column, velocity)) return t.velocity_mps;
  if (std::regex_match(column, angle)) return t.angle_rad;
  if (std::regex_match(column, action)) return t.action;
  if (std::regex_match(column, reward)) return t.reward;
  if (std::regex_match(column, clearance)) return t.clearance_m;
  return 0.0;  // step, time, the maneuver, captured flags: exact
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

std::vector<std::vector<std::string>> readCsv(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(fields(line));
  return rows;
}

/// Whether a rerun's `now` is the recorded `was` within `tol`: NaN only as NaN (a NaN is never within a
/// tolerance of a number, nor a number of a NaN).
bool within(double was, double now, double tol) {
  return std::isnan(was) || std::isnan(now) ? std::isnan(was) && std::isnan(now) : std::abs(was - now) <= tol;
}

/// "" when the two trajectories are the same within `t`, else where and how they first differ.
std::string trajectoryDifference(const fs::path& before, const fs::path& now, const RecordTolerance& t) {
  const auto a = readCsv(before), b = readCsv(now);
  if (a.empty()) return "no recorded trajectory " + before.string();
  if (b.empty() || a[0] != b[0]) return "the trajectory's columns differ from the record's";
  for (std::size_t row = 1; row < std::min(a.size(), b.size()); ++row) {
    if (a[row].size() != a[0].size() || b[row].size() != a[0].size())
      return "line " + std::to_string(row + 1) + " of the trajectory has " + std::to_string(b[row].size()) +
             " fields, recorded " + std::to_string(a[row].size()) + " (of " + std::to_string(a[0].size()) +
             ")";
    for (std::size_t k = 0; k < a[0].size(); ++k) {
      if (a[row][k] == b[row][k]) continue;
      const double x = std::strtod(a[row][k].c_str(), nullptr), y = std::strtod(b[row][k].c_str(), nullptr);
      const double tol = toleranceOf(a[0][k], t);
      if (within(x, y, tol)) continue;  // -0 and 0 alike; the same text was skipped above
      return "step " + a[row][0] + ": " + a[0][k] + " is " + b[row][k] + ", recorded " + a[row][k] +
             " (differs by " + formatNumber(std::abs(x - y)) + ", tolerance " + formatNumber(tol) + ")";
    }
  }
  if (a.size() != b.size())
    return "the episode ends after " + std::to_string(b.size() - 1) + " steps, recorded " +
           std::to_string(a.size() - 1);
  return "";
}

/// Two numbers as text that tells them apart: %.6g, or as many digits as it takes (up to 17).
std::pair<std::string, std::string> distinctTexts(double a, double b) {
  for (int digits : {6, 9, 12, 17}) {
    char x[40], y[40];
    std::snprintf(x, sizeof x, "%.*g", digits, a);
    std::snprintf(y, sizeof y, "%.*g", digits, b);
    if (std::string(x) != y || digits == 17) return {x, y};
  }
  return {};
}

/// "" when two rows of episodes.csv are the same: counts, flags and the termination exactly, the return,
/// path length and clearance within their quantities' tolerances; else the first column that differs.
std::string rowDifference(const EpisodeRecord& a, const EpisodeRecord& b, const RecordTolerance& t) {
  const std::pair<const char*, std::array<double, 3>> reals[] = {
      {"return", {a.ret, b.ret, t.reward}},
      {"path_length_m", {a.path_length_m, b.path_length_m, t.position_m}},
      {"min_clearance_m", {a.min_clearance_m, b.min_clearance_m, t.clearance_m}}};
  for (const auto& [name, v] : reals)
    if (!within(v[0], v[1], v[2] + 1e-12)) {
      const auto [now, was] = distinctTexts(v[1], v[0]);
      return std::string("its ") + name + " is " + now + ", recorded " + was + " (differs by " +
             formatNumber(std::abs(v[0] - v[1])) + ", tolerance " + formatNumber(v[2]) + ")";
    }
  EpisodeRecord x = a, y = b;
  x.ret = y.ret = x.path_length_m = y.path_length_m = x.min_clearance_m = y.min_clearance_m = 0;
  const auto was = fields(episodeCsvRow(x)), now = fields(episodeCsvRow(y));
  const auto& columns = episodeCsvColumns();
  for (std::size_t k = 0; k < std::min({was.size(), now.size(), columns.size()}); ++k)
    if (was[k] != now[k]) return "its " + columns[k] + " is " + now[k] + ", recorded " + was[k];
  if (was != now) return "its row is " + episodeCsvRow(b) + ", recorded " + episodeCsvRow(a);
  return "";
}

void judgeSameAsRecord(const RegressionCase& c, const fs::path& before, const fs::path& now,
                       const RegressOptions& o, const fs::path& work, CaseVerdict& v) {
  const auto rec = readRows(before / "episodes.csv"), cur = readRows(now / "episodes.csv");
  if (rec.size() != cur.size()) {
    v.findings.push_back({"same_as_record",
                          std::to_string(cur.size()) + " episodes, recorded " + std::to_string(rec.size()),
                          ""});
    return;
  }
  for (std::size_t i = 0; i < rec.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "episode_%05d.csv", rec[i].episode);
    std::string diff =
        trajectoryDifference(before / "trajectories" / name, now / "trajectories" / name, c.expect.tolerance);
    if (diff.empty()) diff = rowDifference(rec[i], cur[i], c.expect.tolerance);
    if (diff.empty()) continue;
    v.findings.push_back({"same_as_record", "episode " + std::to_string(rec[i].episode) + ", " + diff,
                          replayCommand(c, o, work, rec[i].episode)});
    return;  // the first divergence; later episodes of a changed agent differ too
  }
}

/// Notes where the binary or the agent's plugin differs from the record's (compared, not refused).
void noteIdentities(const RegressionCase& c, const nlohmann::json& record, const PluginRegistry& registry,
                    CaseVerdict& v) {
  const nlohmann::json bin = binaryIdentity(), agent = agentIdentity(c, registry);
  if (record.value("binary", nlohmann::json::object()) != bin)
    v.notes.push_back("recorded by auvlab " +
                      record.value("binary", nlohmann::json::object()).value("revision", std::string("?")) +
                      ", checked by " + bin["revision"].get<std::string>());
  nlohmann::json was = record.value("cases", nlohmann::json::object())
                           .value(c.name, nlohmann::json::object())
                           .value("identity", nlohmann::json::object());
  // The same library file (by checksum) loaded from another path is the same agent.
  if (was.contains("fnv1a64") && was["fnv1a64"] == agent.value("fnv1a64", nlohmann::json()))
    was["library"] = agent.value("library", nlohmann::json());
  if (was != agent)
    v.notes.push_back("agent identity differs: recorded " + was.dump() + ", now " + agent.dump());
}
}  // namespace

namespace {
/// Notes where the rerun's resolved scene (its config.yaml) differs from the record's though the case's
/// definition is the same: the scene file, or a file it includes, changed since the record.
void noteSceneChange(const fs::path& before, const fs::path& now, CaseVerdict& v) {
  try {
    const YAML::Node a = YAML::LoadFile((before / "config.yaml").string()),
                     b = YAML::LoadFile((now / "config.yaml").string());
    if (const std::string d = sceneDifference(a["scene"], b["scene"], "scene", SceneKeys::MustMatch);
        !d.empty())
      v.notes.push_back("the resolved scene differs from the record's (" + d +
                        "): the scene file or one it includes changed since the record");
  } catch (const YAML::Exception& e) {
    v.notes.push_back(std::string("the recorded config.yaml could not be compared: ") + e.what());
  }
}

/// The keys of a case's definition (caseRecord) that differ from the record's, as "seed 1 -> 2, ...".
std::string caseChange(const RegressionCase& c, const RegressionSuite& suite, const nlohmann::json& recorded,
                       const PluginRegistry& registry) {
  const nlohmann::json now = caseRecord(c, suite, registry);
  std::string out;
  for (const char* key : {"scene", "set", "agent", "supervisor", "seed", "episodes"})
    if (recorded.contains(key) && recorded[key] != now[key])
      out += (out.empty() ? "" : ", ") + std::string(key) + " " + recorded[key].dump() + " -> " +
             now[key].dump();
  return out;
}
}  // namespace

CaseVerdict judgeLimits(const RegressionCase& c, const fs::path& runs, const fs::path& work,
                        const RegressOptions& o) {
  CaseVerdict v{c.name, {}, {}};
  judgeLimits(c, readRows(runs / "cases" / c.name / "episodes.csv"), o, work, v);
  return v;
}

CaseVerdict judgeCase(const RegressionCase& c, const RegressionSuite& suite, const nlohmann::json& record,
                      const fs::path& record_dir, const fs::path& work, const RegressOptions& o,
                      const PluginRegistry& registry) {
  CaseVerdict v{c.name, {}, {}};
  const fs::path now = work / "cases" / c.name, before = record_dir / "cases" / c.name;
  const std::vector<EpisodeRecord> rows = readRows(now / "episodes.csv");
  judgeLimits(c, rows, o, work, v);
  const bool needs_record =
      c.expect.same_as_record || c.expect.max_collision_increase || c.expect.max_out_of_bounds_increase;
  if (!needs_record) return v;
  const nlohmann::json recorded_case =
      record.value("cases", nlohmann::json::object()).value(c.name, nlohmann::json());
  if (recorded_case.is_null() || pathKind(before / "episodes.csv") != PathKind::File) {
    v.findings.push_back({"a record of the case",
                          "none in " + record_dir.string() + " (record it: --record --case " + c.name + ")",
                          ""});
    return v;
  }
  if (const std::string changed = caseChange(c, suite, recorded_case, registry); !changed.empty()) {
    v.findings.push_back({"the case as recorded",
                          changed + " since the record (record it again: --record --case " + c.name + ")",
                          ""});
    return v;  // its episodes are other episodes: nothing pairs
  }
  noteIdentities(c, record, registry, v);
  noteSceneChange(before, now, v);
  const std::vector<EpisodeRecord> recorded = readRows(before / "episodes.csv");
  judgeIncrease(
      "collision", c.expect.max_collision_increase, suite.alpha,
      [](const EpisodeRecord& r) { return r.collision; }, recorded, rows, v);
  judgeIncrease(
      "out_of_bounds", c.expect.max_out_of_bounds_increase, suite.alpha,
      [](const EpisodeRecord& r) { return r.out_of_bounds; }, recorded, rows, v);
  if (c.expect.same_as_record) judgeSameAsRecord(c, before, now, o, work, v);
  return v;
}

void printVerdict(const CaseVerdict& v, std::ostream& out) {
  out << (v.ok() ? "ok    " : "FAIL  ") << v.name << "\n";
  for (const auto& n : v.notes) out << "      note: " << n << "\n";
  for (const auto& f : v.findings) {
    out << "      " << f.expectation << ": " << f.measured << "\n";
    if (!f.replay.empty()) out << "      replay: " << f.replay << "\n";
  }
}

namespace {
std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}
}  // namespace

std::string junitXml(const RegressionSuite& suite, const std::vector<CaseVerdict>& verdicts) {
  const auto failures =
      std::count_if(verdicts.begin(), verdicts.end(), [](const CaseVerdict& v) { return !v.ok(); });
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites>\n  <testsuite name=\""
    << xmlEscape(suite.name) << "\" tests=\"" << verdicts.size() << "\" failures=\"" << failures
    << "\" errors=\"0\">\n";
  for (const auto& v : verdicts) {
    x << "    <testcase classname=\"" << xmlEscape(suite.name) << "\" name=\"" << xmlEscape(v.name) << "\"";
    if (v.ok() && v.notes.empty()) {
      x << "/>\n";
      continue;
    }
    x << ">\n";
    for (const auto& f : v.findings)
      x << "      <failure message=\"" << xmlEscape(f.expectation + ": " + f.measured) << "\">"
        << xmlEscape(f.replay.empty() ? f.measured : "replay: " + f.replay) << "</failure>\n";
    std::string notes;
    for (const auto& n : v.notes) notes += n + "\n";
    if (!notes.empty()) x << "      <system-out>" << xmlEscape(notes) << "</system-out>\n";
    x << "    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

}  // namespace auvlab
