// Throughput of the Vulkan ray backend's classify(), against Embree on the same scene and
// rays: a random scene of about 10 k triangles (50 instances of five closed shapes under
// random affine transforms, mirrors included) and batches of 1 M random rays, a third of
// them starting inside a shape. Counters: Mrays/s. Also the cost of one commit that
// moves every instance (a top-level refit on Vulkan). Skips when no Vulkan ray-tracing
// device exists.
//
//   build/release/tests/benchmark/vulkan_classification_benchmark --benchmark_min_time=2s

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/RandomScenes.h"

#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanRayBackend.h"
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

  explicit BenchmarkScene(std::unique_ptr<RayBackend> backend) {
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
      auto id = scene->addInstance(meshes[k], m, i % 2 ? uint32_t(kInstanceDynamic) : 0u);
      if (!id) continue;
      instances.push_back(id.value());
      placed.push_back({&shapes[k], m});
      triangles += shapes[k].mesh->triangleCount();
    }
    if (Status s = scene->commit(); !s) error = s.message();
  }
};

std::unique_ptr<RayBackend> makeBackend(bool vulkan, std::string& error) {
  if (!vulkan) {
    auto embree = EmbreeRayBackend::create(0);
    if (!embree) error = embree.status().message();
    return embree ? std::unique_ptr<RayBackend>(std::move(embree).value()) : nullptr;
  }
#if CINETRACK_HAS_VULKAN
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  auto context = VulkanContext::create(options);
  if (!context) {
    error = context.status().message();
    return nullptr;
  }
  auto backend = VulkanRayBackend::create(context.value());
  if (!backend) error = backend.status().message();
  return backend ? std::unique_ptr<RayBackend>(std::move(backend).value()) : nullptr;
#else
  error = "built without the Vulkan backend";
  return nullptr;
#endif
}

void classify(benchmark::State& state, bool vulkan) {
  std::string error;
  auto backend = makeBackend(vulkan, error);
  if (!backend) {
    state.SkipWithError(error.c_str());
    return;
  }
  BenchmarkScene bench(std::move(backend));
  if (!bench.error.empty()) {
    state.SkipWithError(bench.error.c_str());
    return;
  }
  Pcg32 rng(5);
  const auto rays =
      randomRays(rng, static_cast<size_t>(state.range(0)), kLo, kHi, bench.placed, 0.33);
  std::vector<RayClass> classes(rays.size());
  const RaySnapshotPtr snapshot = bench.scene->snapshot()->rays;
  snapshot->classify(rays.data(), rays.size(), kEpsilon, classes.data());  // warm-up
  for (auto _ : state) {
    snapshot->classify(rays.data(), rays.size(), kEpsilon, classes.data());
    benchmark::DoNotOptimize(classes.data());
  }
  size_t hit = 0;
  for (RayClass c : classes) hit += c != RayClass::Visible;
  state.counters["Mrays/s"] = benchmark::Counter(double(rays.size()) * state.iterations() / 1e6,
                                                 benchmark::Counter::kIsRate);
  state.counters["triangles"] = double(bench.triangles);
  state.counters["blocked_share"] = double(hit) / double(rays.size());
}

void commitMovingEverything(benchmark::State& state, bool vulkan) {
  std::string error;
  auto backend = makeBackend(vulkan, error);
  if (!backend) {
    state.SkipWithError(error.c_str());
    return;
  }
  BenchmarkScene bench(std::move(backend));
  if (!bench.error.empty()) {
    state.SkipWithError(bench.error.c_str());
    return;
  }
  Pcg32 rng(9);
  for (auto _ : state) {
    for (InstanceId id : bench.instances)
      (void)bench.scene->setTransform(
          id, randomAffine(rng, uniformInBox(rng, 0.8 * kLo, 0.8 * kHi), 0.6, 2.0, 0.3));
    if (Status s = bench.scene->commit(); !s) {
      state.SkipWithError(s.message().c_str());
      return;
    }
  }
}

BENCHMARK_CAPTURE(classify, vulkan, true)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(classify, embree, false)
    ->Arg(1 << 20)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(commitMovingEverything, vulkan, true)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(commitMovingEverything, embree, false)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace cinetrack::test

BENCHMARK_MAIN();
