// The list of baselines (aliases, descriptions, parameters, factories).
#include "baselines.h"

namespace auvlab::learning {

const std::vector<BaselineInfo>& baselines() {
  static const std::vector<BaselineInfo> all = {
      {"ppo", "PPO, clipped objective and GAE (Schulman et al. 2017), hybrid categorical-Gaussian policy",
       ppoParams, makePpo},
      {"pdqn", "P-DQN (Xiong et al. 2018): parameter network and Q over all parameters", pdqnParams,
       [](const ObservationLayout& l, const ParamSet& p) { return makePdqn(l, p, false); }},
      {"mpdqn", "MP-DQN (Bester et al. 2019): P-DQN with one Q pass per maneuver", pdqnParams,
       [](const ObservationLayout& l, const ParamSet& p) { return makePdqn(l, p, true); }},
      {"sac", "SAC with learned temperature (Haarnoja et al. 2018), continuous relaxation", sacParams,
       makeSac},
      {"ddpg", "DDPG (Lillicrap et al. 2016), continuous relaxation (Hausknecht and Stone 2016)", ddpgParams,
       makeDdpg},
      {"trpo", "TRPO (Schulman et al. 2015): conjugate gradient and line search, hybrid policy", trpoParams,
       makeTrpo},
      {"ac", "advantage actor-critic (A2C, Mnih et al. 2016), hybrid policy", a2cParams, makeA2c},
      {"dqn", "double DQN (van Hasselt et al. 2016) over 13 discretized hybrid actions", dqnParams, makeDqn},
  };
  return all;
}

}  // namespace auvlab::learning
