#include "auvlab/app/episode_view.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <utility>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/config/schema.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_config.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {

// The trajectory file read by column name (the writer in episode_runner.cpp defines them).
struct TrajectoryTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;

  int column(const std::string& name, const std::string& file) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    throw ConfigError(SourceLocation{file, 1, 0}, "trajectory has no column '" + name + "'");
  }
};

TrajectoryTable readTrajectory(const std::string& file) {
  if (!fs::exists(file))
    throw ConfigError(SourceLocation{file, 0, 0},
                      "no trajectory for this episode (was the run made with --no-trajectories?)");
  const std::string text = readTextFile(file);
  if (!text.empty() && text.back() != '\n')
    throw ConfigError(SourceLocation{file, 0, 0},
                      "the last row is cut (no newline): the run was stopped mid-write");
  std::stringstream in(text);
  TrajectoryTable t;
  std::string line;
  std::getline(in, line);
  for (std::stringstream h(line); std::getline(h, line, ',');) t.header.push_back(line);
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(cell.c_str(), &end));
      if (cell.empty() || *end != '\0' || !std::isfinite(row.back()))
        throw ConfigError(SourceLocation{file, line_no, 0}, "not a number: '" + cell + "'");
    }
    if (row.size() != t.header.size())
      throw ConfigError(SourceLocation{file, line_no, 0},
                        "row has " + std::to_string(row.size()) + " values, the header " +
                            std::to_string(t.header.size()) + " (a cut file?)");
    t.rows.push_back(std::move(row));
  }
  if (t.rows.empty()) throw ConfigError(SourceLocation{file, 0, 0}, "trajectory holds no step");
  return t;
}

// Row `episode` of RUN/episodes.csv: the episode must be complete to be viewed.
EpisodeRecord episodeRecord(const fs::path& dir, int episode) {
  const std::string file = (dir / "episodes.csv").string();
  std::stringstream in(readTextFile(file));
  std::string line;
  std::getline(in, line);
  int held = 0;
  for (int line_no = 2; std::getline(in, line); ++line_no, ++held)
    if (held == episode) return parseEpisodeCsvRow(line, file, line_no);
  throw ConfigError(
      SourceLocation{file, 0, 0},
      "--episode " + std::to_string(episode) + ": the run holds episodes 0.." + std::to_string(held - 1));
}

EpisodeFrames framesOf(const TrajectoryTable& t, int targets, const std::string& file) {
  const int time = t.column("time_s", file), x = t.column("x", file), yaw = t.column("yaw", file),
            pitch = t.column("pitch", file), clearance = t.column("clearance_m", file);
  std::vector<int> target_x;
  target_x.reserve(static_cast<std::size_t>(std::max(targets, 0)));
  for (int i = 0; i < targets; ++i) target_x.push_back(t.column("t" + std::to_string(i) + "_x", file));
  EpisodeFrames frames;
  for (const auto& r : t.rows) {
    frames.time_s.push_back(r[time]);
    frames.vehicle.push_back({r[x], r[x + 1], r[x + 2], r[yaw], r[pitch]});
    auto& ts = frames.targets.emplace_back();
    for (int c : target_x) ts.push_back({r[c], r[c + 1], r[c + 2], r[c + 3]});
    frames.clearance_m.push_back(r[clearance]);
  }
  return frames;
}

}  // namespace

std::string episodeViewJson(const std::string& run_dir, int episode) {
  const fs::path dir(run_dir);
  const std::string config_file = (dir / "config.yaml").string();
  if (!fs::exists(config_file))
    throw ConfigError(SourceLocation{config_file, 0, 0},
                      "not a run directory (make one with `auvlab run SCENE --out DIR`)");
  ConfigNode root = ConfigNode::loadFile(config_file);
  const auto run = root.get("run");
  if (!run || !run->node["seed"])
    throw ConfigError(SourceLocation{config_file, 0, 0}, "no 'run.seed': not the config of an `auvlab run`");
  const auto text = [&](const char* key, const std::string& otherwise) {
    return run->node[key] ? run->node[key].as<std::string>() : otherwise;
  };
  const SceneConfig scene = readConfig<SceneConfig>(root.child("scene"));
  EpisodeViewHeader header;
  header.result = episodeRecord(dir, episode);
  char name[64];
  std::snprintf(name, sizeof name, "episode_%05d.csv", episode);
  const std::string traj_file = (dir / "trajectories" / name).string();
  const EpisodeFrames frames = framesOf(readTrajectory(traj_file), scene.targets.count, traj_file);
  header.agent = text("agent", "");
  header.supervisor = text("supervisor", "");
  header.run_dir = fs::absolute(dir).string();
  header.git_revision = text("git_revision", "?");
  header.episode = episode;
  header.seed = episodeSeed(run->node["seed"].as<std::uint64_t>(), episode);
  return episodeViewJson(SceneAssets::build(scene), header, frames);
}

std::vector<std::string> writeEpisodeView(const EpisodeViewOptions& o) {
  const std::string data = episodeViewJson(o.run_dir, o.episode);
  std::vector<std::string> written;
  if (!o.json_out.empty()) {
    writeFileAtomic(o.json_out, data + "\n");
    written.push_back(o.json_out);
  }
  if (!o.html) return written;
  std::string out = o.html_out;
  if (out.empty()) {
    char name[64];
    std::snprintf(name, sizeof name, "episode_%05d.html", o.episode);
    fs::create_directories(fs::path(o.run_dir) / "views");
    out = (fs::path(o.run_dir) / "views" / name).string();
  }
  writeFileAtomic(out, episodeViewHtml(data));
  written.push_back(out);
  return written;
}

}  // namespace auvlab
