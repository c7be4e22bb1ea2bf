#include "auvlab/run/episode_view.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "auvlab/common/error.h"
#include "auvlab/common/file_io.h"
#include "auvlab/common/install_layout.h"
#include "auvlab/scene/scene_types.h"
#include "auvlab/world/display_mesh.h"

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

json poseJson(const Iso3& X) {
  const Eigen::Quaterniond q(X.rotation());
  const Vec3 p = X.translation();
  return {cm(p.x()), cm(p.y()), cm(p.z()), q.w(), q.x(), q.y(), q.z()};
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

}  // namespace auvlab
