// SPDX-License-Identifier: MIT
// The Vulkan backend's speed against Embree's on the same work:
//   - classify: throughput of the ray backend's classify() on a random scene of about
//     10 k triangles (50 instances of five closed shapes under random affine transforms,
//     mirrors included, every other one dynamic; all static in the *_static variants)
//     and batches of 1 M random rays, a third of them starting inside a shape. Counters:
//     Mrays/s.
//   - commitMovingEverything: one commit that moves every instance (a top-level refit on
//     Vulkan).
//   - EvaluatorPlanTime: one plan's evaluation on the box maze, the GPU track evaluator
//     against the CPU evaluator on the same request, at the CI size and larger ones (the
//     best iteration after a warm-up; counters gpu_ms, cpu_ms, cpu_on_vulkan_ms).
// Each skips, saying why, when no Vulkan ray-tracing device exists.
//
//   build/release/tests/benchmark/vulkan_classification_benchmark --benchmark_min_time=2s

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/config/PlannerConfig.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracks/TrackSet.h"
#include "tests/support/MirroredRayBackend.h"
#include "tests/support/RandomScenes.h"

#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"
#endif

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = 1e-4f;
constexpr int kInstances = 50;
const Vec3 kLo = Vec3::Constant(-10.0), kHi = Vec3::Constant(10.0);

struct BenchmarkScene {
  std::vector<Shape> shapes{Shape::box(Vec3(0.5, 0.5, 0.5)), Shape::sphere(0.8, 20, 10),
                            Shape::sphere(0.5, 12, 6), Shape::torus(0.8, 0.3, 24, 10),
                            Shape::box(Vec3(1.5, 0.2, 0.7))};
  std::unique_ptr<Scene> scene;
  std::vector<InstanceId> instances;
  std::vector<PlacedShape> placed;
  size_t triangles = 0;
  std::string error;

  // Every other instance is dynamic unless allStatic.
  BenchmarkScene(std::unique_ptr<RayBackend> backend, bool allStatic) {
    scene = std::make_unique<Scene>(std::move(backend));
    std::vector<MeshId> meshes;
    for (const Shape& s : shapes) {
      const MeshData& m = *s.mesh;
      auto id =
          scene->addMesh(m.positions.data(), m.vertexCount(), m.indices.data(), m.triangleCount());
      if (!id) {
        error = id.status().message();
        return;
      }
      meshes.push_back(id.value());
    }
    Pcg32 rng(77);
    for (int i = 0; i < kInstances; ++i) {
      const size_t k = rng.next() % shapes.size();
      const Mat4 m = randomAffine(rng, uniformInBox(rng, 0.8 * kLo, 0.8 * kHi), 0.6, 2.0, 0.3);
      const bool dynamic = !allStatic && i % 2 != 0;
      auto id = scene->addInstance(meshes[k], m, dynamic ? uint32_t(kInstanceDynamic) : 0u);
      if (!id) continue;
      instances.push_back(id.value());
      placed.push_back({&shapes[k], m});
      triangles += shapes[k].mesh->triangleCount();
    }
    if (Status s = scene->commit(); !s) error = s.message();
  }
};

#if CINETRACK_HAS_VULKAN
// One device for every benchmark of the run, created on first use.
Result<std::shared_ptr<VulkanContext>> benchmarkVulkanContext() {
  static const Result<std::shared_ptr<VulkanContext>> context = [] {
    VulkanContextOptions options;
    options.acceptCpuDevice = true;
    return VulkanContext::create(options);
  }();
  return context;
}
#endif

std::unique_ptr<RayBackend> makeBackend(bool vulkan, std::string& error) {
  if (!vulkan) {
    auto embree = EmbreeRayBackend::create(0);
    if (!embree) error = embree.status().message();
    return embree ? std::unique_ptr<RayBackend>(std::move(embree).value()) : nullptr;
  }
#if CINETRACK_HAS_VULKAN
  auto context = benchmarkVulkanContext();
  if (!context) {
    error = "no Vulkan ray-tracing device: " + context.status().message();
    return nullptr;
  }
  auto backend = VulkanRayBackend::create(context.value());
  if (!backend) error = backend.status().message();
  return backend ? std::unique_ptr<RayBackend>(std::move(backend).value()) : nullptr;
#else
  error = "built without the Vulkan backend (CINETRACK_WITH_VULKAN=OFF)";
  return nullptr;
#endif
}

// The benchmark scene on the chosen backend, or nothing after skipping the benchmark
// with the reason.
std::optional<BenchmarkScene> sceneOrSkip(benchmark::State& state, bool vulkan,
                                          bool allStatic = false) {
  std::string error;
  auto backend = makeBackend(vulkan, error);
  if (!backend) {
    state.SkipWithError(error.c_str());
    return std::nullopt;
  }
  std::optional<BenchmarkScene> bench(std::in_place, std::move(backend), allStatic);
  if (!bench->error.empty()) {
    state.SkipWithError(bench->error.c_str());
    return std::nullopt;
  }
  return bench;
}

void classify(benchmark::State& state, bool vulkan, bool allStatic) {
  auto bench = sceneOrSkip(state, vulkan, allStatic);
  if (!bench) return;
  Pcg32 rng(5);
  const auto rays =
      randomRays(rng, static_cast<size_t>(state.range(0)), kLo, kHi, bench->placed, 0.33);
  std::vector<RayClass> classes(rays.size());
  const RaySnapshotPtr snapshot = bench->scene->snapshot()->rays;
  snapshot->classify(rays.data(), rays.size(), kEpsilon, classes.data());  // warm-up
  for (auto _ : state) {
    snapshot->classify(rays.data(), rays.size(), kEpsilon, classes.data());
    benchmark::DoNotOptimize(classes.data());
  }
  size_t hit = 0;
  for (RayClass c : classes) hit += c != RayClass::Visible;
  state.counters["Mrays/s"] = benchmark::Counter(double(rays.size()) * state.iterations() / 1e6,
                                                 benchmark::Counter::kIsRate);
  state.counters["triangles"] = double(bench->triangles);
  state.counters["blocked_share"] = double(hit) / double(rays.size());
}

void commitMovingEverything(benchmark::State& state, bool vulkan) {
  auto bench = sceneOrSkip(state, vulkan);
  if (!bench) return;
  Pcg32 rng(9);
  for (auto _ : state) {
    for (InstanceId id : bench->instances)
      (void)bench->scene->setTransform(
          id, randomAffine(rng, uniformInBox(rng, 0.8 * kLo, 0.8 * kHi), 0.6, 2.0, 0.3));
    if (Status s = bench->scene->commit(); !s) {
      state.SkipWithError(s.message().c_str());
      return;
    }
  }
}

#if CINETRACK_HAS_VULKAN
// One plan's evaluation request on the box maze, as the planner would make it: the
// target walks along +x through the middle of a cell at 1.4 m/s, the camera starts 4 m
// behind it and 2 m up and goes to a viewpoint behind where the target will be.
EvaluationRequest mazeRequest(const PlannerConfig& config, const TrackSet& tracks) {
  EvaluationRequest r = EvaluationRequest::fromConfig(config);
  r.tracks = &tracks;
  r.halfAxisExtents = tracks.halfAxisExtents(config.tracks.steps);
  const Vec3 feet(22.0, 0.0, 22.0), velocity(1.4, 0.0, 0.0);
  const Vec3 centre = feet + config.target.offsetM;
  const Vec3 qStart = feet + Vec3(-4.0, 2.0, 0.3);
  const Vec3 qGoal = centre + velocity * config.tracks.horizonS + Vec3(-3.5, 1.0, 1.5);
  r.transform = AnimationTransform::build(qStart, qGoal, velocity, config.tracks.minExtentM, {});
  for (int k = 0; k <= config.tracks.steps; ++k)
    r.sphereCentres.push_back(centre + velocity * (k * r.dt));
  return r;
}
#endif

// Args: tracks, steps, target samples. The GPU evaluator (the whole plan in shaders) on
// the Vulkan snapshot against the CPU evaluator on the Embree snapshot of the same
// commit, and the CPU evaluator casting through the Vulkan backend's classify (the same
// rays on the same device, one classify call per track). Best of the iterations of
// each, timed alternately; the first call of each, which uploads the track set, is left
// out.
void EvaluatorPlanTime(benchmark::State& state) {
#if CINETRACK_HAS_VULKAN
  auto context = benchmarkVulkanContext();
  if (!context) {
    state.SkipWithError(("no Vulkan ray-tracing device: " + context.status().message()).c_str());
    return;
  }
  auto embree = EmbreeRayBackend::create(0);
  auto vulkan = VulkanRayBackend::create(context.value());
  if (!embree || !vulkan) {
    state.SkipWithError((embree ? vulkan.status().message() : embree.status().message()).c_str());
    return;
  }
  Scene scene(
      std::make_unique<MirroredRayBackend>(std::move(embree).value(), std::move(vulkan).value()));
  const size_t boxes = addBoxMaze(scene, 12, 4.0, 7);
  if (Status s = scene.commit(); !s) {
    state.SkipWithError(s.message().c_str());
    return;
  }
  const SceneSnapshotPtr snapshot = scene.snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());

  PlannerConfig config;
  config.tracks.count = static_cast<int>(state.range(0));
  config.tracks.steps = static_cast<int>(state.range(1));
  config.target.samples = static_cast<int>(state.range(2));
  const TrackSet tracks =
      TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  const EvaluationRequest request = mazeRequest(config, tracks);
  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;

  using Clock = std::chrono::steady_clock;
  struct Timed {
    double bestMs = 1e300;
    std::optional<EvaluationResult> result;
  };
  auto timeOnce = [&](TrackEvaluator& evaluator, const RaySnapshot& rays, Timed& timed) {
    const auto started = Clock::now();
    auto result = evaluator.evaluate(rays, request);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - started).count();
    if (!result) {
      state.SkipWithError(result.status().message().c_str());
      return false;
    }
    timed.bestMs = std::min(timed.bestMs, ms);
    timed.result = std::move(result).value();
    return true;
  };
  Timed gpuTime, cpuTime, cpuOnVulkanTime;
  Timed warmUp;
  if (!timeOnce(gpu, mirrored.secondary(), warmUp) || !timeOnce(cpu, mirrored.primary(), warmUp))
    return;
  for (auto _ : state) {
    if (!timeOnce(gpu, mirrored.secondary(), gpuTime) ||
        !timeOnce(cpu, mirrored.primary(), cpuTime) ||
        !timeOnce(cpu, mirrored.secondary(), cpuOnVulkanTime))
      return;
  }
  const double rays = double(config.tracks.count) * config.tracks.steps * request.raysPerStep();
  state.counters["tracks"] = config.tracks.count;
  state.counters["steps"] = config.tracks.steps;
  state.counters["samples"] = config.target.samples;
  state.counters["triangles"] = double(12 * boxes);
  state.counters["rays"] = rays;
  state.counters["gpu_ms"] = gpuTime.bestMs;
  state.counters["cpu_ms"] = cpuTime.bestMs;
  state.counters["cpu_on_vulkan_ms"] = cpuOnVulkanTime.bestMs;
  state.counters["gpu_Mrays_per_s"] = rays / (gpuTime.bestMs * 1e3);
  state.counters["cpu_Mrays_per_s"] = rays / (cpuTime.bestMs * 1e3);
  state.counters["cpu_over_gpu"] = cpuTime.bestMs / gpuTime.bestMs;
  state.counters["same_choice"] = gpuTime.result->bestTrack == cpuTime.result->bestTrack;
#else
  state.SkipWithError("built without the Vulkan backend (CINETRACK_WITH_VULKAN=OFF)");
#endif
}

BENCHMARK_CAPTURE(classify, vulkan, true, false)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(classify, embree, false, false)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// The same scene with every instance static: no moving occluder, so no tie window to
// trace behind Vulkan's tie-free hits away from their edges.
BENCHMARK_CAPTURE(classify, vulkan_static, true, true)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(classify, embree_static, false, true)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(commitMovingEverything, vulkan, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(commitMovingEverything, embree, false)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// The parity tests' CI size, a mid size and the defaults (2400 x 100 x 20).
BENCHMARK(EvaluatorPlanTime)
    ->Args({320, 10, 8})
    ->Args({800, 50, 20})
    ->Args({2400, 100, 20})
    ->ArgNames({"tracks", "steps", "samples"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->UseRealTime();

}  // namespace
}  // namespace cinetrack::test

BENCHMARK_MAIN();
