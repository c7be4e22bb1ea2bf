#include "auvlab/plugin_api/registry.h"

#include "auvlab/common/install_layout.h"

#include <dlfcn.h>
#include <elf.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/learner_agent.h"
#include "auvlab/plugin_api/planner.h"
#include "auvlab/plugin_api/planner_agent.h"

namespace auvlab {
namespace fs = std::filesystem;

namespace {
/// The words of a plugin file's .auvlab_aliases section (AUVLAB_PLUGIN_LIBRARY), read from its ELF
/// section headers without loading it; nullopt when it is not a 64-bit ELF file or has no such section.
std::optional<std::vector<std::string>> declaredAliases(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  Elf64_Ehdr eh{};
  if (!in.read(reinterpret_cast<char*>(&eh), sizeof eh) || std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0 ||
      eh.e_ident[EI_CLASS] != ELFCLASS64 || eh.e_shentsize != sizeof(Elf64_Shdr) || eh.e_shnum == 0 ||
      eh.e_shstrndx >= eh.e_shnum)
    return std::nullopt;
  std::vector<Elf64_Shdr> sections(eh.e_shnum);
  in.seekg(static_cast<std::streamoff>(eh.e_shoff));
  if (!in.read(reinterpret_cast<char*>(sections.data()),
               static_cast<std::streamsize>(sizeof(Elf64_Shdr) * sections.size())))
    return std::nullopt;
  auto contents = [&](const Elf64_Shdr& sh, std::size_t limit) -> std::optional<std::string> {
    if (sh.sh_size > limit) return std::nullopt;
    std::string bytes(sh.sh_size, '\0');
    in.seekg(static_cast<std::streamoff>(sh.sh_offset));
    if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) return std::nullopt;
    return bytes;
  };
  const auto names = contents(sections[eh.e_shstrndx], 1 << 20);
  if (!names) return std::nullopt;
  for (const auto& sh : sections) {
    if (sh.sh_name >= names->size() || std::strcmp(names->c_str() + sh.sh_name, ".auvlab_aliases") != 0)
      continue;
    const auto text = contents(sh, 1 << 16);
    if (!text) return std::nullopt;
    std::stringstream words(std::string(text->c_str()));  // up to the terminating NUL
    std::vector<std::string> out;
    for (std::string w; words >> w;) out.push_back(w);
    return out;
  }
  return std::nullopt;
}
}  // namespace

namespace {
PluginInfo describePlugin(std::string alias, PluginKind kind, std::string version, std::string library,
                          std::string description, std::vector<ParamDecl> params) {
  PluginInfo info;
  info.alias = std::move(alias);
  info.kind = kind;
  info.version = std::move(version);
  info.library = std::move(library);
  info.description = std::move(description);
  // Two declarations of one name would let one silently shadow the other's default: a plugin's bug.
  for (std::size_t i = 0; i < params.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (params[i].name == params[j].name)
        throw std::invalid_argument("plugin '" + info.alias + "' (" + info.library +
                                    ") declares parameter '" + params[i].name + "' twice");
  info.params = std::move(params);
  return info;
}
}  // namespace

PluginInfo& PluginRegistrar::add(PluginInfo info) {
  const std::string word = std::string(kindName(info.kind)) + ":" + info.alias;
  if (declared_ && std::find(declared_->begin(), declared_->end(), word) == declared_->end())
    throw ConfigError("plugin library '" + library_ + "' registers " + word +
                      ", which its AUVLAB_PLUGIN_LIBRARY aliases do not declare");
  return entries_.emplace_back(std::move(info));
}

void PluginRegistrar::finish() const {
  if (!declared_) return;
  for (const std::string& word : *declared_)
    if (std::none_of(entries_.begin(), entries_.end(), [&](const PluginInfo& e) {
          return std::string(kindName(e.kind)) + ":" + e.alias == word;
        }))
      throw ConfigError("plugin library '" + library_ + "' declares " + word +
                        " in its AUVLAB_PLUGIN_LIBRARY aliases but registers nothing under it");
}

void PluginRegistrar::addAgent(std::string alias, std::string version, std::string description,
                               std::vector<ParamDecl> params,
                               std::function<std::unique_ptr<Agent>(const AgentContext&)> factory) {
  add(describePlugin(std::move(alias), PluginKind::Agent, std::move(version), library_,
                     std::move(description), std::move(params)))
      .make_agent = std::move(factory);
}

void PluginRegistrar::addLearner(std::string alias, std::string version, std::string description,
                                 std::vector<ParamDecl> params,
                                 std::function<std::unique_ptr<Learner>(const LearnerContext&)> factory) {
  add(describePlugin(std::move(alias), PluginKind::Learner, std::move(version), library_,
                     std::move(description), std::move(params)))
      .make_learner = std::move(factory);
}

void PluginRegistrar::addPlanner(std::string alias, std::string version, std::string description,
                                 std::vector<ParamDecl> params,
                                 std::function<std::unique_ptr<Planner>(const PlannerContext&)> factory) {
  add(describePlugin(std::move(alias), PluginKind::Planner, std::move(version), library_,
                     std::move(description), std::move(params)))
      .make_planner = std::move(factory);
}

void PluginRegistrar::addCollisionBackend(std::string alias, std::string version, std::string description,
                                          std::function<std::unique_ptr<CollisionWorld>()> factory) {
  add(describePlugin(std::move(alias), PluginKind::CollisionBackend, std::move(version), library_,
                     std::move(description), {}))
      .make_collision = std::move(factory);
}

PluginRegistry::PluginRegistry(std::vector<std::string> extra_paths) : search_path_(std::move(extra_paths)) {
  if (const char* env = std::getenv("AUVLAB_PLUGIN_PATH")) {
    std::stringstream ss(env);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (!dir.empty()) search_path_.push_back(dir);
  }
  for (const auto& dir : defaultPluginDirs()) search_path_.push_back(dir);

  PluginRegistrar builtin("built-in");
  const std::string version = "1.0";
  builtin.addAgent("greedy", version, "pure pursuit of the nearest uncaptured target (ignores obstacles)", {},
                   [](const AgentContext&) { return std::make_unique<GreedyAgent>(); });
  builtin.addAgent("random", version, "uniform random hybrid actions", {},
                   [](const AgentContext&) { return std::make_unique<RandomAgent>(); });
  builtin.addAgent("adversary", version,
                   "test agent: full speed at the nearest obstacle, seabed or wall (for the supervisor)", {},
                   [](const AgentContext&) { return std::make_unique<AdversaryAgent>(); });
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
  using AbiFn = const char* (*)();
  using RegisterFn = void (*)(PluginRegistrar*);
  auto abi = reinterpret_cast<AbiFn>(dlsym(handle, "auvlab_plugin_abi_tag"));
  auto reg = reinterpret_cast<RegisterFn>(dlsym(handle, "auvlab_plugin_register"));
  if (!abi || !reg) {
    dlclose(handle);
    throw ConfigError("plugin library '" + canonical +
                      "' lacks the entry symbols auvlab_plugin_abi_tag / auvlab_plugin_register "
                      "(was it built with AUVLAB_PLUGIN_LIBRARY?)");
  }
  if (const std::string tag = abi(); tag != AUVLAB_ABI_TAG) {
    dlclose(handle);
    throw ConfigError("plugin library '" + canonical +
                      "' was built against another auvlab: its ABI tag is '" + tag + "', this auvlab's is '" +
                      AUVLAB_ABI_TAG + "'; rebuild the plugin against this one");
  }
  const auto declared = declaredAliases(canonical);
  if (!declared) {
    dlclose(handle);
    throw ConfigError("plugin library '" + canonical +
                      "' declares no aliases (build it with AUVLAB_PLUGIN_LIBRARY(registrar, KIND, TABLE))");
  }
  std::vector<PluginInfo> entries;
  try {  // what it registers must be what its file declares (PluginRegistrar checks both ways)
    PluginRegistrar registrar(canonical, *declared);
    reg(&registrar);
    registrar.finish();
    entries = std::move(registrar.entries());
  } catch (const ConfigError&) {
    dlclose(handle);  // the registrar, holding the library's factories, is gone by now
    throw;
  }
  for (const auto& e : entries)
    if (const PluginInfo* other = find(e.alias, e.kind)) {
      const std::string first = other->library;
      entries.clear();
      dlclose(handle);
      throw ConfigError("plugin library '" + canonical + "' registers " + kindName(e.kind) + ":" + e.alias +
                        ", which " + first + " already registered; one alias, one plugin");
    }
  for (auto& e : entries) add(std::move(e));
  handles_.push_back(handle);
  loaded_files_.push_back(canonical);
}

std::vector<std::string> PluginRegistry::pluginFiles() const {
  std::vector<std::string> out;
  std::set<fs::path> seen;  // a folder named twice (AUVLAB_PLUGIN_PATH and a default one) is read once
  for (const auto& dir : search_path_) {
    std::error_code ec;
    if (!fs::is_directory(dir) || !seen.insert(fs::weakly_canonical(dir, ec)).second) continue;
    std::vector<std::string> files;
    for (const auto& f : fs::directory_iterator(dir)) {
      const std::string name = f.path().filename().string();
      if (name.rfind("libauvlab_plugin_", 0) == 0 && f.path().extension() == ".so")
        files.push_back(f.path().string());
    }
    std::sort(files.begin(), files.end());
    out.insert(out.end(), files.begin(), files.end());
  }
  return out;
}

void PluginRegistry::tryLoad(const std::string& file) const {
  // One broken library must not stop the others: warn, name it, and keep the reason for the error
  // an unknown alias gives (the alias may be in the library that was refused).
  try {
    const_cast<PluginRegistry*>(this)->loadLibrary(file);
  } catch (const ConfigError& e) {
    if (refused_.find("\n  " + file + ":") != std::string::npos) return;
    spdlog::warn("skipping plugin library {}: {}", file, e.message());
    refused_ += "\n  " + file + ": " + e.message();
  }
}

void PluginRegistry::loadAll() {
  if (loaded_all_) return;
  loaded_all_ = true;
  for (const auto& f : pluginFiles()) tryLoad(f);
}

void PluginRegistry::loadProviderOf(const std::string& alias, PluginKind kind) const {
  const std::string wanted = std::string(kindName(kind)) + ":" + alias;
  std::vector<std::string> providers;
  std::set<fs::path> seen;  // one file reached by two names (a link) is one provider
  for (const auto& f : pluginFiles()) {
    const auto declared = declaredAliases(f);
    std::error_code ec;
    if (declared && std::find(declared->begin(), declared->end(), wanted) != declared->end() &&
        seen.insert(fs::weakly_canonical(f, ec)).second)
      providers.push_back(f);
  }
  // Two libraries on the search path offering one alias: which one runs would depend on the order of
  // the path, so neither is taken without the user saying which (--plugin FILE loads it first).
  if (providers.size() > 1)
    throw ConfigError("plugin alias '" + alias + "' (" + kindName(kind) + ") is declared by " +
                      std::to_string(providers.size()) + " libraries: " + providers[0] + " and " +
                      providers[1] + "; remove one from the search path or choose one with --plugin FILE");
  for (const auto& f : providers) {
    tryLoad(f);
    if (find(alias, kind)) return;
  }
}

const PluginInfo* PluginRegistry::find(const std::string& alias, PluginKind kind) const {
  for (const auto& e : entries_)
    if (e->alias == alias && e->kind == kind) return e.get();
  return nullptr;
}

const PluginInfo& PluginRegistry::require(const std::string& alias, PluginKind kind) const {
  if (const PluginInfo* p = find(alias, kind)) return *p;
  loadProviderOf(alias, kind);
  if (const PluginInfo* p = find(alias, kind)) return *p;
  throw ConfigError("unknown " + std::string(kindName(kind)) + " '" + alias + "'; known: " + aliases(kind) +
                    searched());
}

std::string PluginRegistry::aliases(PluginKind kind) const {
  std::vector<std::string> known;
  for (const auto& e : entries_)
    if (e->kind == kind) known.push_back(e->alias);
  // And those the libraries on the path declare, read from the files without loading them.
  const std::string prefix = std::string(kindName(kind)) + ":";
  for (const auto& f : pluginFiles())
    for (const auto& word : declaredAliases(f).value_or(std::vector<std::string>{}))
      if (word.rfind(prefix, 0) == 0 &&
          std::find(known.begin(), known.end(), word.substr(prefix.size())) == known.end())
        known.push_back(word.substr(prefix.size()));
  std::string out;
  for (const auto& k : known) out += (out.empty() ? "" : ", ") + k;
  return out.empty() ? "(none)" : out;
}

std::string PluginRegistry::searched() const {
  std::string dirs;
  for (const auto& d : search_path_) dirs += "\n  " + d;
  return "; plugin paths searched:" + (dirs.empty() ? std::string(" (none)") : dirs) +
         (refused_.empty() ? std::string() : "\nplugin libraries refused:" + refused_);
}

std::vector<const PluginInfo*> PluginRegistry::all() const {
  std::vector<const PluginInfo*> out;
  for (const auto& e : entries_) out.push_back(e.get());
  return out;
}

const PluginInfo* PluginRegistry::findAgentLike(const std::string& alias) const {
  constexpr PluginKind kKinds[] = {PluginKind::Agent, PluginKind::Learner, PluginKind::Planner};
  for (PluginKind kind : kKinds)
    if (const PluginInfo* p = find(alias, kind)) return p;
  for (PluginKind kind : kKinds) {
    loadProviderOf(alias, kind);
    if (const PluginInfo* p = find(alias, kind)) return p;
  }
  return nullptr;
}

std::vector<ParamDecl> PluginRegistry::agentParams(const std::string& alias) const {
  const PluginInfo* p = findAgentLike(alias);
  if (!p)  // planners are agents too (they track the targets along their paths): list every kind
    throw ConfigError("unknown agent '" + alias + "'; known: " + aliases(PluginKind::Agent) +
                      "; learners: " + aliases(PluginKind::Learner) +
                      "; planners (agents too): " + aliases(PluginKind::Planner) + searched());
  if (p->kind != PluginKind::Planner) return p->params;
  std::vector<ParamDecl> params = p->params;
  for (auto& d : PlannerTrackingAgent::declaredParams()) params.push_back(d);
  return params;
}

AgentContext PluginRegistry::agentContext(const AgentConfig& config,
                                          std::shared_ptr<const SceneAssets> assets) const {
  ParamSet params(agentParams(config.name), config.params, "agent '" + config.name + "'");
  ObservationLayout layout = presetLayout(assets->scene().observation.preset);
  return AgentContext{std::move(assets), std::move(params), this, std::move(layout)};
}

std::unique_ptr<Agent> PluginRegistry::makeAgent(const AgentConfig& config,
                                                 const std::shared_ptr<const SceneAssets>& assets) const {
  const AgentContext ctx = agentContext(config, assets);  // throws for an unknown alias
  const PluginInfo& p = *findAgentLike(config.name);
  if (p.kind == PluginKind::Agent) return p.make_agent(ctx);
  if (p.kind == PluginKind::Learner)
    return std::make_unique<LearnerAgent>(p.make_learner(LearnerContext{ctx.params, ctx.layout}));
  // A planner as a tracking agent: the planner's parameters plus the path follower's.
  std::vector<ParamValue> planner_values;
  for (const auto& v : config.params)
    if (std::any_of(p.params.begin(), p.params.end(), [&](const ParamDecl& d) { return d.name == v.key; }))
      planner_values.push_back(v);
  auto planner =
      p.make_planner(PlannerContext{assets, ParamSet(p.params, planner_values, "planner '" + p.alias + "'")});
  return std::make_unique<PlannerTrackingAgent>(std::move(planner),
                                                PlannerTrackingAgent::fromParams(ctx.params));
}

bool PluginRegistry::isLearner(const std::string& alias) const {
  const PluginInfo* p = findAgentLike(alias);
  return p && p->kind == PluginKind::Learner;
}

std::unique_ptr<Learner> PluginRegistry::makeLearner(const AgentConfig& config,
                                                     std::shared_ptr<const SceneAssets> assets) const {
  const AgentContext ctx = agentContext(config, std::move(assets));  // throws for an unknown alias
  const PluginInfo& p = *findAgentLike(config.name);
  if (p.kind != PluginKind::Learner)
    throw ConfigError("agent '" + config.name +
                      "' is not a learner (learners: " + aliases(PluginKind::Learner) + ")");
  return p.make_learner(LearnerContext{ctx.params, ctx.layout});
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
