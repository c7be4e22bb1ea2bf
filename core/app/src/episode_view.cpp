#include "auvlab/app/episode_view.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/install_layout.h"
#include "auvlab/config/schema.h"
#include "auvlab/env/tracking_env.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_config.h"

namespace auvlab {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Centimetres are below anything the page or a figure can show, and keep the page a third the size.
double cm(double v) {
  return std::round(v * 100.0) / 100.0;
}

json flatVertices(const std::vector<Vec3>& vertices) {
  json out = json::array();
  for (const Vec3& p : vertices)
    for (int k = 0; k < 3; ++k) out.push_back(cm(p[k]));
  return out;
}

json meshJson(const TriangleMesh& mesh) {
  json tris = json::array();
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) tris.push_back(t[k]);
  return {{"vertices", flatVertices(mesh.vertices)}, {"triangles", tris}};
}

// A ring of `n` points of radius r at height z, appended to m; returns the index of the first.
int addRing(TriangleMesh& m, double r, double z, int n) {
  const int first = static_cast<int>(m.vertices.size());
  for (int i = 0; i < n; ++i) {
    const double a = 2 * kPi * i / n;
    m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return first;
}

// Triangles between ring `lower` and the ring `upper` above it, facing outwards.
void joinRings(TriangleMesh& m, int lower, int upper, int n) {
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(lower + i, upper + j, upper + i);
    m.triangles.emplace_back(lower + i, lower + j, upper + j);
  }
}

// A fan from a ring to `tip`, facing up (a top cap) or down (a bottom cap).
void capRing(TriangleMesh& m, int ring, int n, const Vec3& tip, bool up) {
  const int c = static_cast<int>(m.vertices.size());
  m.vertices.push_back(tip);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    if (up)
      m.triangles.emplace_back(ring + i, ring + j, c);
    else
      m.triangles.emplace_back(ring + j, ring + i, c);
  }
}

}  // namespace

TriangleMesh displayMesh(const CollisionShape& s) {
  constexpr int n = 24;
  TriangleMesh m;
  switch (s.type) {
    case CollisionShape::Type::Mesh:
      return *s.mesh;
    case CollisionShape::Type::Box: {
      const Vec3 h = s.size / 2;
      for (int i = 0; i < 8; ++i)
        m.vertices.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
      const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                               {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& f : faces) {
        m.triangles.emplace_back(f[0], f[1], f[2]);
        m.triangles.emplace_back(f[0], f[2], f[3]);
      }
      return m;
    }
    case CollisionShape::Type::Cylinder: {
      const double h = s.length / 2;
      const int bottom = addRing(m, s.radius, -h, n), top = addRing(m, s.radius, h, n);
      joinRings(m, bottom, top, n);
      capRing(m, top, n, Vec3(0, 0, h), true);
      capRing(m, bottom, n, Vec3(0, 0, -h), false);
      return m;
    }
    case CollisionShape::Type::Sphere:
    case CollisionShape::Type::Capsule: {
      // Latitude rings; a capsule's hemispheres sit at +-length/2 along z, joined at the equator.
      const double h = s.type == CollisionShape::Type::Capsule ? s.length / 2 : 0.0;
      constexpr int lat = 8;
      std::vector<int> rings;
      for (int k = -lat + 1; k < lat; ++k) {
        const double phi = kPi / 2 * k / lat, r = s.radius * std::cos(phi), z = s.radius * std::sin(phi);
        if (k <= 0) rings.push_back(addRing(m, r, z - h, n));
        if (k > 0 || (k == 0 && h > 0)) rings.push_back(addRing(m, r, z + h, n));
      }
      for (std::size_t r = 0; r + 1 < rings.size(); ++r) joinRings(m, rings[r], rings[r + 1], n);
      capRing(m, rings.front(), n, Vec3(0, 0, -s.radius - h), false);
      capRing(m, rings.back(), n, Vec3(0, 0, s.radius + h), true);
      return m;
    }
  }
  return m;
}

namespace {

json poseJson(const Iso3& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Vec3 p = X.translation();
  return {cm(p.x()), cm(p.y()), cm(p.z()), q.w(), q.x(), q.y(), q.z()};
}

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

json framesJson(const EpisodeFrames& f) {
  json frames = {{"time_s", f.time_s},
                 {"vehicle", json::array()},
                 {"targets", json::array()},
                 {"clearance_m", f.clearance_m}};
  for (const auto& v : f.vehicle) frames["vehicle"].push_back({cm(v[0]), cm(v[1]), cm(v[2]), v[3], v[4]});
  for (const auto& frame : f.targets) {
    json ts = json::array();
    for (const auto& t : frame) ts.push_back({cm(t[0]), cm(t[1]), cm(t[2]), static_cast<int>(t[3])});
    frames["targets"].push_back(ts);
  }
  return frames;
}

// Captures (a target's flag rising) and how the episode ended, with the frame they happen in.
json eventsJson(const json& frames, const EpisodeRecord& rec) {
  json events = json::array();
  const json& targets = frames["targets"];
  for (std::size_t k = 1; k < targets.size(); ++k)
    for (std::size_t i = 0; i < targets[k].size(); ++i)
      if (targets[k][i][3] == 1 && targets[k - 1][i][3] == 0)
        events.push_back({{"frame", k}, {"type", "capture"}, {"target", i}});
  events.push_back({{"frame", targets.size() - 1}, {"type", terminationName(rec.termination)}});
  return events;
}

// The episode's current on a coarse grid of the workspace, above the seabed.
json currentJson(const TrackingEnv& env) {
  json points = json::array(), velocity = json::array();
  if (!env.current().enabled()) return {{"points", points}, {"velocity", velocity}};
  const auto& ws = env.scene().workspace;
  constexpr int nxy = 9, nz = 4;
  for (int i = 0; i < nxy; ++i)
    for (int j = 0; j < nxy; ++j)
      for (int k = 0; k < nz; ++k) {
        const Vec3 p_W(ws.min.x() + (i + 0.5) * (ws.max.x() - ws.min.x()) / nxy,
                       ws.min.y() + (j + 0.5) * (ws.max.y() - ws.min.y()) / nxy,
                       ws.min.z() + (k + 0.5) * (ws.max.z() - ws.min.z()) / nz);
        if (env.collision().underSeabed(p_W, ws.max.z())) continue;
        const Vec3 v_W = env.current().velocity(p_W);
        points.push_back({cm(p_W.x()), cm(p_W.y()), cm(p_W.z())});
        velocity.push_back({v_W.x(), v_W.y(), v_W.z()});
      }
  return {{"points", points}, {"velocity", velocity}};
}

json obstaclesJson(const SceneAssets& assets, const json& times) {
  static const char* kTypeNames[] = {"sphere", "box", "capsule", "cylinder", "mesh"};
  json out = json::array();
  for (const ObstacleAsset& o : assets.obstacles()) {
    const bool moving = o.motion.type != ObstacleMotionType::Static;
    json poses = json::array();
    if (moving)
      for (const auto& t : times) poses.push_back(poseJson(obstaclePoseAt(o, t, assets.scene().workspace)));
    else
      poses.push_back(poseJson(o.X_WO));
    json j = meshJson(displayMesh(o.shape));
    j["name"] = o.name;
    j["type"] = kTypeNames[static_cast<int>(o.shape.type)];
    j["moving"] = moving;
    j["poses"] = poses;
    out.push_back(j);
  }
  return out;
}

// The seabed triangles over the workspace's x-y extent (the rest of a large seabed is never seen).
json seabedJson(const SceneAssets& assets) {
  if (!assets.seabed()) return nullptr;
  const auto& ws = assets.scene().workspace;
  const TriangleMesh& full = *assets.seabed();
  TriangleMesh cropped;
  std::vector<int> index(full.vertices.size(), -1);
  for (const auto& t : full.triangles) {
    const Vec3 c = (full.vertices[t[0]] + full.vertices[t[1]] + full.vertices[t[2]]) / 3;
    if (c.x() < ws.min.x() || c.x() > ws.max.x() || c.y() < ws.min.y() || c.y() > ws.max.y()) continue;
    Eigen::Vector3i tri;
    for (int k = 0; k < 3; ++k) {
      int& i = index[static_cast<std::size_t>(t[k])];
      if (i < 0) {
        i = static_cast<int>(cropped.vertices.size());
        cropped.vertices.push_back(full.vertices[static_cast<std::size_t>(t[k])]);
      }
      tri[k] = i;
    }
    cropped.triangles.push_back(tri);
  }
  return meshJson(cropped);
}

}  // namespace

void EpisodeFrames::clear() {
  time_s.clear();
  vehicle.clear();
  targets.clear();
  clearance_m.clear();
}

void EpisodeFrames::append(const TrackingEnv& env, const StepResult* step) {
  const VehicleState& x = env.vehicle();
  time_s.push_back(env.time());
  vehicle.push_back({x.p_W.x(), x.p_W.y(), x.p_W.z(), x.yaw, x.pitch});
  auto& ts = targets.emplace_back();
  for (const auto& t : env.targets()) ts.push_back({t.p_W.x(), t.p_W.y(), t.p_W.z(), t.captured ? 1.0 : 0.0});
  clearance_m.push_back(step ? step->clearance_m
                             : std::min(env.surroundings().clearance(), env.scene().sensing.range_m));
}

std::string episodeViewJson(const std::shared_ptr<const SceneAssets>& assets, const EpisodeViewHeader& h,
                            const EpisodeFrames& f) {
  if (f.size() == 0) throw std::invalid_argument("an episode view needs at least one frame");
  const SceneConfig& scene = assets->scene();
  TrackingEnv env(assets);
  env.reset(h.seed);  // the episode's current field
  const json frames = framesJson(f);
  const EpisodeRecord& rec = h.result;
  const json view = {
      {"format", "auvlab-episode-view/1"},
      {"scene", scene.name},
      {"agent", h.agent},
      {"supervisor", h.supervisor},
      {"run_dir", h.run_dir},
      {"episode", h.episode},
      {"seed", std::to_string(h.seed)},  // a string: JavaScript numbers hold 53 bits
      {"git_revision", h.git_revision},
      {"result",
       {{"termination", terminationName(rec.termination)},
        {"success", rec.success},
        {"targets_captured", rec.targets_captured},
        {"path_length_m", rec.path_length_m},
        {"steps", rec.steps},
        {"return", rec.ret}}},
      {"workspace",
       {{"min", flatVertices({scene.workspace.min})}, {"max", flatVertices({scene.workspace.max})}}},
      {"hull",
       {{"type", nameOf(scene.auv.shape.type, hullShapeNames())},
        {"radius_m", scene.auv.shape.radius_m},
        {"length_m", scene.auv.shape.length_m},
        {"size_m", flatVertices({scene.auv.shape.size})}}},
      {"capture_radius_m", scene.auv.capture_radius_m},
      {"seabed", seabedJson(*assets)},
      {"obstacles", obstaclesJson(*assets, frames["time_s"])},
      {"frames", frames},
      {"events", eventsJson(frames, rec)},
      {"current", currentJson(env)}};
  return view.dump();
}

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

std::string threeJsDir() {
  if (const char* env = std::getenv("AUVLAB_THREE_DIR")) return env;
  return "/usr/share/javascript/three";
}

namespace {
std::string requiredFile(const fs::path& file, const std::string& what) {
  if (!fs::exists(file)) throw ConfigError(SourceLocation{file.string(), 0, 0}, "not found: " + what);
  return readTextFile(file.string());
}

void replaceMarker(std::string& page, const std::string& marker, const std::string& content) {
  const auto at = page.find(marker);
  if (at == std::string::npos) throw std::runtime_error("view template lacks " + marker);
  page.replace(at, marker.size(), content);
}
}  // namespace

std::string scriptSafeJson(const std::string& json_text) {
  // Outside strings JSON has none of these characters, and inside one each is a character of its own
  // (never part of an escape sequence), so its escape reads back as the same string.
  static const std::pair<std::string_view, std::string_view> kEscapes[] = {
      {"<", "\\u003c"}, {">", "\\u003e"}, {"&", "\\u0026"}, {"\u2028", "\\u2028"}, {"\u2029", "\\u2029"}};
  std::string out;
  out.reserve(json_text.size());
  for (std::size_t i = 0; i < json_text.size();) {
    const auto* e = std::find_if(std::begin(kEscapes), std::end(kEscapes), [&](const auto& p) {
      return json_text.compare(i, p.first.size(), p.first) == 0;
    });
    if (e == std::end(kEscapes)) {
      out += json_text[i++];
    } else {
      out += e->second;
      i += e->first.size();
    }
  }
  return out;
}

std::string episodeViewHtml(const std::string& view_json) {
  const fs::path three(threeJsDir());
  const std::string why = "auvlab view inlines three.js from Debian's libjs-three (scripts/install-deps.sh)";
  std::string page = requiredFile(fs::path(dataDir()) / "view" / "episode_view.html", "the viewer template");
  const std::string script =
      requiredFile(fs::path(dataDir()) / "view" / "episode_view.js", "the viewer script");
  replaceMarker(page, "/*AUVLAB_THREE*/", requiredFile(three / "three.min.js", why));
  replaceMarker(page, "/*AUVLAB_ORBIT_CONTROLS*/",
                requiredFile(three / "examples" / "js" / "controls" / "OrbitControls.js", why));
  replaceMarker(page, "/*AUVLAB_DATA*/", scriptSafeJson(view_json));
  replaceMarker(page, "/*AUVLAB_VIEWER*/", script);
  return page;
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
