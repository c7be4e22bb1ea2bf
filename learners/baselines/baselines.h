#pragma once
// The baseline learners of the paper's evaluation (Sec. 7), each a factory and its declared
// parameters, listed once in kBaselines; plugin.cpp registers them as the plugin library `baselines`
// under their aliases.
// docs/baselines.md says how each produces the hybrid action (d, c).

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "auvlab/env/observation.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/params.h"
#include "torch_learner.h"

namespace auvlab::learning {

std::vector<ParamDecl> dqnParams();
std::vector<ParamDecl> pdqnParams();
std::vector<ParamDecl> ddpgParams();
std::vector<ParamDecl> sacParams();
std::vector<ParamDecl> ppoParams();
std::vector<ParamDecl> a2cParams();
std::vector<ParamDecl> trpoParams();

// Each factory builds the learner named `alias` (its name in checkpoints and in its seeded streams).
std::unique_ptr<TorchLearner> makeDqn(std::string alias, const ObservationLayout& layout,
                                      const ParamSet& params);
std::unique_ptr<TorchLearner> makePdqn(std::string alias, const ObservationLayout& layout,
                                       const ParamSet& params);
std::unique_ptr<TorchLearner> makeMpdqn(std::string alias, const ObservationLayout& layout,
                                        const ParamSet& params);
std::unique_ptr<TorchLearner> makeDdpg(std::string alias, const ObservationLayout& layout,
                                       const ParamSet& params);
std::unique_ptr<TorchLearner> makeSac(std::string alias, const ObservationLayout& layout,
                                      const ParamSet& params);
std::unique_ptr<TorchLearner> makePpo(std::string alias, const ObservationLayout& layout,
                                      const ParamSet& params);
std::unique_ptr<TorchLearner> makeA2c(std::string alias, const ObservationLayout& layout,
                                      const ParamSet& params);
std::unique_ptr<TorchLearner> makeTrpo(std::string alias, const ObservationLayout& layout,
                                       const ParamSet& params);

struct BaselineInfo {
  const char* alias;
  const char* description;
  std::vector<ParamDecl> (*params)();
  std::unique_ptr<TorchLearner> (*learner)(std::string alias, const ObservationLayout&, const ParamSet&);

  /// The learner, named by this entry's alias.
  std::unique_ptr<TorchLearner> make(const ObservationLayout& layout, const ParamSet& given) const {
    return learner(alias, layout, given);
  }
};
/// Every baseline, in the order `auvlab plugins` lists them: the one list of their aliases, which
/// plugin.cpp declares and registers (AUVLAB_PLUGIN_LIBRARY).
inline constexpr BaselineInfo kBaselines[] = {
    {"ppo", "PPO, clipped objective and GAE (Schulman et al. 2017), hybrid categorical-Gaussian policy",
     ppoParams, makePpo},
    {"pdqn", "P-DQN (Xiong et al. 2018): parameter network and Q over all parameters", pdqnParams, makePdqn},
    {"mpdqn", "MP-DQN (Bester et al. 2019): P-DQN with one Q pass per maneuver", pdqnParams, makeMpdqn},
    {"sac", "SAC with learned temperature (Haarnoja et al. 2018), continuous relaxation", sacParams, makeSac},
    {"ddpg", "DDPG (Lillicrap et al. 2016), continuous relaxation (Hausknecht and Stone 2016)", ddpgParams,
     makeDdpg},
    {"trpo", "TRPO (Schulman et al. 2015): conjugate gradient and line search, hybrid policy", trpoParams,
     makeTrpo},
    {"ac", "advantage actor-critic (A2C, Mnih et al. 2016), hybrid policy", a2cParams, makeA2c},
    {"dqn", "double DQN (van Hasselt et al. 2016) over 13 discretized hybrid actions", dqnParams, makeDqn},
};
inline std::span<const BaselineInfo> baselines() {
  return kBaselines;
}

}  // namespace auvlab::learning
