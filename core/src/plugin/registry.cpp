#include "auvlab/plugin/registry.h"

#include <dlfcn.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "auvlab/agents/agent.h"
#include "auvlab/agents/planner_agent.h"
#include "auvlab/agents/supervisor.h"
#include "auvlab/planning/planner.h"

#ifndef AUVLAB_PLUGIN_BUILD_DIR
#define AUVLAB_PLUGIN_BUILD_DIR ""
#endif
#ifndef AUVLAB_PLUGIN_INSTALL_DIR
#define AUVLAB_PLUGIN_INSTALL_DIR ""
#endif

namespace auvlab {
namespace fs = std::filesystem;

const char* kindName(PluginKind kind) {
  switch (kind) {
    case PluginKind::Agent:
      return "agent";
    case PluginKind::Planner:
      return "planner";
    case PluginKind::CollisionBackend:
      return "collision";
  }
  return "?";
}

namespace {
PluginInfo describePlugin(std::string alias, PluginKind kind, std::string version, std::string library,
                          std::string description, std::vector<ParamDecl> params) {
  PluginInfo info;
  info.alias = std::move(alias);
  info.kind = kind;
  info.version = std::move(version);
  info.library = std::move(library);
  info.description = std::move(description);
  info.params = std::move(params);
  return info;
}
}  // namespace

void PluginRegistrar::addAgent(std::string alias, std::string version, std::string description,
                               std::vector<ParamDecl> params,
                               std::function<std::unique_ptr<Agent>(const AgentContext&)> factory) {
  entries_.push_back(describePlugin(std::move(alias), PluginKind::Agent, std::move(version), library_,
                                    std::move(description), std::move(params)));
  entries_.back().make_agent = std::move(factory);
}

void PluginRegistrar::addPlanner(std::string alias, std::string version, std::string description,
                                 std::vector<ParamDecl> params,
                                 std::function<std::unique_ptr<Planner>(const PlannerContext&)> factory) {
  entries_.push_back(describePlugin(std::move(alias), PluginKind::Planner, std::move(version), library_,
                                    std::move(description), std::move(params)));
  entries_.back().make_planner = std::move(factory);
}

void PluginRegistrar::addCollisionBackend(std::string alias, std::string version, std::string description,
                                          std::function<std::unique_ptr<CollisionWorld>()> factory) {
  entries_.push_back(describePlugin(std::move(alias), PluginKind::CollisionBackend, std::move(version),
                                    library_, std::move(description), {}));
  entries_.back().make_collision = std::move(factory);
}

PluginRegistry::PluginRegistry(std::vector<std::string> extra_paths) : search_path_(std::move(extra_paths)) {
  if (const char* env = std::getenv("AUVLAB_PLUGIN_PATH")) {
    std::stringstream ss(env);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (!dir.empty()) search_path_.push_back(dir);
  }
  for (const char* dir : {AUVLAB_PLUGIN_BUILD_DIR, AUVLAB_PLUGIN_INSTALL_DIR})
    if (*dir) search_path_.emplace_back(dir);

  PluginRegistrar builtin("built-in");
  const std::string version = "1.0";
  builtin.addAgent("greedy", version, "pure pursuit of the nearest uncaptured target (ignores obstacles)", {},
                   [](const AgentContext&) { return std::make_unique<GreedyAgent>(); });
  builtin.addAgent("random", version, "uniform random hybrid actions", {},
                   [](const AgentContext&) { return std::make_unique<RandomAgent>(); });
  builtin.addCollisionBackend("fcl", version, "FCL 0.7: BVH<OBBRSS> meshes, dynamic AABB tree broadphase",
                              [] { return makeFclCollisionWorld(); });
  for (auto& e : builtin.entries()) add(std::move(e));
}

PluginRegistry::~PluginRegistry() = default;  // libraries stay loaded: objects they made may outlive us

void PluginRegistry::add(PluginInfo info) {
  for (const auto& e : entries_)
    if (e->alias == info.alias && e->kind == info.kind) {
      spdlog::warn("plugin alias '{}' ({}) from {} is already registered by {}; keeping the first",
                   info.alias, kindName(info.kind), info.library, e->library);
      return;
    }
  entries_.push_back(std::make_unique<PluginInfo>(std::move(info)));
}

void PluginRegistry::loadLibrary(const std::string& path_or_name) {
  std::string path = path_or_name;
  if (!fs::exists(path) && path.find('/') == std::string::npos) {
    for (const auto& dir : search_path_)
      if (fs::exists(fs::path(dir) / path)) {
        path = (fs::path(dir) / path).string();
        break;
      }
  }
  if (!fs::exists(path)) {
    std::string dirs;
    for (const auto& d : search_path_) dirs += "\n  " + d;
    throw ConfigError("plugin library '" + path_or_name + "' not found; searched:" + dirs);
  }
  const std::string canonical = fs::canonical(path).string();
  if (std::find(loaded_files_.begin(), loaded_files_.end(), canonical) != loaded_files_.end()) return;
  void* handle = dlopen(canonical.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw ConfigError("cannot load plugin library '" + canonical + "': " + dlerror());
  using AbiFn = int (*)();
  using RegisterFn = void (*)(PluginRegistrar*);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "auvlab_plugin_abi_version"));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, "auvlab_plugin_register"));
  if (!abi || !reg) {
    dlclose(handle);
    throw ConfigError("plugin library '" + canonical +
                      "' lacks the entry symbols auvlab_plugin_abi_version / auvlab_plugin_register "
                      "(was it built with AUVLAB_PLUGIN_LIBRARY?)");
  }
  if (abi() != kPluginAbiVersion) {
    const int found = abi();
    dlclose(handle);
    throw ConfigError("plugin library '" + canonical + "' has ABI version " + std::to_string(found) +
                      ", this auvlab needs " + std::to_string(kPluginAbiVersion) + "; rebuild the plugin");
  }
  PluginRegistrar registrar(canonical);
  reg(&registrar);
  for (auto& e : registrar.entries()) add(std::move(e));
  handles_.push_back(handle);
  loaded_files_.push_back(canonical);
}

void PluginRegistry::loadAll() {
  if (loaded_all_) return;
  loaded_all_ = true;
  for (const auto& dir : search_path_) {
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(dir)) {
      const std::string name = f.path().filename().string();
      if (name.rfind("libauvlab_plugin_", 0) == 0 && f.path().extension() == ".so") files.push_back(f.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) const_cast<PluginRegistry*>(this)->loadLibrary(f.string());
  }
}

const PluginInfo* PluginRegistry::find(const std::string& alias, PluginKind kind) const {
  for (const auto& e : entries_)
    if (e->alias == alias && e->kind == kind) return e.get();
  return nullptr;
}

const PluginInfo& PluginRegistry::require(const std::string& alias, PluginKind kind) const {
  if (const PluginInfo* p = find(alias, kind)) return *p;
  const_cast<PluginRegistry*>(this)->loadAll();
  if (const PluginInfo* p = find(alias, kind)) return *p;
  throw ConfigError("unknown " + std::string(kindName(kind)) + " '" + alias + "'; known: " + aliases(kind) +
                    searched());
}

std::string PluginRegistry::aliases(PluginKind kind) const {
  std::string known;
  for (const auto& e : entries_)
    if (e->kind == kind) known += (known.empty() ? "" : ", ") + e->alias;
  return known.empty() ? "(none)" : known;
}

std::string PluginRegistry::searched() const {
  std::string dirs;
  for (const auto& d : search_path_) dirs += "\n  " + d;
  return "; plugin paths searched:" + (dirs.empty() ? std::string(" (none)") : dirs);
}

std::vector<const PluginInfo*> PluginRegistry::all() const {
  std::vector<const PluginInfo*> out;
  for (const auto& e : entries_) out.push_back(e.get());
  return out;
}

std::vector<ParamDecl> PluginRegistry::agentParams(const std::string& alias) const {
  if (const PluginInfo* a = find(alias, PluginKind::Agent)) return a->params;
  const PluginInfo* planner = find(alias, PluginKind::Planner);
  if (!planner) {
    const_cast<PluginRegistry*>(this)->loadAll();
    if (const PluginInfo* a = find(alias, PluginKind::Agent)) return a->params;
    planner = find(alias, PluginKind::Planner);
  }
  if (!planner)  // planners are agents too (they track the targets along their paths): list both
    throw ConfigError("unknown agent '" + alias + "'; known: " + aliases(PluginKind::Agent) +
                      "; planners (agents too): " + aliases(PluginKind::Planner) + searched());
  std::vector<ParamDecl> params = planner->params;
  for (auto& d : PlannerTrackingAgent::declaredParams()) params.push_back(d);
  return params;
}

std::unique_ptr<Agent> PluginRegistry::makeAgent(const AgentConfig& config,
                                                 std::shared_ptr<const SceneAssets> assets) const {
  const std::vector<ParamDecl> decls = agentParams(config.name);
  ParamSet params(decls, config.params, "agent '" + config.name + "'");
  std::unique_ptr<Agent> agent;
  if (const PluginInfo* a = find(config.name, PluginKind::Agent)) {
    agent = a->make_agent(AgentContext{assets, params, this});
  } else {
    // A planner as a tracking agent: the planner's parameters plus the path follower's.
    const PluginInfo& p = require(config.name, PluginKind::Planner);
    std::vector<ParamValue> planner_values;
    for (const auto& v : config.params)
      if (std::any_of(p.params.begin(), p.params.end(), [&](const ParamDecl& d) { return d.name == v.key; }))
        planner_values.push_back(v);
    auto planner = p.make_planner(
        PlannerContext{assets, ParamSet(p.params, planner_values, "planner '" + p.alias + "'")});
    agent =
        std::make_unique<PlannerTrackingAgent>(std::move(planner), PlannerTrackingAgent::fromParams(params));
  }
  const SupervisorConfig& sup = assets->scene().supervisor;
  if (sup.enabled)
    agent = std::make_unique<SupervisedAgent>(std::move(agent), makePlanner(sup.planner, {}, assets), assets);
  return agent;
}

std::unique_ptr<Planner> PluginRegistry::makePlanner(const std::string& alias,
                                                     const std::vector<ParamValue>& params,
                                                     std::shared_ptr<const SceneAssets> assets) const {
  const PluginInfo& p = require(alias, PluginKind::Planner);
  return p.make_planner(
      PlannerContext{std::move(assets), ParamSet(p.params, params, "planner '" + alias + "'")});
}

CollisionWorldFactory PluginRegistry::collisionFactory(const std::string& alias) const {
  return require(alias, PluginKind::CollisionBackend).make_collision;
}

}  // namespace auvlab
