// DHEA-MECD speed: greedy action latency (batch 1) and one training update (batch 64) per feature
// preset, on one and two torch threads. Run with OPENBLAS_NUM_THREADS=1 (scripts/bench.sh sets it).
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include "auvlab/env/observation.h"
#include "auvlab/scene/scene_loader.h"
#include "dhea_mecd_learner.h"

using namespace auvlab;

namespace {
std::unique_ptr<dhea::DheaMecdLearner> makeLearner(int preset, int threads, std::vector<double>* obs) {
  const ObservationLayout layout = presetLayout(preset);
  std::vector<ParamValue> values = {{"threads", std::to_string(threads), {}}, {"warmup_steps", "64", {}}};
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
BENCHMARK(BM_GreedyAction)->Arg(9)->Arg(18)->Arg(27)->Arg(36)->Unit(benchmark::kMillisecond);

void BM_TrainingUpdate(benchmark::State& state) {
  std::vector<double> obs;
  auto learner = makeLearner(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), &obs);
  for (auto _ : state) benchmark::DoNotOptimize(learner->update());
}
BENCHMARK(BM_TrainingUpdate)
    ->Args({9, 1})
    ->Args({18, 1})
    ->Args({27, 1})
    ->Args({36, 1})
    ->Args({36, 2})
    ->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
