// DHEA-MECD speed: greedy action latency (batch 1) and one training update (batch 64) per feature
// preset, on one and two torch threads. Run with OPENBLAS_NUM_THREADS=1 (scripts/bench.sh sets it).
// AUVLAB_BENCH_PARAMS="key=value,key=value" sets learner parameters (e.g. to time an ablation).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <algorithm>
#include <cstdlib>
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

void BM_GreedyAction(benchmark::State& state) {
  std::vector<double> obs;
  auto learner = makeLearner(static_cast<int>(state.range(0)), 1, &obs);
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
}  // namespace

BENCHMARK_MAIN();
