#include "auvlab/run/job_agent.h"

#include <filesystem>

#include "auvlab/execution/supervisor.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/run/checkpoint.h"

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

std::unique_ptr<Learner> makeJobLearner(const PluginRegistry& registry, const AgentConfig& config,
                                        const std::shared_ptr<const SceneAssets>& assets) {
  std::unique_ptr<Learner> learner = registry.makeLearner(config, assets);
  learner->applyComputeSettings();
  return learner;
}

std::unique_ptr<Agent> makeJobAgent(const PluginRegistry& registry, const AgentConfig& config,
                                    const std::shared_ptr<const SceneAssets>& assets,
                                    const std::string& checkpoint) {
  if (checkpoint.empty() && !registry.isLearner(config.name))
    return superviseIfEnabled(registry.makeAgent(config, assets), registry, assets);
  std::unique_ptr<Learner> learner = makeJobLearner(registry, config, assets);
  if (!checkpoint.empty()) {
    const std::filesystem::path path = resolveCheckpoint(checkpoint);
    verifyCheckpoint(path);  // before any learner state changes
    learner->load((path / "learner").string());
    learner->setTraining(false);
  }
  return superviseIfEnabled(std::move(learner), registry, assets);
}

}  // namespace auvlab
