#pragma once
// Plugins: agents, learners, planners and world-side backends are shared libraries (CMake MODULE) that
// register factories under aliases with one macro, AUVLAB_PLUGIN_LIBRARY, which also records the
// plugin's ABI tag. The registry finds them on a search path (AUVLAB_PLUGIN_PATH, then the plugin
// folder beside the core library: common/install_layout.h), loads them on demand, and creates objects
// by alias. Built-in agents (greedy, random) and the built-in collision backend (fcl) are in the same
// registry. A library whose ABI tag differs from the core's (another auvlab version, other public
// headers, another compiler or standard library) is refused, naming both tags.
//
// A plugin library lists what it provides once, in a constexpr table (of aliases, or of structs with an
// `alias` member), and registers it from that table:
//   #include "auvlab/plugin_api/registry.h"
//   constexpr const char* kPlanners[] = {"rrtconnect", "rrtstar"};
//   AUVLAB_PLUGIN_LIBRARY(registrar, auvlab::PluginKind::Planner, kPlanners) {
//     for (const char* alias : kPlanners)
//       registrar.addPlanner(alias, "1.0", "OMPL ...", declaredParams(alias), factory);
//     // addAgent (agents/agent.h), addLearner (plugin_api/learner.h), addCollisionBackend likewise
//   }
//
// Thread safety: load and look up from one thread; created objects follow their own rules.

#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "auvlab/env/observation.h"
#include "auvlab/plugin_api/abi_tag.h"  // generated: auvlab's version and the public headers' hash
#include "auvlab/plugin_api/params.h"

namespace auvlab {

#define AUVLAB_ABI_STR2(x) #x
#define AUVLAB_ABI_STR(x) AUVLAB_ABI_STR2(x)
#if defined(__clang__)
#define AUVLAB_ABI_COMPILER "clang " __clang_version__
#elif defined(__GNUC__)
#define AUVLAB_ABI_COMPILER "gcc " __VERSION__
#else
#define AUVLAB_ABI_COMPILER "unknown compiler"
#endif
/// The ABI tag of the code that expands it: what a plugin and the auvlab loading it must share.
#define AUVLAB_ABI_TAG                                                                         \
  "auvlab " AUVLAB_ABI_VERSION "; headers " AUVLAB_ABI_HEADERS_SHA256 "; " AUVLAB_ABI_COMPILER \
  "; libstdc++ " AUVLAB_ABI_STR(_GLIBCXX_RELEASE) "." AUVLAB_ABI_STR(__GLIBCXX__)

class Agent;
class Learner;
class Planner;
class CollisionWorld;
class SceneAssets;
struct PlannerContext;
struct AgentConfig;
class PluginRegistry;

/// What a plugin provides. A learner acts like an agent and also trains (plugin_api/learner.h): its own
/// kind, so "can this be trained?" is a registry question, answered without building its networks.
enum class PluginKind { Agent, Learner, Planner, CollisionBackend };
/// "agent", "learner", "planner", "collision": the KIND of a "KIND:ALIAS" word.
constexpr const char* kindName(PluginKind kind) {
  switch (kind) {
    case PluginKind::Agent:
      return "agent";
    case PluginKind::Learner:
      return "learner";
    case PluginKind::Planner:
      return "planner";
    case PluginKind::CollisionBackend:
      return "collision";
  }
  return "?";
}

/// What an agent factory receives.
struct AgentContext {
  std::shared_ptr<const SceneAssets> assets;
  ParamSet params;
  const PluginRegistry* registry = nullptr;  // for agents that build on other plugins (trackers)
  /// The observation the scene's preset gives.
  ObservationLayout layout;
};

/// What a learner factory receives: its parameters and the observation it acts on (the scene's preset:
/// what its networks take), nothing of the world. The action is the hybrid action of
/// execution/hybrid_action.h (kManeuvers maneuvers, kActionParams parameters in [-1, 1]).
struct LearnerContext {
  ParamSet params;
  ObservationLayout layout;
};

struct PluginInfo {
  std::string alias;
  PluginKind kind = PluginKind::Agent;
  std::string version;
  std::string library;  // "built-in" or the shared library's path
  std::string description;
  std::vector<ParamDecl> params;
  std::function<std::unique_ptr<Agent>(const AgentContext&)> make_agent;
  std::function<std::unique_ptr<Learner>(const LearnerContext&)> make_learner;
  std::function<std::unique_ptr<Planner>(const PlannerContext&)> make_planner;
  std::function<std::unique_ptr<CollisionWorld>()> make_collision;
};

/// What a plugin library's registration function receives. Given the "KIND:ALIAS" words the library
/// declares (its AUVLAB_PLUGIN_LIBRARY table), it refuses an alias the table does not hold, and finish()
/// one the table holds but nothing registered; the built-ins are registered without such a list.
class PluginRegistrar {
 public:
  explicit PluginRegistrar(std::string library, std::optional<std::vector<std::string>> declared = {})
      : library_(std::move(library)), declared_(std::move(declared)) {}
  void addAgent(std::string alias, std::string version, std::string description,
                std::vector<ParamDecl> params,
                std::function<std::unique_ptr<Agent>(const AgentContext&)> factory);
  void addLearner(std::string alias, std::string version, std::string description,
                  std::vector<ParamDecl> params,
                  std::function<std::unique_ptr<Learner>(const LearnerContext&)> factory);
  void addPlanner(std::string alias, std::string version, std::string description,
                  std::vector<ParamDecl> params,
                  std::function<std::unique_ptr<Planner>(const PlannerContext&)> factory);
  void addCollisionBackend(std::string alias, std::string version, std::string description,
                           std::function<std::unique_ptr<CollisionWorld>()> factory);
  /// ConfigError naming the library and the first declared alias that nothing registered.
  void finish() const;
  std::vector<PluginInfo>& entries() { return entries_; }

 private:
  /// Appends `info` (ConfigError when the declared aliases lack it) and returns it.
  PluginInfo& add(PluginInfo info);
  std::string library_;
  std::optional<std::vector<std::string>> declared_;
  std::vector<PluginInfo> entries_;
};

class PluginRegistry {
 public:
  /// A registry with the built-ins; `extra_paths` come first on the search path.
  explicit PluginRegistry(std::vector<std::string> extra_paths = {});
  ~PluginRegistry();
  PluginRegistry(const PluginRegistry&) = delete;
  PluginRegistry& operator=(const PluginRegistry&) = delete;

  /// Directories searched for libauvlab_plugin_*.so, in order.
  const std::vector<std::string>& searchPath() const { return search_path_; }
  /// Loads one plugin library (a path, or a file name looked up on the search path). Throws a
  /// ConfigError for a missing library, a missing entry symbol or an ABI mismatch.
  void loadLibrary(const std::string& path_or_name);
  /// Loads every plugin library on the search path (once).
  void loadAll();

  /// The plugin with this alias and kind; loads the search path when it is not already known.
  /// Throws a ConfigError naming the alias, the paths searched and the aliases known.
  const PluginInfo& require(const std::string& alias, PluginKind kind) const;
  const PluginInfo* find(const std::string& alias, PluginKind kind) const;
  std::vector<const PluginInfo*> all() const;

  /// An agent by alias: a built-in, an agent or learner plugin, or a planner wrapped as a tracking
  /// agent. The fallback supervisor is not applied here but by the job that runs the agent
  /// (run/job_agent.h).
  std::unique_ptr<Agent> makeAgent(const AgentConfig& config,
                                   const std::shared_ptr<const SceneAssets>& assets) const;
  /// Whether `alias` names a learner (loading the library that declares it, if any).
  bool isLearner(const std::string& alias) const;
  /// A learner by alias; a ConfigError naming the learners known when `config.name` is not one.
  std::unique_ptr<Learner> makeLearner(const AgentConfig& config,
                                       std::shared_ptr<const SceneAssets> assets) const;
  /// The declared parameters of what makeAgent() would create.
  std::vector<ParamDecl> agentParams(const std::string& alias) const;
  std::unique_ptr<Planner> makePlanner(const std::string& alias, const std::vector<ParamValue>& params,
                                       std::shared_ptr<const SceneAssets> assets) const;
  /// The collision backend factory for SceneAssets::build (a CollisionWorldFactory).
  std::function<std::unique_ptr<CollisionWorld>()> collisionFactory(const std::string& alias) const;

 private:
  void add(PluginInfo info);
  /// The agent, learner or planner (an agent too) named `alias`, loading its library when needed.
  const PluginInfo* findAgentLike(const std::string& alias) const;
  AgentContext agentContext(const AgentConfig& config, std::shared_ptr<const SceneAssets> assets) const;
  /// "a, b, c" of the known aliases of a kind ("(none)"), and the search path for messages.
  std::string aliases(PluginKind kind) const;
  std::string searched() const;
  std::vector<std::string> search_path_;
  mutable std::vector<std::unique_ptr<PluginInfo>> entries_;
  mutable std::vector<void*> handles_;
  mutable std::vector<std::string> loaded_files_;
  mutable bool loaded_all_ = false;
  mutable std::string refused_;  // "\n  FILE: reason" of each library that could not be loaded
  /// loadLibrary(), turning a failure into a warning and a line of refused_.
  void tryLoad(const std::string& file) const;
  /// Loads the library on the search path that declares `kind:alias` (nothing when none does).
  void loadProviderOf(const std::string& alias, PluginKind kind) const;
  /// The libauvlab_plugin_*.so files on the search path, in search order.
  std::vector<std::string> pluginFiles() const;
};

}  // namespace auvlab

namespace auvlab::plugin_section {
/// An entry's alias: the entry itself (a const char*) or its `alias` member.
template <class Entry>
constexpr const char* aliasOf(const Entry& entry) {
  if constexpr (std::is_convertible_v<const Entry&, const char*>)
    return entry;
  else
    return entry.alias;
}
constexpr std::size_t length(const char* text) {
  std::size_t n = 0;
  while (text[n] != '\0') ++n;
  return n;
}
/// The bytes of "KIND:ALIAS KIND:ALIAS ... " for every entry of `table`, with the closing NUL.
template <class Table>
constexpr std::size_t size(PluginKind kind, const Table& table) {
  std::size_t n = 1;
  for (const auto& entry : table) n += length(kindName(kind)) + 1 + length(aliasOf(entry)) + 1;
  return n;
}
/// Those words, made when the library is compiled (the registry reads them from its file).
template <std::size_t N, class Table>
constexpr std::array<char, N> words(PluginKind kind, const Table& table) {
  std::array<char, N> out{};
  std::size_t i = 0;
  const auto put = [&](const char* text) {
    while (*text != '\0') out[i++] = *text++;
  };
  for (const auto& entry : table) {
    put(kindName(kind));
    out[i++] = ':';
    put(aliasOf(entry));
    out[i++] = ' ';
  }
  return out;
}
}  // namespace auvlab::plugin_section

#define AUVLAB_PLUGIN_EXPORT extern "C" __attribute__((visibility("default")))
#define AUVLAB_PLUGIN_ALIAS_SECTION \
  extern "C" __attribute__((visibility("default"), used, section(".auvlab_aliases")))

/// Defines a plugin library's entry points, its ABI tag and the aliases it registers, then the function
/// that registers its factories (follow the macro with its body). `table` is the constexpr array of what
/// the library provides, all of `kind` (a PluginKind): aliases, or structs with an `alias` member; the
/// body registers them from it. Their "KIND:ALIAS" words (kinds: agent, learner, planner, collision) are
/// made from the table when the library is compiled and stored in an ELF section the registry reads from
/// the file without loading it, so that asking for an alias loads only the library that declares it, and
/// an unknown alias loads nothing; a library that registers an alias its table lacks, or leaves one of
/// its table's aliases unregistered, is refused.
#define AUVLAB_PLUGIN_LIBRARY(registrar, kind, table)                                            \
  AUVLAB_PLUGIN_ALIAS_SECTION constexpr auto auvlab_plugin_aliases =                             \
      ::auvlab::plugin_section::words<::auvlab::plugin_section::size(kind, table)>(kind, table); \
  static void auvlabRegisterPlugins(::auvlab::PluginRegistrar& registrar);                       \
  AUVLAB_PLUGIN_EXPORT const char* auvlab_plugin_abi_tag() {                                     \
    return AUVLAB_ABI_TAG;                                                                       \
  }                                                                                              \
  AUVLAB_PLUGIN_EXPORT void auvlab_plugin_register(::auvlab::PluginRegistrar* r) {               \
    auvlabRegisterPlugins(*r);                                                                   \
  }                                                                                              \
  static void auvlabRegisterPlugins(::auvlab::PluginRegistrar& registrar)
