#include "auvlab/run/job_agent.h"

#include <spdlog/spdlog.h>

#include <filesystem>

#include "auvlab/env/observation.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/learner_agent.h"
#include "auvlab/run/checkpoint.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/supervisor/supervisor.h"

namespace auvlab {

std::unique_ptr<SupervisedAgent> supervise(std::unique_ptr<Agent> agent, const PluginRegistry& registry,
                                           std::shared_ptr<const SceneAssets> assets) {
  auto escape_planner = registry.makePlanner(assets->scene().supervisor.planner, {}, assets);
  return std::make_unique<SupervisedAgent>(std::move(agent), std::move(escape_planner), std::move(assets));
}

std::unique_ptr<Agent> superviseIfEnabled(std::unique_ptr<Agent> agent, const PluginRegistry& registry,
                                          std::shared_ptr<const SceneAssets> assets) {
  if (!assets->scene().supervisor.enabled) return agent;
  return supervise(std::move(agent), registry, std::move(assets));
}

void warnSupervisorPreconditions(const SceneConfig& scene, const std::vector<std::string>& overrides) {
  const auto locate = [&](const std::string& key) {
    return locateSceneKey(scene.source_file, overrides, key);
  };
  for (const auto& w : checkSupervisorPreconditions(scene, locate))
    spdlog::warn("{}: the supervisor's guarantee does not hold: {}", w.at.str(), w.message);
}

std::unique_ptr<Learner> makeJobLearner(const PluginRegistry& registry, const AgentConfig& config,
                                        const std::shared_ptr<const SceneAssets>& assets) {
  std::unique_ptr<Learner> learner = registry.makeLearner(config, assets);
  learner->applyComputeSettings();
  return learner;
}

void adoptCheckpointAgent(SceneConfig& scene, const std::string& checkpoint, const std::string& agent_given) {
  const std::filesystem::path path = resolveCheckpoint(checkpoint);
  verifyCheckpoint(path);
  const std::string trained_by = checkpointIdentity(path).agent;
  if (trained_by.empty()) return;  // a manifest without its agent: the scene's or --agent's is used
  if (!agent_given.empty() && agent_given != trained_by)
    throw ConfigError(SourceLocation{(path / "manifest.json").string(), 0, 0},
                      "this checkpoint was trained by agent '" + trained_by + "'; --agent " + agent_given +
                          " cannot load it (leave out --agent: the checkpoint's agent is used)");
  if (scene.agent.name != trained_by) {
    spdlog::info("agent '{}' (the checkpoint's)", trained_by);
    scene.agent.name = trained_by;  // its parameters (a file's, --set agent.params.X) stay: checked for it
  }
}

namespace {
/// A checkpoint acts only on the observation it was trained on: the same features in the same order.
void checkObservationFeatures(const std::filesystem::path& checkpoint, const SceneConfig& scene) {
  const std::vector<std::string> trained = checkpointIdentity(checkpoint).observation_features;
  const std::vector<std::string> here = presetLayout(scene.observation.preset).names();
  if (trained.empty() || trained == here) return;
  throw ConfigError(SourceLocation{(checkpoint / "manifest.json").string(), 0, 0},
                    "this checkpoint was trained on a " + std::to_string(trained.size()) +
                        "-feature observation; scene '" + scene.name + "' has the " +
                        std::to_string(here.size()) + "-feature preset " +
                        std::to_string(scene.observation.preset) +
                        " (evaluate it on a scene of the preset it was trained on)");
}
}  // namespace

std::unique_ptr<Agent> makeJobAgent(const PluginRegistry& registry, const AgentConfig& config,
                                    const std::shared_ptr<const SceneAssets>& assets,
                                    const std::string& checkpoint) {
  if (checkpoint.empty() && !registry.isLearner(config.name))
    return superviseIfEnabled(registry.makeAgent(config, assets), registry, assets);
  if (checkpoint.empty())
    spdlog::warn("agent '{}' is a learner and no --checkpoint is given: it acts with untrained networks",
                 config.name);
  std::unique_ptr<Learner> learner = makeJobLearner(registry, config, assets);
  if (!checkpoint.empty()) {
    const std::filesystem::path path = resolveCheckpoint(checkpoint);
    verifyCheckpoint(path);  // before any learner state changes
    checkObservationFeatures(path, assets->scene());
    try {
      learner->load((path / "learner").string());
    } catch (const ConfigError&) {
      throw;
    } catch (const std::exception& e) {  // another learner's files, or this one's with other sizes
      throw ConfigError(
          SourceLocation{path.string(), 0, 0},
          "cannot load this checkpoint into agent '" + config.name + "' as configured: " + e.what());
    }
    learner->setTraining(false);
  }
  return superviseIfEnabled(std::make_unique<LearnerAgent>(std::move(learner)), registry, assets);
}

}  // namespace auvlab
