#pragma once
// The baseline learners of the paper's evaluation (Sec. 7), each a factory and its declared
// parameters; plugin.cpp registers them as the plugin library `baselines` under their aliases.
// docs/baselines.md says how each produces the hybrid action (d, c).

#include <memory>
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

std::unique_ptr<TorchLearner> makeDqn(const ObservationLayout& layout, const ParamSet& params);
std::unique_ptr<TorchLearner> makePdqn(const ObservationLayout& layout, const ParamSet& params,
                                       bool multipass);
std::unique_ptr<TorchLearner> makeDdpg(const ObservationLayout& layout, const ParamSet& params);
std::unique_ptr<TorchLearner> makeSac(const ObservationLayout& layout, const ParamSet& params);
std::unique_ptr<TorchLearner> makePpo(const ObservationLayout& layout, const ParamSet& params);
std::unique_ptr<TorchLearner> makeA2c(const ObservationLayout& layout, const ParamSet& params);
std::unique_ptr<TorchLearner> makeTrpo(const ObservationLayout& layout, const ParamSet& params);

struct BaselineInfo {
  const char* alias;
  const char* description;
  std::vector<ParamDecl> (*params)();
  std::unique_ptr<TorchLearner> (*make)(const ObservationLayout&, const ParamSet&);
};
/// Every baseline, in the order `auvlab plugins` lists them.
const std::vector<BaselineInfo>& baselines();

}  // namespace auvlab::learning
