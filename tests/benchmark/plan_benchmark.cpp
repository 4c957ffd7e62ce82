// One full plan (SPEC section 9) on Embree against its floor, and the host-thread update
// call while plans run asynchronously.
//
// FullPlanVsFloor times, in the same process and on the same snapshot, the planner's
// whole plan (goal selection, 2400 x 100 x 20 rays through the CPU evaluator, costs,
// histograms, argmin) and the floor: the fastest Embree call on exactly the rays the
// evaluator casts, all of them in one classify. The counters report the best of each
// and their ratio.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/planner/Planner.h"
#include "sdk/tracker/Tracker.h"
#include "tests/support/RandomScenes.h"

namespace cinetrack {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// threads: the backend's own worker count (0 = every core); Embree traces inside it.
std::unique_ptr<Scene> makeMazeScene(int threads = 0) {
  auto backend = EmbreeRayBackend::create(threads);
  auto scene = std::make_unique<Scene>(std::move(backend).value());
  test::addBoxMaze(*scene, 12, 4.0, 7);
  (void)scene->commit();
  return scene;
}

// The target walks along +x through the middle of a maze cell; the camera starts 4 m
// behind it and 2 m up.
PlanRequest mazeRequest(const Scene& scene, const PlannerConfig& config) {
  PlanRequest r;
  r.scene = scene.snapshot();
  r.startTime = 0;
  const Vec3 start(22.0, 0.0, 22.0);
  r.startPosition = start + Vec3(-4.0, 2.0, 0.3);
  r.predictedPath.resize(config.steps + 1);
  for (int k = 0; k <= config.steps; ++k) r.predictedPath[k] = start + Vec3(1.4 * k * config.dt(), 0, 0);
  r.fallbackHeading = Vec3(1, 0, 0);
  r.viewpoints = config.viewpoints;
  return r;
}

// The exact rays the evaluator casts for a plan whose transform and centres are known.
std::vector<RayQuery> planRays(const Planner& planner, const PlanResult& plan) {
  EvaluationRequest request = EvaluationRequest::fromConfig(planner.config());
  request.tracks = &planner.tracks();
  request.transform = plan.transform;
  request.startTime = plan.startTime;
  request.sphereCentres.clear();
  for (const Vec3& b : plan.predictedPath) request.sphereCentres.push_back(b + planner.config().targetOffset);
  const int steps = request.steps;
  std::vector<RayQuery> rays;
  rays.reserve(planner.tracks().size() * steps * request.sampleOffsets.size());
  for (size_t j = 0; j < planner.tracks().size(); ++j) {
    const WorldTrack track = WorldTrack::fromRequest(request, j);
    for (int k = 1; k <= steps; ++k) {
      const Vec3 camera = track.position(static_cast<double>(k) / steps);
      for (const Vec3& offset : request.sampleOffsets) {
        const Vec3 target = request.sphereCentres[k] + offset;
        RayQuery q;
        for (int a = 0; a < 3; ++a) {
          q.origin[a] = static_cast<float>(camera[a]);
          q.target[a] = static_cast<float>(target[a]);
        }
        rays.push_back(q);
      }
    }
  }
  return rays;
}

void FullPlanVsFloor(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  auto scene = makeMazeScene(threads);
  PlannerConfig config;  // the defaults: 2400 tracks x 100 steps x 20 samples
  auto planner = Planner::create(config, std::make_shared<CpuTrackEvaluator>()).value();
  const PlanRequest request = mazeRequest(*scene, config);
  tbb::task_arena arena(threads);

  const PlanResult first = arena.execute([&] { return planner->plan(request); }).value();
  const std::vector<RayQuery> rays = planRays(*planner, first);
  std::vector<RayClass> classes(rays.size());
  const RaySnapshot& snapshot = *request.scene->rays;
  const float epsilon = static_cast<float>(config.rayEpsilon);

  double bestPlan = 1e300, bestFloor = 1e300;
  for (auto _ : state) {
    auto started = Clock::now();
    auto plan = arena.execute([&] { return planner->plan(request); });
    bestPlan = std::min(bestPlan, msSince(started));
    benchmark::DoNotOptimize(plan);
    started = Clock::now();
    arena.execute([&] { snapshot.classify(rays.data(), rays.size(), epsilon, classes.data()); });
    bestFloor = std::min(bestFloor, msSince(started));
    benchmark::DoNotOptimize(classes.data());
  }
  size_t blocked = 0;
  for (RayClass c : classes) blocked += c != RayClass::Visible;
  state.counters["threads"] = threads;
  state.counters["rays"] = static_cast<double>(rays.size());
  state.counters["plan_ms"] = bestPlan;
  state.counters["floor_ms"] = bestFloor;
  state.counters["plan_over_floor"] = bestPlan / bestFloor;
  state.counters["plan_Mrays_per_s"] = rays.size() / (bestPlan * 1e3);
  state.counters["blocked_share"] = static_cast<double>(blocked) / rays.size();
}
BENCHMARK(FullPlanVsFloor)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(5)->UseRealTime();

// The host's update call while plans run on the tracker's worker. The clock advances by
// the real time that passed, about 1 ms a frame, so plans (about 100 ms) overlap many
// frames as they would in a game.
void UpdateWhilePlanning(benchmark::State& state) {
  auto scene = makeMazeScene();
  PlannerConfig config;
  config.async = true;
  config.predictor = PredictorKind::ConstantVelocity;
  auto tracker = Tracker::create(*scene, config, std::make_shared<CpuTrackEvaluator>()).value();
  TargetState target;
  target.position = Vec3(22, 0, 22);
  target.velocity = target.desiredVelocity = Vec3(1.4, 0, 0);
  (void)tracker->reset(target, nullptr);

  const int frames = static_cast<int>(state.range(0));
  std::vector<double> all, duringPlans;
  all.reserve(frames);
  for (auto _ : state) {
    auto last = Clock::now();
    double time = 0;
    for (int f = 0; f < frames; ++f) {
      while (msSince(last) < 1.0) std::this_thread::yield();
      const double dt = msSince(last) / 1000.0;
      last = Clock::now();
      time += dt;
      target.position = Vec3(22 + 1.4 * std::min(time, 10.0), 0, 22);
      CameraPose pose;
      const bool inFlight = tracker->stats().planInFlight;
      const auto started = Clock::now();
      (void)tracker->update(dt, target, pose);
      const double us = msSince(started) * 1000.0;
      all.push_back(us);
      if (inFlight) duringPlans.push_back(us);
      benchmark::DoNotOptimize(pose);
    }
  }
  auto percentile = [](std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
  };
  const TrackerStats stats = tracker->stats();
  state.counters["frames"] = static_cast<double>(all.size());
  state.counters["p50_us"] = percentile(all, 0.50);
  state.counters["p99_us"] = percentile(all, 0.99);
  state.counters["max_us"] = percentile(all, 1.0);
  state.counters["p99_us_while_planning"] = percentile(duringPlans, 0.99);
  state.counters["frames_while_planning"] = static_cast<double>(duringPlans.size());
  state.counters["plans"] = static_cast<double>(stats.plans);
  state.counters["dropped"] = static_cast<double>(stats.droppedPlans);
  state.counters["last_plan_ms"] = stats.lastPlanMs;
}
BENCHMARK(UpdateWhilePlanning)->Arg(10000)->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace cinetrack

BENCHMARK_MAIN();
