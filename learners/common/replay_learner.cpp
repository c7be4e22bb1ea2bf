#include "replay_learner.h"

namespace auvlab::learning {

ReplayLearner::ReplayLearner(const std::string& name, const ObservationLayout& layout, const ParamSet& given,
                             const CommonParams& common, const ReplayParams& replay,
                             std::vector<std::string> stat_keys, int stored_params)
    : ReplayLearner(name, layout, given, common.seed, common.threads, common.gamma, replay,
                    std::move(stat_keys), {stored_params, 0, name + "/replay"}) {}

ReplayLearner::ReplayLearner(std::string name, const ObservationLayout& layout, const ParamSet& given,
                             long seed, long threads, double gamma, const ReplayParams& replay,
                             std::vector<std::string> stat_keys, const ReplayStorage& storage)
    : TorchLearner(std::move(name), layout, given, seed, threads, std::move(stat_keys)),
      stored_params_(storage.stored_params),
      replay_params_(replay) {
  replay_ = std::make_unique<PrioritizedReplay>(
      static_cast<std::size_t>(replay.buffer_size), layout.dim(), storage.stored_params, replay.per_alpha,
      Rng::derive(static_cast<std::uint64_t>(seed), storage.stream), storage.state_dim);
  n_step_ = std::make_unique<NStepAccumulator>(static_cast<int>(replay.n_step), gamma);
}

void ReplayLearner::observe(const Transition& t) {
  if (!training_) return;
  // h_{t-1} rides with the stored action through the accumulator; the state at s_{t+n} is the
  // learner's current one (a replay without recurrent state reads neither pointer).
  std::vector<double> stored = storedAction(t.action);
  const std::vector<float> before = stateBefore(), now = stateNow();
  stored.insert(stored.end(), before.begin(), before.end());
  n_step_->push(t, std::move(stored),
                [&](const std::vector<double>& s, const HybridAction& a, const std::vector<double>& kept,
                    double ret, const std::vector<double>& s_n, double discount, bool overridden) {
                  const std::vector<float> h(kept.begin() + stored_params_, kept.end());
                  replay_->add(s, a.d, kept.data(), ret, s_n, discount, h.data(), now.data(), overridden);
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

TensorBatch ReplayLearner::sample(double beta) {
  const int64_t B = replay_params_.batch_size;
  ReplayBatch b = replay_->sample(static_cast<std::size_t>(B), beta);
  TensorBatch t;
  t.s = rows(b.obs, B, obs_dim_);
  t.s2 = rows(b.next_obs, B, obs_dim_);
  t.a = rows(b.action_params, B, stored_params_);
  t.r = rows(b.reward, B, 1).squeeze(1);
  t.discount = rows(b.discount, B, 1).squeeze(1);
  t.weights = rows(b.weights, B, 1).squeeze(1);
  t.d = torch::from_blob(const_cast<int64_t*>(b.discrete.data()), {B}, torch::kInt64).clone();
  t.indices = b.indices;
  t.h = std::move(b.state);
  t.h2 = std::move(b.next_state);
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
