// DHEA-MECD speed: greedy action latency (batch 1) and one training update (batch 64) per feature
// preset, on one and two torch threads. Run with OPENBLAS_NUM_THREADS=1 (scripts/bench.sh sets it).
// AUVLAB_BENCH_PARAMS="key=value,key=value" sets learner parameters (e.g. to time an ablation).
#include <benchmark/benchmark.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <sstream>

#include "auvlab/env/observation.h"
#include "auvlab/scene/scene_loader.h"
#include "dhea_mecd_learner.h"

using namespace auvlab;

namespace {
std::unique_ptr<dhea::DheaMecdLearner> makeLearner(int preset, int threads, std::vector<double>* obs) {
  const ObservationLayout layout = presetLayout(preset);
  std::vector<ParamValue> values = {{"threads", std::to_string(threads), {}}, {"warmup_steps", "64", {}}};
  if (const char* extra = std::getenv("AUVLAB_BENCH_PARAMS")) {
    std::stringstream list(extra);
    for (std::string kv; std::getline(list, kv, ',');)
      if (const auto eq = kv.find('='); eq != std::string::npos)
        values.push_back({kv.substr(0, eq), kv.substr(eq + 1), {}});
  }
  auto learner =
      std::make_unique<dhea::DheaMecdLearner>(layout, ParamSet(dhea::declaredParams(), values, "bench"));
  Rng rng(1);
  obs->assign(static_cast<std::size_t>(layout.dim()), 0.0);
  std::vector<double> next(obs->size());
  for (int i = 0; i < 2000; ++i) {
    for (auto& v : *obs) v = rng.uniform();
    for (auto& v : next) v = rng.uniform();
    Transition t;
    t.observation = obs;
    t.next_observation = &next;
    t.action.d = static_cast<int>(rng.below(kManeuvers));
    t.reward = rng.normal();
    learner->observe(t);
  }
  return learner;
}

/// With AUVLAB_BENCH_TRACE=PREFIX, records 20 calls of `step` (after 5 warm-up calls) as a Chrome
/// trace PREFIX-<what>.json (chrome://tracing; per-op times, see docs/dhea-mecd.md).
void traced(const std::string& what, const std::function<void()>& step) {
  const char* prefix = std::getenv("AUVLAB_BENCH_TRACE");
  if (!prefix) return;
  for (int i = 0; i < 5; ++i) step();
  torch::autograd::profiler::RecordProfile trace(std::string(prefix) + "-" + what + ".json");
  for (int i = 0; i < 20; ++i) step();
}

void BM_GreedyAction(benchmark::State& state) {
  std::vector<double> obs;
  auto learner = makeLearner(static_cast<int>(state.range(0)), 1, &obs);
  traced("action", [&] { learner->greedy(obs); });
  for (auto _ : state) benchmark::DoNotOptimize(learner->greedy(obs));
}
// The machine's timings swing by tens of percent between runs (shared host): run with
// --benchmark_repetitions=N and read the "min" rows, the run least disturbed by neighbours.
double minimum(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

BENCHMARK(BM_GreedyAction)
    ->ComputeStatistics("min", minimum)
    ->Arg(9)
    ->Arg(18)
    ->Arg(27)
    ->Arg(36)
    ->Unit(benchmark::kMillisecond);

void BM_TrainingUpdate(benchmark::State& state) {
  std::vector<double> obs;
  auto learner = makeLearner(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), &obs);
  traced("update", [&] { learner->update(); });
  for (auto _ : state) benchmark::DoNotOptimize(learner->update());
}
BENCHMARK(BM_TrainingUpdate)
    ->ComputeStatistics("min", minimum)
    ->Args({9, 1})
    ->Args({18, 1})
    ->Args({18, 2})
    ->Args({27, 1})
    ->Args({36, 1})
    ->Args({36, 2})
    ->Unit(benchmark::kMillisecond);

// The experts' Q_final for every maneuver with parameter masking at batch 64 (the target pass's largest
// part), inference mode.
void BM_MaskedExperts(benchmark::State& state) {
  torch::manual_seed(1);
  torch::set_num_threads(1);
  dhea::NetworkConfig config;
  dhea::Experts experts(config);
  const torch::Tensor z = torch::randn({64, config.z_dim}), c = torch::rand({64, config.action_params});
  c10::InferenceMode guard;
  for (int i = 0; i < 3; ++i) experts->maskedQ(z, c);
  for (auto _ : state) benchmark::DoNotOptimize(experts->maskedQ(z, c));
}
BENCHMARK(BM_MaskedExperts)->ComputeStatistics("min", minimum)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
