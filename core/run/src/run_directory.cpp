#include "auvlab/run/run_directory.h"

#include <yaml-cpp/yaml.h>

#include <map>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
/// Every scalar of a YAML document by its key path (scene.auv.mass_kg, run.overrides.0).
void flatten(const YAML::Node& node, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node)
      flatten(kv.second,
              prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>(), out);
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) flatten(node[i], prefix + "." + std::to_string(i), out);
    if (node.size() == 0) out[prefix] = "[]";
  } else {
    out[prefix] = node.IsScalar() ? node.Scalar() : "~";
  }
}

/// The keys whose values differ between two identities, as "key (was A, now B)", at most `limit` of them.
std::string differences(const std::string& before, const std::string& now, std::size_t limit = 4) {
  std::map<std::string, std::string> a, b;
  try {
    flatten(YAML::Load(before), "", a);
    flatten(YAML::Load(now), "", b);
  } catch (const YAML::Exception&) {
    return "the recorded identity cannot be read";
  }
  std::vector<std::string> out;
  auto note = [&](const std::string& key) {
    const auto ia = a.find(key), ib = b.find(key);
    out.push_back(key + " (was " + (ia == a.end() ? "absent" : "'" + ia->second + "'") + ", now " +
                  (ib == b.end() ? "absent" : "'" + ib->second + "'") + ")");
  };
  for (const auto& [key, value] : a)
    if (!b.count(key) || b.at(key) != value) note(key);
  for (const auto& [key, value] : b)
    if (!a.count(key)) note(key);
  std::string text;
  for (std::size_t i = 0; i < out.size() && i < limit; ++i) text += (i ? "; " : "") + out[i];
  if (out.size() > limit) text += "; and " + std::to_string(out.size() - limit) + " more";
  return text;
}
}  // namespace

RunDirectory::RunDirectory(const fs::path& dir, Open open) : dir_(dir), lock_(dir), open_(std::move(open)) {
  const fs::path csv = episodesCsv();
  if (open_.resume && open_.overwrite)
    throw ConfigError("--resume and --overwrite exclude each other: continue the run or replace it");
  if (!fs::exists(csv)) return;
  if (open_.overwrite) {
    const std::string other = open_.kind == "run" ? "train" : "run";
    if (fs::exists(dir_ / ("." + other + "-identity.yaml")))
      throw ConfigError(SourceLocation{dir_.string(), 0, 0}, "--overwrite: the directory holds a " + other +
                                                                 " job's results, not a " + open_.kind +
                                                                 "'s; give another --out");
    clearResults();
    return;
  }
  if (!open_.resume)
    throw ConfigError(SourceLocation{csv.string(), 0, 0},
                      "the run directory already holds a " + open_.kind + " job's results; pass --resume" +
                          (open_.kind == "run" ? " to continue it or --overwrite" : " to continue it"));
  const std::string recorded = readTextFile(identityFile().string());
  if (recorded != open_.identity)
    throw ConfigError(SourceLocation{(dir_ / "config.yaml").string(), 0, 0},
                      "--resume: the run being resumed differs in " + differences(recorded, open_.identity));
  resuming_ = true;
}

void RunDirectory::clearResults() const {
  // Links are removed, not followed (remove_all does not descend into a link).
  for (const char* name : {"episodes.csv", "summary.json", "trajectories", "views"})
    fs::remove_all(dir_ / name);
  syncDirectory(dir_);
}

void RunDirectory::writeConfig(const std::string& config_yaml) const {
  writeFileAtomic((dir_ / "config.yaml").string(), config_yaml);
  writeFileAtomic(identityFile().string(), open_.identity);
}

void RunDirectory::write(const std::string& name, const std::string& content) const {
  writeFileAtomic((dir_ / name).string(), content);
}

}  // namespace auvlab
