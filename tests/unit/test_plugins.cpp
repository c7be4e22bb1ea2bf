// The plugin system in process: loading, swapping by name, declared parameters, and every failure's
// error (the commands that list and check plugins: tests/integration/test_plugin_commands.cpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/episode_runner.h"
#include "auvlab/scene/scene_loader.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

namespace {
const std::string kTestPlugins = AUVLAB_TEST_PLUGIN_DIR;
}  // namespace

TEST(Plugins, BuiltinsAndOmplPlannersAreListed) {
  PluginRegistry registry;
  registry.loadAll();
  for (const char* alias : {"rrtconnect", "rrtstar", "prmstar", "bitstar", "informed_rrtstar"})
    EXPECT_NE(registry.find(alias, PluginKind::Planner), nullptr) << alias;
  EXPECT_EQ(registry.find("greedy", PluginKind::Agent)->library, "built-in");
  EXPECT_NE(registry.find("fcl", PluginKind::CollisionBackend), nullptr);
}

TEST(Plugins, AParameterDeclaredTwiceIsRefusedAtRegistration) {
  PluginRegistrar registrar("libduplicate.so");
  const std::vector<ParamDecl> twice = {ParamDecl::integer("warmup_steps", 1000, 1, 100000, "first"),
                                        ParamDecl::integer("warmup_steps", 1, 1, 100000, "second")};
  try {
    registrar.addAgent("dup", "0.1", "declares warmup_steps twice", twice,
                       [](const AgentContext&) -> std::unique_ptr<Agent> { return nullptr; });
    FAIL() << "a parameter declared twice was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'warmup_steps' twice"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("libduplicate.so"), std::string::npos) << e.what();
  }
}

namespace {
struct Planned {
  const char* alias;
  int rank;
};
constexpr Planned kPlanned[] = {{"rrt_a", 1}, {"rrt_b", 2}};
constexpr const char* kOne[] = {"solo"};
}  // namespace

TEST(Plugins, TheAliasSectionIsMadeFromTheLibrarysTableWhenItIsCompiled) {
  // AUVLAB_PLUGIN_LIBRARY stores these words in the library's .auvlab_aliases section.
  constexpr auto words = plugin_section::words<plugin_section::size(PluginKind::Planner, kPlanned)>(
      PluginKind::Planner, kPlanned);
  static_assert(words.back() == '\0');
  EXPECT_STREQ(words.data(), "planner:rrt_a planner:rrt_b ");
  constexpr auto one = plugin_section::words<plugin_section::size(PluginKind::CollisionBackend, kOne)>(
      PluginKind::CollisionBackend, kOne);
  EXPECT_STREQ(one.data(), "collision:solo ");
}

TEST(Plugins, ARegistrarRefusesAnAliasItsTableLacksAndOneOfItsTableThatNothingRegisters) {
  const auto make = [](const AgentContext&) -> std::unique_ptr<Agent> { return nullptr; };
  PluginRegistrar registrar("libtable.so", std::vector<std::string>{"agent:a", "agent:b"});
  registrar.addAgent("a", "0.1", "declared", {}, make);
  const std::string undeclared =
      configErrorOf([&] { registrar.addAgent("c", "0.1", "not declared", {}, make); });
  EXPECT_NE(undeclared.find("plugin library 'libtable.so' registers agent:c, which its AUVLAB_PLUGIN_LIBRARY "
                            "aliases do not declare"),
            std::string::npos)
      << undeclared;
  const std::string kind = configErrorOf(
      [&] { registrar.addCollisionBackend("b", "0.1", "declared as an agent", [] { return nullptr; }); });
  EXPECT_NE(kind.find("registers collision:b"), std::string::npos) << kind;
  const std::string missing = configErrorOf([&] { registrar.finish(); });
  EXPECT_NE(missing.find("'libtable.so' declares agent:b"), std::string::npos) << missing;
  registrar.addAgent("b", "0.1", "declared", {}, make);
  EXPECT_NO_THROW(registrar.finish());
  EXPECT_EQ(registrar.entries().size(), 2u);
}

TEST(Plugins, LoadsAnAgentPluginFromAPathAndChecksItsParameters) {
  PluginRegistry registry({kTestPlugins});
  registry.loadLibrary("libauvlab_plugin_test_agent_plugin.so");
  const PluginInfo& info = registry.require("test_hold", PluginKind::Agent);
  EXPECT_EQ(info.version, "0.1");
  ASSERT_EQ(info.params.size(), 1u);
  auto assets = SceneAssets::build(loadScene(sourcePath("scenes/small_open.yaml")));
  AgentConfig config;
  config.name = "test_hold";
  config.params = {{"level", "0.7", {"x.yaml", 3, 5}}};
  EXPECT_NE(registry.makeAgent(config, assets), nullptr);
  config.params = {{"level", "3", {"x.yaml", 3, 5}}};
  EXPECT_NE(configErrorOf([&] { registry.makeAgent(config, assets); }).find("x.yaml:3:5: parameter 'level'"),
            std::string::npos);
  config.params = {{"lvl", "0.1", {"x.yaml", 4, 5}}};
  const std::string unknown = configErrorOf([&] { registry.makeAgent(config, assets); });
  EXPECT_NE(unknown.find("x.yaml:4:5: unknown parameter 'lvl'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("known: level"), std::string::npos) << unknown;
}

TEST(Plugins, EveryFailureNamesWhatWentWrong) {
  PluginRegistry registry({kTestPlugins});
  const std::string abi =
      configErrorOf([&] { registry.loadLibrary(kTestPlugins + "/libauvlab_plugin_bad_abi.so"); });
  EXPECT_NE(abi.find("its ABI tag is 'auvlab 0.0.9; headers 0123456789abcdef"), std::string::npos) << abi;
  EXPECT_NE(abi.find(std::string("this auvlab's is '") + AUVLAB_ABI_TAG + "'"), std::string::npos) << abi;
  const std::string sym =
      configErrorOf([&] { registry.loadLibrary(kTestPlugins + "/libauvlab_plugin_no_symbols.so"); });
  EXPECT_NE(sym.find("lacks the entry symbols"), std::string::npos) << sym;
  const std::string missing = configErrorOf([&] { registry.loadLibrary("libauvlab_plugin_nowhere.so"); });
  EXPECT_NE(missing.find("not found; searched:"), std::string::npos) << missing;
  EXPECT_NE(missing.find(kTestPlugins), std::string::npos) << missing;
  PluginRegistry plain;
  const std::string alias = configErrorOf([&] { plain.require("dreamer", PluginKind::Agent); });
  EXPECT_NE(alias.find("unknown agent 'dreamer'"), std::string::npos) << alias;
  EXPECT_NE(alias.find("greedy"), std::string::npos) << alias;
  EXPECT_NE(alias.find("plugin paths searched"), std::string::npos) << alias;
}

TEST(Plugins, SameSceneRunsWithPlannersAndControllersSwappedByName) {
  PluginRegistry registry;
  auto assets = SceneAssets::build(loadScene(sourcePath("scenes/small_open.yaml")));
  TrackingEnv env(assets);
  std::map<std::string, EpisodeRecord> records;
  for (const char* name : {"greedy", "random", "rrtconnect", "rrtstar"}) {
    AgentConfig config;
    config.name = name;
    auto agent = registry.makeAgent(config, assets);
    ASSERT_NE(agent, nullptr) << name;
    records[name] = runEpisode(env, *agent, 5, 0);
    EXPECT_GT(records[name].steps, 0) << name;
  }
  EXPECT_TRUE(records["rrtconnect"].success);
  EXPECT_TRUE(records["rrtstar"].success);
}

TEST(Plugins, AnAliasLoadsOnlyTheLibraryDeclaringItAndAnUnknownOneLoadsNothing) {
  // The test folder holds a good library and two broken ones (another ABI, no entry symbols).
  PluginRegistry registry({kTestPlugins});
  const std::size_t builtins = registry.all().size();
  const std::string unknown = configErrorOf([&] { registry.require("nope", PluginKind::Agent); });
  EXPECT_NE(unknown.find("unknown agent 'nope'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("test_hold"), std::string::npos) << "declared aliases are listed: " << unknown;
  EXPECT_EQ(unknown.find("refused"), std::string::npos) << "no library was loaded: " << unknown;
  EXPECT_EQ(registry.all().size(), builtins);

  const PluginInfo& hold = registry.require("test_hold", PluginKind::Agent);
  EXPECT_NE(hold.library.find("libauvlab_plugin_test_agent_plugin.so"), std::string::npos);
  EXPECT_EQ(registry.all().size(), builtins + 1);  // the broken libraries were never opened

  // Listing everything opens every library; the broken ones are skipped, the good one stays.
  registry.loadAll();
  EXPECT_NE(registry.find("test_hold", PluginKind::Agent), nullptr);
  const std::string after = configErrorOf([&] { registry.require("nope", PluginKind::Agent); });
  EXPECT_NE(after.find("plugin libraries refused:"), std::string::npos) << after;
  EXPECT_NE(after.find("libauvlab_plugin_bad_abi.so"), std::string::npos) << after;
}

TEST(Plugins, TwoLibrariesDeclaringOneAliasAreRefusedNamingBothUnlessOneIsChosen) {
  // Two copies of one plugin under two names on the search path: which one ran would depend on the
  // order of the path, so neither is taken silently.
  const auto dir = tempDir("duplicate-alias");
  for (const char* copy : {"libauvlab_plugin_hold_a.so", "libauvlab_plugin_hold_b.so"})
    std::filesystem::copy_file(kTestPlugins + "/libauvlab_plugin_test_agent_plugin.so", dir / copy);
  PluginRegistry registry({dir.string()});
  const std::string refused = configErrorOf([&] { registry.require("test_hold", PluginKind::Agent); });
  EXPECT_NE(refused.find("declared by 2 libraries"), std::string::npos) << refused;
  EXPECT_NE(refused.find("libauvlab_plugin_hold_a.so"), std::string::npos) << refused;
  EXPECT_NE(refused.find("libauvlab_plugin_hold_b.so"), std::string::npos) << refused;
  // --plugin FILE chooses: that library's alias is taken, and loading the other one as well is refused.
  PluginRegistry chosen({dir.string()});
  chosen.loadLibrary((dir / "libauvlab_plugin_hold_b.so").string());
  EXPECT_NE(chosen.require("test_hold", PluginKind::Agent).library.find("hold_b"), std::string::npos);
  const std::string twice =
      configErrorOf([&] { chosen.loadLibrary((dir / "libauvlab_plugin_hold_a.so").string()); });
  EXPECT_NE(twice.find("already registered"), std::string::npos) << twice;
}
