// SPDX-License-Identifier: MIT
// Throughput of the Embree backend on the planner's ray pattern (docs/DESIGN.md#performance): one
// plan is 2400 tracks x 100 steps x 20 rays = 4.8 M rays, each from a camera point 2 to
// 8 m from the 0.4 m target sphere to one of the fixed Fibonacci points on it, in the
// order the CPU evaluator issues them (track, then step, then sample). The scene is a
// maze of a few hundred boxes. Also: moving 100 dynamic instances and committing.
//
//   build-embree/tests/benchmark/ray_classification_benchmark --benchmark_repetitions=5
//       --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/config/PlannerConfig.h"
#include "sdk/math/FibonacciSphere.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {
namespace {

constexpr int kTracks = 2400;
constexpr int kSteps = 100;
constexpr int kSamples = 20;
constexpr double kHorizon = 5.0;
constexpr double kTargetRadius = 0.4;
constexpr float kEpsilon = 1e-4f;
constexpr int kMazeCells = 16;
constexpr double kMazeCellSize = 3.0;

// The planner's rays for one plan: the target walks 7 m through the maze over the
// horizon; tracks run from a camera behind it to the default first viewpoint
// (4 m, 20 degrees up, 30 degrees to the right) at the horizon's end.
std::vector<RayQuery> planRays() {
  const Vec3 walkStart(kMazeCells / 2 * kMazeCellSize + 1.5, 0.0,
                       kMazeCells / 2 * kMazeCellSize + 1.5);
  const Vec3 velocity(1.4, 0.0, 0.0);
  const Vec3 offset(0.0, 1.2, 0.0);
  auto centreAt = [&](double t) { return walkStart + t * velocity + offset; };

  const Vec3 heading = velocity.normalized();
  const Vec3 right = heading.cross(kWorldUp).normalized();
  const double elevation = 20.0 * M_PI / 180.0, azimuth = 30.0 * M_PI / 180.0;
  const Vec3 behindRight = -std::cos(azimuth) * heading + std::sin(azimuth) * right;
  const Vec3 qStart = centreAt(0.0) - 4.0 * heading + Vec3(0.0, 1.0, 0.0);
  const Vec3 qGoal = centreAt(kHorizon) +
                     4.0 * (std::cos(elevation) * behindRight + std::sin(elevation) * kWorldUp);
  const AnimationTransform transform =
      AnimationTransform::build(qStart, qGoal, heading, 1.0, HalfAxisScales{});
  const TrackSet tracks = TrackSet::sample(kTracks, 5.0, 1);
  const std::vector<Vec3> samples = fibonacciSphere(kSamples);

  std::vector<RayQuery> rays;
  rays.reserve(size_t(kTracks) * kSteps * kSamples);
  for (int track = 0; track < kTracks; ++track)
    for (int k = 1; k <= kSteps; ++k) {
      const Vec3 centre = centreAt(kHorizon * k / kSteps);
      Vec3 camera = transform.toWorld(tracks[track].position(double(k) / kSteps));
      // Keep cameras in the planner's distance range so every ray is a realistic one.
      const Vec3 away = camera - centre;
      const double distance = away.norm();
      if (distance < 2.0 || distance > 8.0)
        camera = centre + std::clamp(distance, 2.0, 8.0) / distance * away;
      for (const Vec3& s : samples) {
        const Vec3 target = centre + kTargetRadius * s;
        rays.push_back({{float(camera.x()), float(camera.y()), float(camera.z())},
                        {float(target.x()), float(target.y()), float(target.z())}});
      }
    }
  return rays;
}

const std::vector<RayQuery>& sharedPlanRays() {
  static const std::vector<RayQuery> rays = planRays();
  return rays;
}

// A maze scene on its own Embree backend, plus extra static detail (UV spheres in the
// cells) to reach a given triangle count.
struct MazeWorld {
  EmbreeRayBackend* embree = nullptr;
  std::unique_ptr<Scene> scene;
  std::vector<InstanceId> crates;  // dynamic boxes
  size_t triangles = 0;
};

std::unique_ptr<MazeWorld> makeWorld(int threads, size_t detailTriangles, int crateCount) {
  auto world = std::make_unique<MazeWorld>();
  auto created = EmbreeRayBackend::create(threads);
  if (!created) return nullptr;
  world->embree = created.value().get();
  world->scene = std::make_unique<Scene>(std::move(created).value());
  Scene& scene = *world->scene;
  world->triangles = 12 * addBoxMaze(scene, kMazeCells, kMazeCellSize, 7);

  Pcg32 rng(3);
  const double extent = kMazeCells * kMazeCellSize;
  if (detailTriangles > 0) {
    constexpr int kSpheres = 64;
    // 2 * slices * (stacks - 1) triangles per sphere, with stacks = slices / 2.
    const int slices = std::max(8, int(std::sqrt(double(detailTriangles) / kSpheres)));
    const MeshData sphere = makeUvSphere(0.5, slices, slices / 2);
    const auto mesh = scene.addMesh(sphere.positions.data(), sphere.vertexCount(),
                                    sphere.indices.data(), sphere.triangleCount());
    for (int i = 0; i < kSpheres && mesh; ++i) {
      Mat4 m = Mat4::Identity();
      m.topRightCorner<3, 1>() = uniformInBox(rng, Vec3(0, 0.5, 0), Vec3(extent, 2.0, extent));
      if (scene.addInstance(mesh.value(), m, 0)) world->triangles += sphere.triangleCount();
    }
  }
  const MeshData crate = makeBox(Vec3(0.4, 0.4, 0.4));
  const auto crateMesh = scene.addMesh(crate.positions.data(), crate.vertexCount(),
                                       crate.indices.data(), crate.triangleCount());
  for (int i = 0; i < crateCount && crateMesh; ++i) {
    Mat4 m = Mat4::Identity();
    m.topRightCorner<3, 1>() = uniformInBox(rng, Vec3(0, 0.4, 0), Vec3(extent, 0.4, extent));
    auto id = scene.addInstance(crateMesh.value(), m, kInstanceDynamic);
    if (id) {
      world->crates.push_back(id.value());
      world->triangles += 12;
    }
  }
  if (!scene.commit()) return nullptr;
  return world;
}

const char* modeName(EmbreeTraceMode mode) {
  switch (mode) {
    case EmbreeTraceMode::Packets16:
      return "packets16";
    case EmbreeTraceMode::SingleRays:
      return "single";
  }
  return "?";
}

void classifyPlan(benchmark::State& state, EmbreeTraceMode mode, int threads,
                  size_t detailTriangles) {
  const std::vector<RayQuery>& rays = sharedPlanRays();
  // Google Benchmark calls this several times per benchmark; the 1M-triangle build alone
  // takes a second, so worlds are built once per configuration.
  static std::map<std::pair<int, size_t>, std::unique_ptr<MazeWorld>> worlds;
  auto& world = worlds[{threads, detailTriangles}];
  if (!world) world = makeWorld(threads, detailTriangles, 8);
  if (!world) {
    state.SkipWithError("could not build the scene");
    return;
  }
  world->embree->setTraceMode(mode);
  if (!world->scene->commit()) {
    state.SkipWithError("commit failed");
    return;
  }
  const RaySnapshotPtr snapshot = world->scene->snapshot()->rays;
  std::vector<RayClass> classes(rays.size());
  for (auto _ : state) {
    snapshot->classify(rays.data(), rays.size(), kEpsilon, classes.data());
    benchmark::DoNotOptimize(classes.data());
    benchmark::ClobberMemory();
  }
  std::array<size_t, 3> counts{};
  for (RayClass c : classes) ++counts[static_cast<int>(c)];
  state.counters["Mrays/s"] =
      benchmark::Counter(double(rays.size()) / 1e6, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["triangles"] = double(world->triangles);
  state.counters["threads"] = world->embree->threadCount();
  state.counters["occluded"] = double(counts[1]) / double(rays.size());
  state.counters["collided"] = double(counts[2]) / double(rays.size());
  // The static triangles traced without the tie rule's filter (sdk/ray/TieFreeTriangles.h).
  state.counters["tie_free"] = double(world->embree->staticTieFreeTriangleCount());
}

// Host frame: move every dynamic instance, commit. The static maze must not be rebuilt.
// withVelocities: also hand over each instance's velocity and build the 12 motion slices
// of the commit (ct_scene_set_instance_velocity), what a frame that launches a plan pays;
// the other frames of a 60 Hz host with 4 Hz plans pay the plain commit.
void moveAndCommit(benchmark::State& state, int instances, bool withVelocities) {
  auto world = makeWorld(2, 0, instances);
  if (!world) {
    state.SkipWithError("could not build the scene");
    return;
  }
  const uint64_t staticBuilds = world->embree->staticSceneBuildCount();
  double phase = 0.0;
  for (auto _ : state) {
    phase += 0.01;
    for (size_t i = 0; i < world->crates.size(); ++i) {
      Mat4 m = Mat4::Identity();
      m.topRightCorner<3, 1>() =
          Vec3(3.0 * (i % 16) + std::sin(phase + i), 0.4, 3.0 * (i / 16) + 1.5);
      if (!world->scene->setTransform(world->crates[i], m))
        state.SkipWithError("setTransform failed");
      if (withVelocities && !world->scene->setVelocity(
                                world->crates[i], Vec3(std::cos(phase + i), 0, 0), Vec3(0, 0.5, 0)))
        state.SkipWithError("setVelocity failed");
    }
    if (!world->scene->commit()) state.SkipWithError("commit failed");
    if (withVelocities) {
      auto slices = world->scene->motionSlices(*world->scene->snapshot(),
                                               PlannerConfig{}.prediction.movingMarginM);
      if (!slices || slices.value().size() != static_cast<size_t>(kMotionSlices))
        state.SkipWithError("no motion slices");
    }
  }
  if (world->embree->staticSceneBuildCount() != staticBuilds)
    state.SkipWithError("static scene was rebuilt");
  state.counters["instances"] = instances;
  state.counters["motion_slices"] = withVelocities ? kMotionSlices : 0;
}

// A host moving a static instance: the commit rebuilds the baked static scene, what a
// level edit or a streamed-in tile costs (the Embree build, and the marking of the
// triangles that can skip the tie rule, sdk/ray/TieFreeTriangles.h).
void rebuildStatic(benchmark::State& state, size_t detailTriangles) {
  auto world = makeWorld(2, detailTriangles, 0);
  if (!world) {
    state.SkipWithError("could not build the scene");
    return;
  }
  const MeshData box = makeBox(Vec3(0.3, 0.3, 0.3));
  const auto mesh = world->scene->addMesh(box.positions.data(), box.vertexCount(),
                                          box.indices.data(), box.triangleCount());
  Mat4 m = Mat4::Identity();
  m.topRightCorner<3, 1>() = Vec3(1, 0.3, 1);
  if (!mesh) {
    state.SkipWithError("could not add the box mesh");
    return;
  }
  const auto moved = world->scene->addInstance(mesh.value(), m, 0);
  if (!moved || !world->scene->commit()) {
    state.SkipWithError("could not add the static box");
    return;
  }
  const uint64_t before = world->embree->staticSceneBuildCount();
  double x = 1.0;
  for (auto _ : state) {
    x = x > 2.0 ? 1.0 : x + 0.1;
    m.topRightCorner<3, 1>() = Vec3(x, 0.3, 1);
    if (!world->scene->setTransform(moved.value(), m) || !world->scene->commit())
      state.SkipWithError("commit failed");
  }
  state.counters["static_builds"] =
      double(world->embree->staticSceneBuildCount() - before) / double(state.iterations());
  state.counters["triangles"] = double(world->triangles + box.triangleCount());
}

void registerAll() {
  for (EmbreeTraceMode mode : {EmbreeTraceMode::Packets16, EmbreeTraceMode::SingleRays})
    for (int threads : {1, 2}) {
      const std::string name =
          std::string("Plan4.8M/maze/") + modeName(mode) + "/threads:" + std::to_string(threads);
      benchmark::RegisterBenchmark(name.c_str(), classifyPlan, mode, threads, size_t(0))
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  for (size_t detail : {size_t(100000), size_t(1000000)}) {
    const std::string name =
        "Plan4.8M/maze+" + std::to_string(detail / 1000) + "k/packets16/threads:2";
    benchmark::RegisterBenchmark(name.c_str(), classifyPlan, EmbreeTraceMode::Packets16, 2, detail)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  for (size_t detail : {size_t(0), size_t(100000), size_t(1000000)}) {
    const std::string name = "StaticRebuild/maze+" + std::to_string(detail / 1000) + "k";
    benchmark::RegisterBenchmark(name.c_str(), rebuildStatic, detail)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  for (bool withVelocities : {false, true})
    for (int instances : {10, 100, 1000})
      benchmark::RegisterBenchmark(
          ((withVelocities ? "MoveDynamicCommitAndSlice/" : "MoveDynamicAndCommit/") +
           std::to_string(instances))
              .c_str(),
          moveAndCommit, instances, withVelocities)
          ->Unit(benchmark::kMicrosecond)
          ->UseRealTime();
}

}  // namespace
}  // namespace cinetrack::test

int main(int argc, char** argv) {
  cinetrack::test::registerAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
