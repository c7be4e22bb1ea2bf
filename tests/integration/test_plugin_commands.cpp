// The plugin system through the command line: `auvlab plugins --json` and a bad plugin's exit code,
// and a scene's agent parameters checked by `auvlab validate` with their locations.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "test_support.h"

using namespace auvlab::test;

namespace {
const std::string kTestPlugins = AUVLAB_TEST_PLUGIN_DIR;
}  // namespace

TEST(PluginCommands, CommandLineListsPluginsAsJsonAndRejectsBadOnesWithExitTwo) {
  auto [code, out] = runAuvlab("plugins --json");
  ASSERT_EQ(code, 0) << out;
  const auto j = nlohmann::json::parse(out);
  std::set<std::string> aliases;
  for (const auto& p : j["plugins"]) {
    aliases.insert(p["alias"]);
    for (const char* key : {"alias", "kind", "library", "version", "params"})
      EXPECT_TRUE(p.contains(key)) << key;
  }
  for (const char* a :
       {"greedy", "random", "fcl", "rrtconnect", "rrtstar", "prmstar", "bitstar", "informed_rrtstar"})
    EXPECT_TRUE(aliases.count(a)) << a;
  std::tie(code, out) = runAuvlab("--plugin " + kTestPlugins + "/libauvlab_plugin_bad_abi.so plugins");
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("was built against another auvlab: its ABI tag is 'auvlab 0.0.9"), std::string::npos)
      << out;
}

TEST(PluginCommands, SceneAgentParametersComeFromTheFileWithLocations) {
  const auto dir = tempDir("agent-params");
  const std::string scene =
      writeFile(dir / "s.yaml", "include: " + sourcePath("scenes/small_open.yaml") +
                                    "\nagent:\n  name: rrtconnect\n  params: {margin_m: 99}\n");
  auto [code, out] = runAuvlab("validate " + scene);
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find(scene + ":4:22: parameter 'margin_m'"), std::string::npos) << out;
  std::tie(code, out) = runAuvlab("validate " + scene + " --set agent.params.margin_m=2");
  EXPECT_EQ(code, 0) << out;
  std::tie(code, out) = runAuvlab("validate " + scene + " --set agent.params.bogus=2");
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("unknown parameter 'bogus'"), std::string::npos) << out;
}
