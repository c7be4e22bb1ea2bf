#pragma once
// The agent a job runs (`auvlab run`, `train`, an experiment cell, the Python module): made by the
// registry by alias, loaded from a checkpoint when one is given, and put under the fallback supervisor
// when the scene turns it on. The supervisor is the job's choice, not the agent's: the registry's
// makeAgent never wraps.
//
// Thread safety: as the registry (create from one thread).

#include <memory>
#include <string>
#include <vector>

#include "auvlab/plugin_api/registry.h"
#include "auvlab/scene/scene_types.h"

namespace auvlab {

class SupervisedAgent;

/// `agent` under the supervisor (supervisor/supervisor.h), its escape planner the scene's
/// `supervisor.planner`.
std::unique_ptr<SupervisedAgent> supervise(std::unique_ptr<Agent> agent, const PluginRegistry& registry,
                                           std::shared_ptr<const SceneAssets> assets);

/// `agent` under the supervisor (supervisor/supervisor.h, its escape planner `supervisor.planner`) when
/// the scene sets `supervisor.enabled` (`--supervisor PLANNER` does), else `agent` itself.
std::unique_ptr<Agent> superviseIfEnabled(std::unique_ptr<Agent> agent, const PluginRegistry& registry,
                                          std::shared_ptr<const SceneAssets> assets);

/// Logs each broken precondition of the supervisor's guarantee (checkSupervisorPreconditions) as a
/// warning "FILE:LINE:COL: ...", located in `scene`'s file and `overrides` as the job loaded them.
void warnSupervisorPreconditions(const SceneConfig& scene, const std::vector<std::string>& overrides);

/// The learner `config` names, with the process set up as it computes (Learner::applyComputeSettings):
/// the one place a job makes a learner.
std::unique_ptr<Learner> makeJobLearner(const PluginRegistry& registry, const AgentConfig& config,
                                        const std::shared_ptr<const SceneAssets>& assets);

/// The agent that evaluates `checkpoint` (any form resolveCheckpoint reads): the one its manifest names.
/// `scene`'s agent becomes that one (its parameters, from the file or --set, are kept and checked for it);
/// ConfigError naming the manifest when `agent_given` (--agent) names another agent.
void adoptCheckpointAgent(SceneConfig& scene, const std::string& checkpoint, const std::string& agent_given);

/// The agent `config` names; with `checkpoint` (a checkpoint folder, or a checkpoints/ folder for its
/// latest), the learner it names with that checkpoint verified and loaded before it acts, evaluating
/// greedily; then superviseIfEnabled(). A checkpoint trained on other observation features than the
/// scene's is a ConfigError naming both; a learner without a checkpoint acts untrained, with a warning.
std::unique_ptr<Agent> makeJobAgent(const PluginRegistry& registry, const AgentConfig& config,
                                    const std::shared_ptr<const SceneAssets>& assets,
                                    const std::string& checkpoint = {});

}  // namespace auvlab
