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
#include "auvlab/run/episode_runner.h"
#include "auvlab/run/trainer.h"
#include "auvlab/scene/scene_loader.h"
#include "dhea_mecd_learner.h"
#include "dnnl_gemm.h"

using namespace auvlab;

namespace {
/// The parameters of the variant AUVLAB_BENCH_VARIANT names: `paper` measures dhea_mecd_paper
/// (stored-state GRUs, Q over the whole c, ...), anything else the tuned dhea_mecd.
std::vector<ParamDecl> variantParams() {
  const char* variant = std::getenv("AUVLAB_BENCH_VARIANT");
  const bool paper = variant && std::string(variant) == "paper";
  return dhea::declaredParams(paper ? "dhea_mecd_paper" : "dhea_mecd");
}

std::unique_ptr<dhea::DheaMecdLearner> makeLearner(int preset, int threads, std::vector<double>* obs) {
  const ObservationLayout layout = presetLayout(preset);
  std::vector<ParamValue> values = {{"threads", std::to_string(threads), {}}, {"warmup_steps", "64", {}}};
  if (const char* extra = std::getenv("AUVLAB_BENCH_PARAMS")) {
    std::stringstream list(extra);
    for (std::string kv; std::getline(list, kv, ',');)
      if (const auto eq = kv.find('='); eq != std::string::npos)
        values.push_back({kv.substr(0, eq), kv.substr(eq + 1), {}});
  }
  auto learner = std::make_unique<dhea::DheaMecdLearner>(layout, ParamSet(variantParams(), values, "bench"));
  learner->applyComputeSettings();  // as a job does
  Rng rng(1);
  obs->assign(static_cast<std::size_t>(layout.dim()), 0.0);
  std::vector<double> next(obs->size());
  for (int i = 0; i < 2000; ++i) {
    for (auto& v : *obs) v = rng.uniform();
    for (auto& v : next) v = rng.uniform();
    Transition t;
    t.observation = obs;
    t.next_observation = &next;
    t.action.d = static_cast<int>(rng.below(static_cast<std::uint64_t>(learner->maneuvers())));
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
  const std::uint64_t flops_before = learning::gemmFlops();
  for (auto _ : state) benchmark::DoNotOptimize(learner->update());
  // The update's matrix products (forward and backward): their size per update, and the rate they run
  // at inside the whole update, against BM_Gemm's rate for the same shapes alone.
  const auto flops = static_cast<double>(learning::gemmFlops() - flops_before);
  state.counters["GEMM_MFLOP/update"] = 1e-6 * flops / static_cast<double>(state.iterations());
  state.counters["GEMM_GFLOP/s"] = benchmark::Counter(1e-9 * flops, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainingUpdate)
    ->ComputeStatistics("min", minimum)
    ->Args({9, 1})
    ->Args({9, 2})
    ->Args({18, 1})
    ->Args({18, 2})
    ->Args({27, 1})
    ->Args({27, 2})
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

// One matrix product Y = X W^T of the update's shapes (rows x in x out), in LibTorch (at::linear: the BLAS
// it links, OpenBLAS here, kernels per OPENBLAS_CORETYPE) and in oneDNN (learning::linear, the networks'
// path). Arg 0 = shape, Arg 1 = 0 LibTorch / 1 oneDNN; the counter is GFLOP/s.
void BM_Gemm(benchmark::State& state) {
  static const int64_t shapes[][3] = {{64, 64, 960}, {256, 48, 144}, {256, 96, 96},
                                      {64, 64, 64},  {64, 192, 128}, {1600, 64, 64}};
  const auto& shape = shapes[state.range(0)];
  torch::set_num_threads(1);
  const torch::Tensor x = torch::randn({shape[0], shape[1]}), w = torch::randn({shape[2], shape[1]});
  c10::InferenceMode guard;
  const bool dnnl = state.range(1) == 1;
  for (auto _ : state) benchmark::DoNotOptimize(dnnl ? learning::linear(x, w) : at::linear(x, w));
  state.SetLabel(std::to_string(shape[0]) + "x" + std::to_string(shape[1]) + "x" + std::to_string(shape[2]) +
                 (dnnl ? " oneDNN" : " LibTorch"));
  state.counters["GFLOP/s"] = benchmark::Counter(
      2e-9 * static_cast<double>(shape[0] * shape[1] * shape[2]) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Gemm)
    ->ComputeStatistics("min", minimum)
    ->ArgsProduct({{0, 1, 2, 3, 4, 5}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

// The encoder alone at batch 64 (preset 18): Arg 0 = forward in inference mode (the target pass's
// part), 1 = forward and backward in training mode (the online pass's part).
void BM_EncoderPass(benchmark::State& state) {
  torch::manual_seed(1);
  torch::set_num_threads(1);
  dhea::NetworkConfig config;
  config.group_sizes = {5, 4, 5, 4};
  dhea::DheaEncoder encoder(config);
  const torch::Tensor s = torch::randn({64, config.observationDim()});
  const bool train = state.range(0) == 1;
  const auto pass = [&] {
    if (!train) {
      c10::InferenceMode guard;
      return encoder(s);
    }
    torch::Tensor z = encoder(s);
    z.sum().backward();
    return z;
  };
  encoder->train(train);
  for (int i = 0; i < 3; ++i) pass();
  for (auto _ : state) benchmark::DoNotOptimize(pass());
}
BENCHMARK(BM_EncoderPass)->ComputeStatistics("min", minimum)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Training throughput on the default scene: environment steps per second, each followed by one update
// (train_every 1, gradient_steps 1: the defaults), as `auvlab train` runs them (auvlab::trainingStep), from a
// replay filled past warmup_steps. The variant's default parameters (AUVLAB_BENCH_VARIANT); Arg = threads.
void BM_TrainingThroughput(benchmark::State& state) {
  static const auto scene_assets =
      SceneAssets::build(loadScene(std::string(AUVLAB_SOURCE_DIR) + "/scenes/default.yaml"));
  TrackingEnv env(scene_assets);
  dhea::DheaMecdLearner learner(
      env.layout(), ParamSet(variantParams(), {{"threads", std::to_string(state.range(0)), {}}}, "bench"));
  learner.applyComputeSettings();
  learner.setTraining(true);
  int episode = 0;
  std::vector<double> scratch;
  long updates = 0;
  const auto step = [&] {
    if (env.done() || episode == 0) {
      const std::uint64_t seed = episodeSeed(1, episode++);
      env.reset(seed);
      learner.beginEpisode(seed);
    }
    return trainingStep(env, learner, scratch);
  };
  while (step() == 0) {
  }  // warm-up: until the replay holds warmup_steps transitions
  for (auto _ : state) updates += step();
  state.counters["env_steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["updates/s"] = benchmark::Counter(static_cast<double>(updates), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainingThroughput)
    ->ComputeStatistics("min", minimum)
    ->Arg(1)
    ->Arg(2)
    ->MinTime(3.0)
    ->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
