#include "replay_learner.h"

namespace auvlab::learning {

ReplayLearner::ReplayLearner(std::string name, const ObservationLayout& layout, const ParamSet& given,
                             const CommonParams& common, const ReplayParams& replay,
                             std::vector<std::string> stat_keys, int stored_params)
    : TorchLearner(std::move(name), layout, given, common.seed, common.threads, std::move(stat_keys)),
      stored_params_(stored_params),
      replay_params_(replay) {
  replay_ = std::make_unique<PrioritizedReplay>(
      static_cast<std::size_t>(replay.buffer_size), layout.dim(), stored_params, replay.per_alpha,
      Rng::derive(static_cast<std::uint64_t>(common.seed), name_ + "/replay"));
  n_step_ = std::make_unique<NStepAccumulator>(static_cast<int>(replay.n_step), common.gamma);
}

void ReplayLearner::observe(const Transition& t) {
  if (!training_) return;
  n_step_->push(t, storedAction(t.action),
                [&](const std::vector<double>& s, const HybridAction& a, const std::vector<double>& stored,
                    double ret, const std::vector<double>& s_n, double discount, bool overridden) {
                  replay_->add(s, a.d, stored.data(), ret, s_n, discount, nullptr, nullptr, overridden);
                });
  ++env_steps_;
}

int ReplayLearner::update() {
  const int due = training_ ? replay_params_.schedule.due(env_steps_, static_cast<long>(replay_->size())) : 0;
  for (int k = 0; k < due; ++k) {
    gradientStep();
    ++updates_;
  }
  return due;
}

TensorBatch ReplayLearner::sample() {
  const int64_t B = replay_params_.batch_size;
  const ReplayBatch b = replay_->sample(static_cast<std::size_t>(B), 1.0);
  TensorBatch t;
  t.s = rows(b.obs, B, obs_dim_);
  t.s2 = rows(b.next_obs, B, obs_dim_);
  t.a = rows(b.action_params, B, stored_params_);
  t.r = rows(b.reward, B, 1).squeeze(1);
  t.discount = rows(b.discount, B, 1).squeeze(1);
  t.weights = rows(b.weights, B, 1).squeeze(1);
  t.d = torch::from_blob(const_cast<int64_t*>(b.discrete.data()), {B}, torch::kInt64).clone();
  t.indices = b.indices;
  return t;
}

void ReplayLearner::reprioritize(const TensorBatch& b, const torch::Tensor& td) {
  if (replay_params_.per_alpha <= 0) return;
  const torch::Tensor e = td.detach().abs().contiguous();
  replay_->updatePriorities(b.indices,
                            std::vector<float>(e.data_ptr<float>(), e.data_ptr<float>() + e.numel()));
}

void ReplayLearner::saveExtra(const std::string& dir) const {
  replay_->save(dir + "/replay.bin");
}
void ReplayLearner::loadExtra(const std::string& dir) {
  replay_->load(dir + "/replay.bin");
}

}  // namespace auvlab::learning
