// The learner plugin kind, against the real LibTorch learner plugins (a suite of its own, so that the
// sanitized plugin-loader suite does not build LibTorch under ASan).
#include <gtest/gtest.h>

#include <filesystem>
#include <tuple>

#include "auvlab/agents/agent.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/world/scene_assets.h"
#include "test_support.h"

using namespace auvlab;
using namespace auvlab::test;

// "Can this be trained?" is a registry question: learners are their own kind, answered from the
// aliases the libraries declare, before any network is built; a learner still acts as an agent.
TEST(Plugins, LearnersAreTheirOwnKindAndStillAgents) {
  PluginRegistry registry;
  for (const char* learner : {"dhea_mecd", "dhea_mecd_paper", "mpdqn", "ppo"})
    EXPECT_TRUE(registry.isLearner(learner));
  for (const char* other : {"greedy", "random", "rrtconnect", "nobody"})
    EXPECT_FALSE(registry.isLearner(other));
  EXPECT_EQ(registry.find("dhea_mecd", PluginKind::Agent), nullptr);
  ASSERT_NE(registry.find("dhea_mecd", PluginKind::Learner), nullptr);
  EXPECT_STREQ(kindName(PluginKind::Learner), "learner");

  auto assets = SceneAssets::build(loadScene(sourcePath("scenes/learning_basic.yaml")));
  AgentConfig config;
  config.name = "mpdqn";
  EXPECT_NE(registry.makeLearner(config, assets), nullptr);
  EXPECT_EQ(registry.makeAgent(config, assets)->name(), "mpdqn");
  config.name = "greedy";
  const std::string refused = configErrorOf([&] { registry.makeLearner(config, assets); });
  EXPECT_NE(refused.find("agent 'greedy' is not a learner (learners: "), std::string::npos) << refused;
  EXPECT_NE(refused.find("dhea_mecd"), std::string::npos) << refused;
}

// Every LibTorch learner (the baselines and DHEA-MECD, one base) checks that a checkpoint holds each
// file it declares before it reads any, so a checkpoint of another learner is refused naming what is
// missing and leaves the learner as it was.
TEST(Plugins, ACheckpointOfAnotherLearnerIsRefusedBeforeAnythingIsRead) {
  PluginRegistry registry;
  auto assets = SceneAssets::build(loadScene(sourcePath("scenes/learning_basic.yaml")));
  const auto make = [&](const char* name) {
    AgentConfig config;
    config.name = name;
    return registry.makeLearner(config, assets);
  };
  const auto dir = tempDir("learner-foreign-checkpoint");
  for (const auto& [from, into, missing] : {std::tuple{"mpdqn", "dhea_mecd", "critic_adam.pt"},
                                            std::tuple{"dhea_mecd", "mpdqn", "q_optimizer.pt"}}) {
    const std::string foreign = (dir / from).string(), before = (dir / "before").string(),
                      after = (dir / "after").string();
    make(from)->save(foreign);
    auto learner = make(into);
    learner->save(before);
    try {
      learner->load(foreign);
      ADD_FAILURE() << into << " loaded a checkpoint of " << from;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("no " + std::string(missing)), std::string::npos) << e.what();
    }
    learner->save(after);
    for (const char* file : {"networks.pt", "learner.json", "torch_rng.pt"})
      EXPECT_EQ(readFile(before + "/" + file), readFile(after + "/" + file)) << into << ": " << file;
    std::filesystem::remove_all(before);
    std::filesystem::remove_all(after);
  }
  std::filesystem::remove_all(dir);
}

// A checkpoint of the same learner built with other parameters that shape its networks (the encoder's
// groups, a width) holds tensors of other shapes; torch would load them as they are. It is refused
// before any state changes, naming the file, the first tensor and the parameters that differ.
TEST(Plugins, ACheckpointOfTheSameLearnerWithOtherShapesIsRefusedNamingTheTensorAndTheParameters) {
  PluginRegistry registry;
  auto assets = SceneAssets::build(loadScene(sourcePath("scenes/tracking_36d.yaml")));
  const auto make = [&](const char* name, std::vector<ParamValue> params) {
    AgentConfig config;
    config.name = name;
    config.params = std::move(params);
    return registry.makeLearner(config, assets);
  };
  const auto dir = tempDir("learner-reshaped-checkpoint");
  struct Case {
    const char* learner;
    ParamValue saved;
    std::string tensor, differs;
  };
  for (const Case& c : {Case{"dhea_mecd",
                             {"space_group", "preset", {}},
                             "encoder.space.input.weight is [64, 12] in the checkpoint, [64, 3] here",
                             "space_group preset there, bearing here"},
                        Case{"mpdqn",
                             {"hidden", "32", {}},
                             "q.0.weight is [32, 40] in the checkpoint, [128, 40] here",
                             "hidden 32 there, 128 here"}}) {
    const std::string saved = (dir / "saved").string(), before = (dir / "before").string(),
                      after = (dir / "after").string();
    make(c.learner, {c.saved})->save(saved);
    auto learner = make(c.learner, {});
    learner->save(before);
    const std::string refused = configErrorOf([&] { learner->load(saved); });
    for (const std::string& part : {saved + "/networks.pt", c.tensor, c.differs})
      EXPECT_NE(refused.find(part), std::string::npos) << c.learner << ": " << refused;
    learner->save(after);
    for (const char* file : {"networks.pt", "learner.json", "torch_rng.pt"})
      EXPECT_EQ(readFile(before + "/" + file), readFile(after + "/" + file)) << c.learner << ": " << file;
    std::filesystem::remove_all(dir);
  }
}
