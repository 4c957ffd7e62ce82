// SPDX-License-Identifier: MIT
// One full plan (docs/DESIGN.md#performance) on Embree against its floor, its sweeps, the
// host-thread update call while plans run asynchronously, and the peak memory of the defaults.
//
// FullPlanVsFloor times, in the same process and on the same snapshot, the planner's
// whole plan (goal selection, 2400 x 100 x 20 rays through the CPU evaluator, costs,
// histograms, argmin) and the floor: the fastest Embree call on exactly the rays the
// exhaustive evaluator casts, all of them in one classify. The counters report the best
// of each and their ratio, for the exhaustive and the pruned evaluation. The sweeps do
// the same over tracks, steps and scene triangles. Every benchmark reports the plan's
// thread count (`threads`), and UpdateWhilePlanning the plan worker's priority (`nice`).
// ViewGuardPerFrame is what the view guard adds to an update in a scene that changed
// since the plan.
//
//   ./scripts/benchmark.sh runs all of it and writes docs/benchmarks/.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/planner/Planner.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "sdk/threads/ThreadPriority.h"
#include "sdk/tracker/Tracker.h"
#include "sdk/tracker/ViewGuard.h"
#include "tests/benchmark/ExhaustiveRays.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/Shapes.h"

// Counts the calling thread's operator new calls, so the update benchmark can say how
// many allocations one host-thread update makes. new[] reaches these through the
// standard's default forwarding; the aligned forms are not counted.
namespace {
thread_local uint64_t tAllocations = 0;
}  // namespace

// Kept out of line: inlined, GCC pairs the standard library's calls with malloc and free
// and warns of a mismatch (-Wmismatched-new-delete) that is not there.
#define CINETRACK_NOINLINE __attribute__((noinline))
CINETRACK_NOINLINE void* operator new(std::size_t size) {
  ++tAllocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
CINETRACK_NOINLINE void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++tAllocations;
  return std::malloc(size ? size : 1);
}
CINETRACK_NOINLINE void operator delete(void* p) noexcept {
  std::free(p);
}
CINETRACK_NOINLINE void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
CINETRACK_NOINLINE void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}

namespace cinetrack {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct MazeScene {
  std::unique_ptr<Scene> scene;
  size_t triangles = 0;
};

// threads: the backend's own worker count (0 = every core); Embree traces inside it.
// detailTriangles: static UV spheres scattered over the maze, about that many triangles.
MazeScene makeMazeScene(int threads = 0, size_t detailTriangles = 0) {
  MazeScene out;
  auto backend = EmbreeRayBackend::create(threads);
  out.scene = std::make_unique<Scene>(std::move(backend).value());
  Scene& scene = *out.scene;
  out.triangles = 12 * test::addBoxMaze(scene, 12, 4.0, 7);
  if (detailTriangles > 0) {
    constexpr int kSpheres = 64;
    // 2 * slices * (stacks - 1) triangles per sphere, stacks = slices / 2.
    const int slices =
        std::max(8, static_cast<int>(std::sqrt(static_cast<double>(detailTriangles) / kSpheres)));
    const MeshData sphere = test::makeUvSphere(0.5, slices, slices / 2);
    const auto mesh = scene.addMesh(sphere.positions.data(), sphere.vertexCount(),
                                    sphere.indices.data(), sphere.triangleCount());
    Pcg32 rng(3);
    for (int i = 0; i < kSpheres && mesh; ++i) {
      Mat4 m = Mat4::Identity();
      m.topRightCorner<3, 1>() = test::uniformInBox(rng, Vec3(0, 0.5, 0), Vec3(48, 2.0, 48));
      if (scene.addInstance(mesh.value(), m, 0)) out.triangles += sphere.triangleCount();
    }
  }
  (void)scene.commit();
  return out;
}

// The target walks along +x through the middle of a maze cell; the camera starts 4 m
// behind it and 2 m up.
PlanRequest mazeRequest(const Scene& scene, const PlannerConfig& config) {
  PlanRequest r;
  r.scene = scene.snapshot();
  r.startTime = 0;
  const Vec3 start(22.0, 0.0, 22.0);
  r.startPosition = start + Vec3(-4.0, 2.0, 0.3);
  r.predictedPath.resize(config.tracks.steps + 1);
  for (int k = 0; k <= config.tracks.steps; ++k)
    r.predictedPath[k] = start + Vec3(1.4 * k * config.dt(), 0, 0);
  r.fallbackHeading = Vec3(1, 0, 0);
  r.viewpoints = config.goal.viewpoints;
  return r;
}

// The exact rays the exhaustive evaluator casts for a plan whose transform and centres
// are known.
std::vector<RayQuery> planRays(const Planner& planner, const PlanResult& plan,
                               const RaySnapshot& scene) {
  EvaluationRequest request = EvaluationRequest::fromConfig(planner.config());
  request.tracks = &planner.tracks();
  request.transform = plan.transform;
  request.startTime = plan.startTime;
  request.sphereCentres.clear();
  for (const Vec3& b : plan.predictedPath)
    request.sphereCentres.push_back(b + planner.config().target.offsetM);
  return bench::exhaustiveRays(request, scene);
}

EvaluationMode modeOf(int64_t arg) {
  return arg ? EvaluationMode::Pruned : EvaluationMode::Exhaustive;
}

// One plan configuration against its floor on one scene: best of the iterations of
// each, timed alternately in the same run. The exhaustive plan's choice is checked
// against the configuration's (pruned) one.
// floorConfig: whose exhaustive rays make the floor (null: config's own).
void planAgainstFloor(benchmark::State& state, const MazeScene& maze, PlannerConfig config,
                      int threads, const PlannerConfig* floorConfig = nullptr) {
  const WorkerPoolPtr pool = sharedTbbWorkerPool(threads);  // the scene's backend's too
  auto planner = Planner::create(config, std::make_shared<CpuTrackEvaluator>(pool)).value();
  const PlanRequest request = mazeRequest(*maze.scene, config);
  tbb::task_arena arena(threads);

  const PlanResult first = arena.execute([&] { return planner->plan(request); }).value();
  PlannerConfig exhaustiveConfig = config;
  exhaustiveConfig.evaluation.mode = EvaluationMode::Exhaustive;
  auto reference =
      Planner::create(exhaustiveConfig, std::make_shared<CpuTrackEvaluator>(pool)).value();
  const PlanResult exhaustive = arena.execute([&] { return reference->plan(request); }).value();
  std::vector<RayQuery> rays = planRays(*planner, first, *request.scene->rays);
  if (floorConfig) {
    auto floorPlanner =
        Planner::create(*floorConfig, std::make_shared<CpuTrackEvaluator>(pool)).value();
    const PlanResult floorPlan = arena.execute([&] { return floorPlanner->plan(request); }).value();
    rays = planRays(*floorPlanner, floorPlan, *request.scene->rays);
  }
  std::vector<RayClass> classes(rays.size());
  const RaySnapshot& snapshot = *request.scene->rays;
  const float epsilon = static_cast<float>(config.evaluation.rayEpsilonM);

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
  state.counters["pruned"] = config.evaluation.mode == EvaluationMode::Pruned;
  state.counters["tracks"] = config.tracks.count;
  state.counters["steps"] = config.tracks.steps;
  state.counters["triangles"] = static_cast<double>(maze.triangles);
  state.counters["rays"] = static_cast<double>(rays.size());
  state.counters["rays_cast"] = static_cast<double>(first.evaluation.rayCount);
  state.counters["ray_reduction"] =
      static_cast<double>(rays.size()) / static_cast<double>(first.evaluation.rayCount);
  state.counters["same_choice"] = first.trackIndex == exhaustive.trackIndex;
  state.counters["plan_ms"] = bestPlan;
  state.counters["floor_ms"] = bestFloor;
  state.counters["plan_over_floor"] = bestPlan / bestFloor;
  state.counters["plan_Mrays_per_s"] = rays.size() / (bestPlan * 1e3);
  state.counters["blocked_share"] = static_cast<double>(blocked) / rays.size();
}

// Args: plan threads, pruned (0/1).
void FullPlanVsFloor(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const MazeScene maze = makeMazeScene(threads);
  PlannerConfig config;  // the defaults: 2400 tracks x 100 steps x 20 samples
  config.evaluation.mode = modeOf(state.range(1));
  planAgainstFloor(state, maze, config, threads);
}
BENCHMARK(FullPlanVsFloor)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "pruned"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

// The same with the camera as a point (evaluation.camera_radius_m 0): no clearance rays,
// what the camera radius costs. Args: plan threads, pruned (0/1).
void FullPlanVsFloorPointCamera(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const MazeScene maze = makeMazeScene(threads);
  PlannerConfig config;
  config.evaluation.mode = modeOf(state.range(1));
  config.evaluation.cameraRadiusM = 0;
  planAgainstFloor(state, maze, config, threads);
}
BENCHMARK(FullPlanVsFloorPointCamera)
    ->ArgsProduct({{1, 2}, {0, 1}})
    ->ArgNames({"threads", "pruned"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

// The default configuration's plan, whatever its evaluation mode, sizes and camera radius
// are, against the CPU-budget issue's fixed floor: one classify call over the rays of the
// exhaustive point-camera plan at 2400 x 100 x 20 (FullPlanVsFloorPointCamera's). Arg:
// threads.
void DefaultPlanVsFloor(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const MazeScene maze = makeMazeScene(threads);
  PlannerConfig floor;
  floor.evaluation.mode = EvaluationMode::Exhaustive;
  floor.evaluation.cameraRadiusM = 0;
  planAgainstFloor(state, maze, PlannerConfig{}, threads, &floor);
}
BENCHMARK(DefaultPlanVsFloor)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(5)
    ->UseRealTime();

// One point of a sweep over a size of the plan: the defaults but for that size (Arg 0)
// and the evaluation (Arg 1: pruned), 2 threads, on the maze (built once for every
// sweep that shares it).
void planSweepPoint(benchmark::State& state, int TrackSetConfig::*size) {
  static const MazeScene maze = makeMazeScene(2);
  PlannerConfig config;
  config.tracks.*size = static_cast<int>(state.range(0));
  config.evaluation.mode = modeOf(state.range(1));
  planAgainstFloor(state, maze, config, 2);
}

// A sweep's registration: every value of its size, exhaustive and pruned, 3 iterations.
void sweepArguments(benchmark::internal::Benchmark* b, const std::vector<int64_t>& values,
                    const char* sizeName) {
  b->ArgsProduct({values, {0, 1}})
      ->ArgNames({sizeName, "pruned"})
      ->Unit(benchmark::kMillisecond)
      ->Iterations(3)
      ->UseRealTime();
}

// Args: tracks, pruned. 2 threads.
void PlanSweepTracks(benchmark::State& state) {
  planSweepPoint(state, &TrackSetConfig::count);
}
BENCHMARK(PlanSweepTracks)->Apply([](benchmark::internal::Benchmark* b) {
  sweepArguments(b, {100, 300, 600, 1200, 2400, 4800}, "tracks");
});

// Args: steps, pruned. 2 threads.
void PlanSweepSteps(benchmark::State& state) {
  planSweepPoint(state, &TrackSetConfig::steps);
}
BENCHMARK(PlanSweepSteps)->Apply([](benchmark::internal::Benchmark* b) {
  sweepArguments(b, {25, 50, 100, 200}, "steps");
});

// Args: extra static triangles (UV spheres over the maze), pruned. 2 threads.
void PlanSweepTriangles(benchmark::State& state) {
  const MazeScene maze = makeMazeScene(2, static_cast<size_t>(state.range(0)));
  PlannerConfig config;
  config.evaluation.mode = modeOf(state.range(1));
  planAgainstFloor(state, maze, config, 2);
}
BENCHMARK(PlanSweepTriangles)->Apply([](benchmark::internal::Benchmark* b) {
  sweepArguments(b, {0, 10000, 100000, 1000000}, "extra_triangles");
});

// A tracker on the maze (the CPU evaluator) and its target, reset where mazeRequest's
// walk starts: in the middle of a cell, walking along +x at 1.4 m/s.
struct MazeWalk {
  std::unique_ptr<Tracker> tracker;
  TargetState target;
};
MazeWalk startMazeWalk(const MazeScene& maze, const PlannerConfig& config) {
  MazeWalk walk;
  walk.tracker =
      Tracker::create(*maze.scene, config, std::make_shared<CpuTrackEvaluator>()).value();
  walk.target.position = Vec3(22, 0, 22);
  walk.target.velocity = walk.target.desiredVelocity = Vec3(1.4, 0, 0);
  (void)walk.tracker->reset(walk.target, nullptr);
  return walk;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * v.size()))];
}

// The host's update call while plans run on the tracker's worker. The clock advances by
// the real time that passed, about 1 ms a frame, so plans (about 100 ms) overlap many
// frames as they would in a game. Args: frames, plan worker priority (0 normal, 1 low),
// pruned. Each frame is put in one class by what the update did: accepted a finished
// plan, launched one (the first launch after the reset apart), or neither; the maximum
// of each says where the worst frames come from. Allocations are counted on the host thread only,
// after the first 1,000 frames.
void UpdateWhilePlanning(benchmark::State& state) {
  const MazeScene maze = makeMazeScene();
  PlannerConfig config;
  config.threads.async = true;
  config.prediction.predictor = PredictorKind::ConstantVelocity;
  config.threads.planPriority =
      state.range(1) ? PlanThreadPriority::Low : PlanThreadPriority::Normal;
  config.evaluation.mode = modeOf(state.range(2));
  MazeWalk walk = startMazeWalk(maze, config);
  auto& tracker = walk.tracker;
  TargetState& target = walk.target;

  const int frames = static_cast<int>(state.range(0));
  constexpr int kWarmUpFrames = 1000;
  std::vector<double> all, duringPlans, accepting, launching, plain;
  all.reserve(frames);
  uint64_t allocations = 0, allocatingFrames = 0, maxAllocations = 0, countedFrames = 0;
  double firstLaunchUs = -1;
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
      const TrackerStats before = tracker->stats();
      const uint64_t allocationsBefore = tAllocations;
      const auto started = Clock::now();
      (void)tracker->update(dt, target, pose);
      const double us = msSince(started) * 1000.0;
      const uint64_t made = tAllocations - allocationsBefore;
      const TrackerStats after = tracker->stats();
      all.push_back(us);
      if (before.planInFlight) duringPlans.push_back(us);
      if (after.plans != before.plans || after.droppedPlans != before.droppedPlans)
        accepting.push_back(us);
      else if (!before.planInFlight && after.planInFlight && firstLaunchUs < 0)
        firstLaunchUs = us;  // the first plan after the reset, kept apart
      else if (!before.planInFlight && after.planInFlight)
        launching.push_back(us);
      else
        plain.push_back(us);
      if (f >= kWarmUpFrames) {
        ++countedFrames;
        allocations += made;
        allocatingFrames += made > 0;
        maxAllocations = std::max(maxAllocations, made);
      }
      benchmark::DoNotOptimize(pose);
    }
  }
  const TrackerStats stats = tracker->stats();
  state.counters["frames"] = static_cast<double>(all.size());
  state.counters["p50_us"] = percentile(all, 0.50);
  state.counters["p99_us"] = percentile(all, 0.99);
  state.counters["max_us"] = percentile(all, 1.0);
  state.counters["p99_us_while_planning"] = percentile(duringPlans, 0.99);
  state.counters["frames_while_planning"] = static_cast<double>(duringPlans.size());
  state.counters["max_us_accepting"] = percentile(accepting, 1.0);
  state.counters["max_us_launching"] = percentile(launching, 1.0);
  state.counters["p99_us_launching"] = percentile(launching, 0.99);
  state.counters["us_first_launch"] = firstLaunchUs;
  state.counters["p99_us_accepting"] = percentile(accepting, 0.99);
  state.counters["max_us_other"] = percentile(plain, 1.0);
  state.counters["p99_us_other"] = percentile(plain, 0.99);
  state.counters["allocs_per_update"] =
      countedFrames ? static_cast<double>(allocations) / countedFrames : 0.0;
  state.counters["allocating_frames"] = static_cast<double>(allocatingFrames);
  state.counters["max_allocs_in_a_frame"] = static_cast<double>(maxAllocations);
  state.counters["plans"] = static_cast<double>(stats.plans);
  state.counters["dropped"] = static_cast<double>(stats.droppedPlans);
  // At real time a plan is ready before its start: an update that waited would show here.
  state.counters["async_waits"] = static_cast<double>(stats.asyncWaits);
  state.counters["last_plan_ms"] = stats.lastPlanMs;
  state.counters["threads"] = static_cast<double>(std::thread::hardware_concurrency());
  state.counters["nice"] =
      config.threads.planPriority == PlanThreadPriority::Low ? kLowPlanThreadNice : 0;
  state.counters["pruned"] = config.evaluation.mode == EvaluationMode::Pruned;
}
BENCHMARK(UpdateWhilePlanning)
    ->Args({10000, 0, 0})
    ->Args({10000, 1, 0})
    ->Args({10000, 0, 1})
    ->ArgNames({"frames", "low_priority", "pruned"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The view guard's share of an update (sdk/tracker/ViewGuard.h) on a floor with 40 boxes
// about, as in the dynamic scene, the camera 4 m from the target. blocked = 0: the view
// is clear, the frame costs the 16 sphere rays (and one zero-length path ray) of the spot
// the camera is shown at. blocked = 1: a 0.6 m box committed since the plan stands on
// the line of sight, and the guard searches its 37 spots (17 rays each) and moves.
void ViewGuardPerFrame(benchmark::State& state) {
  const bool blocked = state.range(0) != 0;
  Scene scene(EmbreeRayBackend::create(0).value());
  const MeshData box = test::makeBox(Vec3(0.5, 0.5, 0.5));
  const MeshId mesh =
      scene
          .addMesh(box.positions.data(), box.vertexCount(), box.indices.data(), box.triangleCount())
          .value();
  auto place = [&](const Vec3& min, const Vec3& max, uint32_t flags) {
    Mat4 t = Mat4::Identity();
    t.topLeftCorner<3, 3>() = (max - min).asDiagonal();
    t.topRightCorner<3, 1>() = 0.5 * (min + max);
    (void)scene.addInstance(mesh, t, flags).value();
  };
  place(Vec3(-40, -1, -40), Vec3(40, 0, 40), 0);  // the floor
  Pcg32 rng(5);
  for (int i = 0; i < 40; ++i) {
    // Beside the view: x in +-[6, 20], z in [-20, 20].
    const double side = rng.nextDouble() < 0.5 ? -1.0 : 1.0;
    const double x = side * rng.uniform(6, 20);
    const double y = rng.uniform(0.5, 4.5);
    const double z = rng.uniform(-20, 20);
    const Vec3 at(x, y, z);
    place(at - Vec3::Constant(0.5), at + Vec3::Constant(0.5), kInstanceDynamic);
  }
  const PlannerConfig defaults;
  const Vec3 centre = defaults.target.offsetM;
  const Vec3 planned = centre + Vec3(0, 1.5, 3.7);
  if (blocked) {
    const Vec3 at = planned + 0.3 * (centre - planned);
    place(at - Vec3::Constant(0.3), at + Vec3::Constant(0.3), kInstanceDynamic);
  }
  if (!scene.commit()) {
    state.SkipWithError("commit failed");
    return;
  }
  const SceneSnapshotPtr snapshot = scene.snapshot();
  ViewGuard guard(ViewGuardSettings{defaults.viewGuard.releaseS, defaults.viewGuard.minDistanceM,
                                    defaults.target.radiusM,
                                    static_cast<float>(defaults.evaluation.rayEpsilonM)});
  uint64_t calls = 0;
  for (auto _ : state) {
    guard.reset();  // every call starts on the track, so a blocked view searches each time
    Vec3 shown = guard.apply(*snapshot->rays, planned, centre, 1.0 / 60.0, true);
    benchmark::DoNotOptimize(shown);
    ++calls;
  }
  state.counters["moves_per_call"] = calls ? static_cast<double>(guard.moves()) / calls : 0.0;
  state.counters["threads"] = static_cast<double>(std::thread::hardware_concurrency());
}
BENCHMARK(ViewGuardPerFrame)->Arg(0)->Arg(1)->ArgName("blocked")->Unit(benchmark::kMicrosecond);

// The resident set's high-water mark (Linux VmHWM), MiB; 0 where unknown.
// A memory figure of /proc/self/status ("VmHWM:", "VmRSS:"), in MiB; 0 where there is none.
double processStatusMiB(const char* field) {
  std::ifstream status("/proc/self/status");
  std::string line;
  const size_t length = std::strlen(field);
  while (std::getline(status, line))
    if (line.rfind(field, 0) == 0) return std::atof(line.c_str() + length) / 1024.0;
  return 0.0;
}

double peakResidentMiB() {
  return processStatusMiB("VmHWM:");
}

// Peak memory of the default configuration: run alone (--benchmark_filter=PeakMemory),
// since the high-water mark is the process's. The scene is the maze; the tracker has
// every default but async off, so its plans run here, one after another.
void PeakMemory(benchmark::State& state) {
  const double atStart = peakResidentMiB();
  const MazeScene maze = makeMazeScene();
  const double withScene = peakResidentMiB();
  PlannerConfig config;
  config.threads.async = false;
  config.prediction.predictor = PredictorKind::ConstantVelocity;
  config.evaluation.mode = modeOf(state.range(0));
  MazeWalk walk = startMazeWalk(maze, config);
  auto& tracker = walk.tracker;
  TargetState& target = walk.target;
  for (auto _ : state) {
    for (int f = 0; f < 20; ++f) {
      CameraPose pose;
      target.position += Vec3(1.4 * 0.05, 0, 0);
      (void)tracker->update(0.05, target, pose);
    }
  }
  const double end = peakResidentMiB();
  state.counters["plans"] = static_cast<double>(tracker->stats().plans);
  state.counters["peak_MiB"] = end;
  state.counters["process_start_MiB"] = atStart;
  state.counters["scene_MiB"] = withScene - atStart;
  state.counters["tracker_and_plans_MiB"] = end - withScene;
  state.counters["pruned"] = config.evaluation.mode == EvaluationMode::Pruned;
}
BENCHMARK(PeakMemory)
    ->Arg(0)
    ->ArgName("pruned")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

double residentMiB() {
  return processStatusMiB("VmRSS:");
}

double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// One camera of ManyTrackers: its tracker, its target and when its plan in flight left.
struct Camera {
  MazeWalk walk;
  Vec3 start;
  bool inFlight = false;
  uint64_t finished = 0;  // plans + dropped plans seen so far
  Clock::time_point launched;
};

// count cameras on one scene, every one at the default configuration (async plans, the
// Bullet predictor), all of them on one pool of the default budget: two threads, one plan
// thread that runs the plans one after another and one TBB worker, as one context gives
// its trackers. The host updates them one after another every 1/60 s of real time for
// `seconds`, their targets walking through different cells of the maze. Reported: the
// host's frame (every camera's update) p50/p99/max, one update's p99, the latency from a
// plan's launch to its result being taken (its queue included), re-plans per camera and
// second (4 asked for), the CPU the process spent per plan and in cores, and the memory
// each camera adds (resident, once created and after the run). Updates are also split by
// what they did: launched a plan, took one, or neither (the sight probe and view guard
// alone). Args: cameras, seconds, plan priority (1 low, the default; 0 normal).
void ManyTrackers(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const double seconds = static_cast<double>(state.range(1));
  const WorkerPoolPtr pool = sharedTbbWorkerPool(2);
  const MazeScene maze = makeMazeScene(2);
  const double withScene = residentMiB();
  PlannerConfig config;
  config.threads.planPriority =
      state.range(2) != 0 ? PlanThreadPriority::Low : PlanThreadPriority::Normal;
  std::vector<Camera> cameras(count);
  for (int i = 0; i < count; ++i) {
    Camera& c = cameras[i];
    c.walk.tracker =
        Tracker::create(*maze.scene, config, std::make_shared<CpuTrackEvaluator>(pool), pool)
            .value();
    c.start = Vec3(6.0 + 8.0 * (i % 4), 0, 6.0 + 8.0 * ((i / 4) % 4) + 0.5 * (i / 16));
    c.walk.target.position = c.start;
    c.walk.target.velocity = c.walk.target.desiredVelocity = Vec3(1.4, 0, 0);
    (void)c.walk.tracker->reset(c.walk.target, nullptr);
  }
  const double withCameras = residentMiB();

  std::vector<double> frameUs, updateUs, latencyMs;
  std::vector<double> launchingUs, acceptingUs, otherUs;  // updates by what they did
  int maxLaunchesInAFrame = 0, maxLaunchesLater = 0;  // later: after the first second
  double cpuSeconds = 0, wallSeconds = 0;
  for (auto _ : state) {
    const double cpuBefore = processCpuSeconds();
    const auto begin = Clock::now();
    auto next = begin;
    for (double time = 0; time < seconds; time += 1.0 / 60) {
      next += std::chrono::microseconds(16667);
      std::this_thread::sleep_until(next);
      const auto frameStart = Clock::now();
      int launches = 0;
      for (Camera& c : cameras) {
        c.walk.target.position = c.start + Vec3(1.4 * std::fmod(time, 8.0), 0, 0);
        CameraPose pose;
        const auto updateStart = Clock::now();
        (void)c.walk.tracker->update(1.0 / 60, c.walk.target, pose);
        const auto updateEnd = Clock::now();
        updateUs.push_back(
            std::chrono::duration<double, std::micro>(updateEnd - updateStart).count());
        const TrackerStats& stats = c.walk.tracker->stats();
        const uint64_t finished = stats.plans + stats.droppedPlans;
        const bool accepted = finished != c.finished;
        const bool launched = stats.planInFlight && (!c.inFlight || accepted);
        if (accepted && c.inFlight)
          latencyMs.push_back(
              std::chrono::duration<double, std::milli>(updateEnd - c.launched).count());
        if (launched) {
          c.launched = updateEnd;
          ++launches;
        }
        (launched ? launchingUs : accepted ? acceptingUs : otherUs).push_back(updateUs.back());
        c.finished = finished;
        c.inFlight = stats.planInFlight;
        benchmark::DoNotOptimize(pose);
      }
      frameUs.push_back(msSince(frameStart) * 1000.0);
      maxLaunchesInAFrame = std::max(maxLaunchesInAFrame, launches);
      if (time >= 1.0) maxLaunchesLater = std::max(maxLaunchesLater, launches);
    }
    wallSeconds = msSince(begin) / 1000.0;
    cpuSeconds = processCpuSeconds() - cpuBefore;
  }
  uint64_t plans = 0, dropped = 0, waits = 0;
  for (const Camera& c : cameras) {
    plans += c.walk.tracker->stats().plans;
    dropped += c.walk.tracker->stats().droppedPlans;
    waits += c.walk.tracker->stats().asyncWaits;
  }
  state.counters["cameras"] = count;
  state.counters["frame_p50_us"] = percentile(frameUs, 0.50);
  state.counters["frame_p99_us"] = percentile(frameUs, 0.99);
  state.counters["frame_max_us"] = percentile(frameUs, 1.0);
  state.counters["update_p99_us"] = percentile(updateUs, 0.99);
  state.counters["launching_p99_us"] = percentile(launchingUs, 0.99);
  state.counters["accepting_p99_us"] = percentile(acceptingUs, 0.99);
  state.counters["other_p99_us"] = percentile(otherUs, 0.99);
  state.counters["other_max_us"] = percentile(otherUs, 1.0);
  state.counters["latency_p50_ms"] = percentile(latencyMs, 0.50);
  state.counters["latency_p99_ms"] = percentile(latencyMs, 0.99);
  state.counters["replans_per_camera_s"] =
      static_cast<double>(plans + dropped) / count / wallSeconds;
  state.counters["dropped"] = static_cast<double>(dropped);
  state.counters["async_waits"] = static_cast<double>(waits);
  state.counters["max_launches_in_a_frame"] = maxLaunchesInAFrame;
  state.counters["max_launches_after_1s"] = maxLaunchesLater;
  state.counters["cpu_ms_per_plan"] =
      plans + dropped ? 1000.0 * cpuSeconds / static_cast<double>(plans + dropped) : 0.0;
  state.counters["cpu_cores"] = cpuSeconds / wallSeconds;
  state.counters["MiB_per_camera_created"] = (withCameras - withScene) / count;
  state.counters["MiB_per_camera_after_run"] = (residentMiB() - withScene) / count;
}
BENCHMARK(ManyTrackers)
    ->Args({1, 10, 1})
    ->Args({4, 10, 1})
    ->Args({16, 10, 1})
    ->Args({1, 10, 0})
    ->Args({4, 10, 0})
    ->Args({16, 10, 0})
    ->ArgNames({"cameras", "seconds", "low_priority"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace cinetrack

BENCHMARK_MAIN();
