#pragma once
// What every LibTorch learner shares (the baselines and DHEA-MECD): the training flag, step and update
// counters, the epsilon schedule, per-episode statistics with fixed keys, tensor conversion, and
// checkpoints (named modules, optimizers, torch's generator, the exploration generator, counters and
// parameters, plus whatever the learner adds through saveExtra/loadExtra). A learner declares its state
// once in its constructor (addModule, addOptimizer, addCounter) and save/load follow from it.
//
// Thread safety: one instance per thread; build instances from one thread (buildSeeded). Building a
// learner changes no process-wide state; applyComputeSettings() sets torch's thread count from
// `threads` when the job that runs the learner calls it.

#include <torch/torch.h>

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "auvlab/common/rng.h"
#include "auvlab/env/observation.h"
#include "auvlab/plugin_api/learner.h"
#include "auvlab/plugin_api/params.h"
#include "auvlab/plugin_api/typed_params.h"
#include "flat_adam.h"
#include "update_schedule.h"

namespace auvlab::learning {

/// Parameters every LibTorch baseline declares with the same meaning; the defaults are per learner.
struct CommonParams {
  double lr = 1e-3;
  double gamma = 0.95;
  long hidden = 128;
  double grad_clip = 1.0;
  long threads = 1;
  long seed = 1;
};
template <class V>
void describe(V& v, CommonParams& p) {
  v.field("lr", p.lr, {.min = 1e-7, .max = 1.0, .doc = "Adam learning rate"});
  v.field("gamma", p.gamma, {.min = 0.0, .max = 0.9999, .doc = "discount factor"});
  v.field("hidden", p.hidden,
          {.min = 4, .max = 4096, .doc = "width of the two hidden layers of every network"});
  v.field("grad_clip", p.grad_clip, {.min = 0.0, .max = 1000.0, .doc = "gradient-norm clipping (0: off)"});
  v.field("threads", p.threads, {.min = 1, .max = 64, .doc = "torch CPU threads"});
  v.field("seed", p.seed,
          {.min = 0, .max = 2000000000, .doc = "network initialization and exploration seed"});
}

/// The epsilon-greedy schedule of the value-based learners (the paper's Table 1 schedule).
struct EpsilonSchedule {
  double start = 1.0;
  double decay = 0.0002;
  double min = 0.05;
  /// eps_min + (eps_0 - eps_min) exp(-decay t), t = environment steps.
  double at(long steps) const;
};
template <class V>
void describe(V& v, EpsilonSchedule& p) {
  v.field("epsilon_start", p.start, {.min = 0.0, .max = 1.0, .doc = "epsilon_0"});
  v.field("epsilon_decay", p.decay, {.min = 0.0, .max = 1.0, .doc = "per environment step"});
  v.field("epsilon_min", p.min, {.min = 0.0, .max = 1.0, .doc = "floor of epsilon"});
}

/// Replay parameters of the off-policy learners (uniform replay unless per_alpha > 0).
struct ReplayParams {
  long buffer_size = 200000;
  long batch_size = 64;
  long n_step = 3;
  double per_alpha = 0.0;
  double tau = 0.005;
  UpdateSchedule schedule{1000};
};
template <class V>
void describe(V& v, ReplayParams& p) {
  v.field("buffer_size", p.buffer_size, {.min = 100, .max = 10000000, .doc = "replay capacity"});
  v.field("batch_size", p.batch_size, {.min = 1, .max = 4096, .doc = "minibatch size"});
  v.field("n_step", p.n_step,
          {.min = 1, .max = 100, .doc = "n of the n-step TD target (learners/common/n_step.h)"});
  v.field("per_alpha", p.per_alpha,
          {.min = 0.0, .max = 1.0, .doc = "prioritization exponent (0: uniform replay)"});
  v.field("tau", p.tau, {.min = 0.0, .max = 1.0, .doc = "soft target update rate"});
  describe(v, p.schedule);
}

/// torch's intra-op threads and OpenBLAS's threads, both `n`. OpenBLAS reads OPENBLAS_NUM_THREADS
/// when it loads and splits each GEMM over that many threads, and the split changes the rounding, so
/// a seeded run would give different results on differently configured machines: the learner pins it.
/// Process-wide.
void setComputeThreads(int n);
/// An MLP: Linear-activation pairs for each hidden width, then a Linear to `out`.
torch::nn::Sequential mlp(int64_t in, const std::vector<int64_t>& hidden, int64_t out);

/// this <- (1 - tau) this + tau other, for every parameter of two modules of the same structure.
void softUpdate(torch::nn::Module& target, const torch::nn::Module& online, double tau);
void hardUpdate(torch::nn::Module& target, const torch::nn::Module& online);

using NamedModules = std::vector<std::pair<std::string, torch::nn::Module*>>;
/// Several modules in one archive under their names (a checkpoint's networks.pt), and back.
void saveNetworks(const std::string& file, const NamedModules& modules);
/// Loads every module's state from `file` after checking every tensor's shape: on a mismatch nothing
/// changes and a ConfigError names the file, the first tensor and `params_hint` (what differs).
void loadNetworks(const std::string& file, const NamedModules& modules, const std::string& params_hint = "");
/// A learner's torch generator (dropout, sampling) to and from a file.
void saveTorchGenerator(const at::Generator& generator, const std::string& file);
void loadTorchGenerator(at::Generator& generator, const std::string& file);

/// Seeds torch's default CPU generator with `seed`, so the LibTorch modules built next initialize from
/// it (LibTorch's initializers take no generator). continuation() is then a copy of that stream as a
/// generator of the learner's own, for dropout and sampling: a learner built later reseeds
/// the default generator but cannot move this one. The default generator is left as seeded (no
/// learner draws from it after construction; torch_learner.cpp says why it is not restored).
class SeededInit {
 public:
  explicit SeededInit(std::uint64_t seed);
  at::Generator continuation();

 private:
  at::Generator default_;
};
/// Throws (naming the parameter) when any parameter of the modules is NaN or infinite: a checkpoint
/// is never written from a diverged learner.
void ensureFinite(const std::string& owner, const NamedModules& modules);
/// `n` rows of `cols` floats as an [n, cols] tensor (a copy).
torch::Tensor rows(const std::vector<float>& data, int64_t n, int64_t cols);
/// c with every entry but maneuver d's parameter zeroed, per row (hold keeps none): what a
/// multi-pass Q (MP-DQN, DHEA-MECD's param_masking) feeds pass d. c: [B, |c|], d: [B].
torch::Tensor maskParameters(const torch::Tensor& c, const torch::Tensor& d);
/// Inverting gradients (Hausknecht and Stone 2016) for an output p bounded to [-1, 1]: the gradient of
/// a maximized objective, dJ/dp, scaled by the room left towards the bound it pushes to, so p
/// approaches +-1 but never passes it and never saturates the way tanh does. Returns the gradient of
/// the loss (-J) to pass to p.backward().
torch::Tensor invertedGradient(const torch::Tensor& dobjective_dp, const torch::Tensor& p);
/// The gradient in q of a weighted TD loss mean(w td^2), td = y - q (w and td [B], float32), written out:
/// -((1/B) w) (2 td), the products autograd's backward of those ops forms, in its order, so the same
/// floats as backpropagating the recorded loss.
torch::Tensor tdLossGradient(const torch::Tensor& td, const torch::Tensor& w);
/// Gradient-norm clipping of a module's parameters (max_norm 0: off).
void clipGradients(torch::nn::Module& module, double max_norm);

class TorchLearner : public Learner {
 public:
  /// `given`: the checked parameter values (kept for the checkpoint); `seed`: of the exploration and
  /// torch streams; `threads`: torch's and OpenBLAS's (applyComputeSettings); `stat_keys`: the means
  /// episodeStats() reports.
  TorchLearner(std::string name, const ObservationLayout& layout, const ParamSet& given, long seed,
               long threads, std::vector<std::string> stat_keys);

  std::string name() const override { return name_; }
  /// torch's and OpenBLAS's threads set to `threads` (process-wide; the job calls it).
  void applyComputeSettings() const override;
  /// Hands the learner its torch generator, continued from initialization (buildSeeded()).
  void adoptGenerator(at::Generator generator) { generator_ = std::move(generator); }
  void beginEpisode(std::uint64_t seed) override;
  void setTraining(bool training) override { training_ = training; }
  LearnerStats episodeStats() override;
  void save(const std::string& directory) const override;
  void load(const std::string& directory) override;

  long environmentSteps() const { return env_steps_; }
  long updates() const { return updates_; }

 protected:
  void addModule(const std::string& name, torch::nn::Module& module) { modules_.emplace_back(name, &module); }
  /// An optimizer's state, checkpointed as `name`.pt.
  void addOptimizer(const std::string& name, torch::optim::Optimizer& opt);
  void addOptimizer(const std::string& name, FlatAdam& opt);
  /// A counter of the learner's own, checkpointed in learner.json under `key` (0 when a checkpoint
  /// predates it).
  void addCounter(const std::string& key, long& counter) { counters_.emplace_back(key, &counter); }
  /// The exploration stream drawn from stream `stream` of the seed instead of `name/explore`.
  void reseedExploration(const std::string& stream);
  /// An online network and its target: the target starts as a copy; both are checkpointed.
  void addWithTarget(const std::string& name, torch::nn::Module& online, torch::nn::Module& target) {
    hardUpdate(target, online);
    addModule(name, online);
    addModule(name + "_target", target);
  }
  /// Extra state (replay, rollouts): written to and read from the checkpoint directory.
  virtual void saveExtra(const std::string& /*directory*/) const {}
  virtual void loadExtra(const std::string& /*directory*/) {}
  /// Called by load() once the modules' parameters are read (Module::load() replaces their storage).
  virtual void networksLoaded() {}

  /// Adds to this episode's mean of `key` (one of the declared stat keys).
  void addStat(const std::string& key, double value);
  /// One observation as a [1, dim] tensor; many as [n, dim].
  torch::Tensor observationTensor(std::span<const double> obs) const;
  /// Throws when a loss is not finite (training stops; the last checkpoint stays good).
  void checkFinite(const std::string& what, double value) const;
  /// A loss of this update: checked to be finite, then added to the episode's mean.
  void recordLoss(const std::string& key, double value) {
    checkFinite(key, value);
    addStat(key, value);
  }

  const std::string name_;
  const int obs_dim_;
  const long seed_, threads_;
  Rng rng_;                  // exploration
  at::Generator generator_;  // torch's stream of this learner (sampling)
  bool training_ = true;
  long env_steps_ = 0, updates_ = 0;

 private:
  /// A file of the checkpoint that one piece of state writes and reads.
  struct StateFile {
    std::string file;
    std::function<void(const std::string&)> save, load;
  };
  std::map<std::string, std::string> param_values_;  // as given and defaulted, for the checkpoint
  NamedModules modules_;
  std::vector<StateFile> optimizers_;
  std::vector<std::pair<std::string, long*>> counters_;
  std::vector<std::string> stat_keys_;
  std::map<std::string, std::pair<double, long>> stats_;
};

/// `make()` (a factory of a TorchLearner) built under SeededInit(seed), the learner handed the stream's
/// continuation as its generator.
template <class Make>
auto buildSeeded(std::uint64_t seed, Make&& make) {
  SeededInit init(seed);
  auto learner = make();
  learner->adoptGenerator(init.continuation());
  return learner;
}

}  // namespace auvlab::learning
