// World and environment throughput: environment steps per preset scene (greedy agent), FCL queries on
// the shipped seabed (tiled as scenes load it, as one BVH, and by height-field cell), and the Bullet step.
#include <benchmark/benchmark.h>

#include <map>

#include "auvlab/agents/agent.h"
#include "auvlab/env/tracking_env.h"
#include "auvlab/plugin_api/planner.h"
#include "auvlab/plugin_api/registry.h"
#include "auvlab/run/job_agent.h"
#include "auvlab/scene/scene_loader.h"
#include "auvlab/world/height_field.h"

using namespace auvlab;

namespace {
std::shared_ptr<const SceneAssets> assets(const std::string& scene) {
  static std::map<std::string, std::shared_ptr<const SceneAssets>> cache;
  auto& a = cache[scene];
  if (!a) a = SceneAssets::build(loadScene(std::string(AUVLAB_SOURCE_DIR) + "/scenes/" + scene + ".yaml"));
  return a;
}

void BM_EnvStepGreedy(benchmark::State& state, const std::string& scene) {
  TrackingEnv env(assets(scene));
  GreedyAgent greedy;
  std::uint64_t episode = 0;
  env.reset(episode);
  for (auto _ : state) {
    if (env.done()) env.reset(++episode);
    benchmark::DoNotOptimize(env.step(greedy.act(env)));
  }
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(BM_EnvStepGreedy, tracking_9d, std::string("tracking_9d"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_EnvStepGreedy, tracking_18d, std::string("tracking_18d"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_EnvStepGreedy, tracking_27d, std::string("tracking_27d"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_EnvStepGreedy, tracking_dense, std::string("tracking_dense"))
    ->Unit(benchmark::kMicrosecond);

/// Hull poses at a given height band above the seabed.
std::vector<Iso3> posesAbove(double lo, double hi) {
  auto a = assets("tracking_9d");
  auto world = makeFclCollisionWorld();
  world->addObject(CollisionShape::triangles(a->seabed()), Iso3::Identity(), ObjectKind::Seabed, "seabed",
                   false);
  const int q = world->addQuery(CollisionShape::sphere(0.01));
  world->update();
  std::vector<Iso3> poses;
  Rng rng(1);
  while (poses.size() < 256) {
    const Vec3 p(rng.uniform(-140, 140), rng.uniform(-140, 140), rng.uniform(-79, 0));
    const Iso3 X = makePose(p, rotationFromYawPitch(rng.uniform(-3, 3), 0)) * a->X_BS();
    const double d = world->nearest(q, makePose(p, Mat3::Identity())).distance;
    if (d >= lo && d <= hi && !world->inCollision(q, makePose(p, Mat3::Identity()))) poses.push_back(X);
  }
  return poses;
}

void BM_Surroundings(benchmark::State& state) {
  auto world = assets("tracking_9d")->makeCollisionWorld();
  const auto poses = posesAbove(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)));
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(world->surroundings(SceneAssets::kHullQuery, poses[i++ % poses.size()], 40, 2));
}
BENCHMARK(BM_Surroundings)->Args({0, 6})->Args({5, 50})->Unit(benchmark::kMicrosecond);

void BM_SeabedDistanceWholeMesh(benchmark::State& state) {
  auto a = assets("tracking_9d");
  auto world = makeFclCollisionWorld();
  world->addObject(CollisionShape::triangles(a->seabed()), Iso3::Identity(), ObjectKind::Seabed, "seabed",
                   false);
  const int q = world->addQuery(a->hullShape());
  world->update();
  const auto poses = posesAbove(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world->nearest(q, poses[i++ % poses.size()]));
}
BENCHMARK(BM_SeabedDistanceWholeMesh)->Args({0, 6})->Args({5, 50})->Unit(benchmark::kMicrosecond);

/// The same distance from the tiled seabed searched by height-field cell, as scenes load it.
void BM_SeabedDistanceLocal(benchmark::State& state) {
  auto a = assets("tracking_9d");
  auto world = makeFclCollisionWorld();
  std::vector<int> tile_of;
  for (const auto& tile : tileMesh(*a->seabed(), a->scene().seabed.tile_size_m, &tile_of))
    world->addObject(CollisionShape::triangles(std::make_shared<TriangleMesh>(tile)), Iso3::Identity(),
                     ObjectKind::Seabed, "tile", false);
  const int q = world->addQuery(a->hullShape());
  world->update();
  std::string why;
  if (!world->useSeabedHeightField(HeightField::detect(*a->seabed(), tile_of, &why)))
    state.SkipWithError(why.c_str());
  const auto poses = posesAbove(static_cast<double>(state.range(0)), static_cast<double>(state.range(1)));
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(world->nearest(q, poses[i++ % poses.size()]));
}
BENCHMARK(BM_SeabedDistanceLocal)->Args({0, 6})->Args({5, 50})->Unit(benchmark::kMicrosecond);

void BM_HullCollide(benchmark::State& state) {
  auto world = assets("tracking_dense")->makeCollisionWorld();
  const auto poses = posesAbove(0.5, 30);
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(world->inCollision(SceneAssets::kHullQuery, poses[i++ % poses.size()]));
}
BENCHMARK(BM_HullCollide)->Unit(benchmark::kMicrosecond);

void BM_BulletStep(benchmark::State& state) {
  auto a = assets("tracking_9d");
  VehicleDynamics v(a->scene().auv, a->bulletTerrain(), a->scene().episode.physics_dt_s);
  v.reset(Vec3(-110, -110, -22), 0.7, 0);
  ActuatorCommand cmd;
  cmd.thrust_n = 5;
  const auto still = [](const Vec3&) { return Vec3::Zero(); };
  int n = 0;
  for (auto _ : state) {
    if (++n % 500 == 0) v.reset(Vec3(-110, -110, -22), 0.7, 0);
    v.step(cmd, a->scene().episode.physics_dt_s, still, Vec3::Zero());  // one Bullet sub-step
  }
}
BENCHMARK(BM_BulletStep)->Unit(benchmark::kMicrosecond);
/// Greedy steps with and without the supervisor (range(0)) on a scene, with the overridden steps.
void stepWithSupervisor(benchmark::State& state, const std::string& scene_name,
                        const std::vector<std::string>& overrides) {
  static PluginRegistry registry;
  const bool supervised = state.range(0) != 0;
  SceneConfig scene =
      loadScene(std::string(AUVLAB_SOURCE_DIR) + "/scenes/" + scene_name + ".yaml", overrides);
  scene.supervisor.enabled = supervised;
  auto a = SceneAssets::build(scene);
  TrackingEnv env(a);
  AgentConfig config;
  config.name = "greedy";
  auto agent = makeJobAgent(registry, config, a);  // supervised when the scene turns it on
  std::uint64_t episode = 0;
  long overridden = 0;
  env.reset(episode);
  agent->beginEpisode(env, episode);
  for (auto _ : state) {
    if (env.done()) {
      EpisodeRecord r;
      agent->fillRecord(r);
      overridden += r.steps_overridden;
      env.reset(++episode);
      agent->beginEpisode(env, episode);
    }
    benchmark::DoNotOptimize(env.step(agent->act(env)));
  }
  EpisodeRecord r;
  agent->fillRecord(r);
  state.counters["overridden%"] =
      100.0 * static_cast<double>(overridden + r.steps_overridden) / static_cast<double>(state.iterations());
}
/// Supervisor overhead per step when no intervention is needed: greedy on an open-water scene (the
/// small scene without its pillars).
void BM_StepWithSupervisor(benchmark::State& state) {
  stepWithSupervisor(state, "small_open", {"obstacles=[]", "episode.max_steps=800"});
}
BENCHMARK(BM_StepWithSupervisor)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
/// The same near obstacles: greedy pursuit across the obstacle-dense field, where it must be stopped.
void BM_StepWithSupervisorDense(benchmark::State& state) {
  stepWithSupervisor(state, "tracking_dense", {});
}
BENCHMARK(BM_StepWithSupervisorDense)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

/// Time to the first solution and validity checks per second, per planner, on the default scene.
void BM_PlannerFirstSolution(benchmark::State& state, const std::string& planner_name) {
  static PluginRegistry registry;
  auto a = assets("default");
  auto planner = registry.makePlanner(planner_name, {}, a);
  PlanningRequest r;
  r.start_W = Vec3(-110, -110, -22);
  r.goal_W = Vec3(100, 90, -20);
  r.time_budget_s = 2.0;
  r.stop_at_first_solution = true;
  long checks = 0, solved = 0;
  double checking_time = 0;
  for (auto _ : state) {
    r.seed++;
    const PlanResult p = planner->plan(r);
    checks += p.validity_checks;
    solved += p.solved;
    checking_time += p.planning_time_s;
  }
  state.counters["solved%"] = 100.0 * static_cast<double>(solved) / static_cast<double>(state.iterations());
  state.counters["checks/s"] = checking_time > 0 ? static_cast<double>(checks) / checking_time : 0;
}
BENCHMARK_CAPTURE(BM_PlannerFirstSolution, rrtconnect, std::string("rrtconnect"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK_CAPTURE(BM_PlannerFirstSolution, rrtstar, std::string("rrtstar"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);
BENCHMARK_CAPTURE(BM_PlannerFirstSolution, informed_rrtstar, std::string("informed_rrtstar"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);
BENCHMARK_CAPTURE(BM_PlannerFirstSolution, bitstar, std::string("bitstar"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(10);
BENCHMARK_CAPTURE(BM_PlannerFirstSolution, prmstar, std::string("prmstar"))
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5);
}  // namespace

BENCHMARK_MAIN();
