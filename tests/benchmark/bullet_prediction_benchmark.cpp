// SPDX-License-Identifier: MIT
// Cost of one Bullet prediction (docs/DESIGN.md#prediction) over the paper's horizon: 5 s sampled
// at dt 0.05 (100 samples, 600 substeps of 1/120 s), in a maze of a few hundred boxes on
// a floor, with the target walking into and along its walls. docs/BENCHMARKS-bullet.md
// records the figures and the command.
//
//   Steady               the plan-after-plan cost: shapes cached, world rebuilt
//   FirstPrediction      a fresh predictor: every BVH built, then the same prediction
//   OneDynamicMoved      one instance moved since the last plan (a rigid move)

#include <benchmark/benchmark.h>

#include <random>

#include "sdk/prediction/BulletPredictor.h"
#include "tests/support/Shapes.h"

namespace cinetrack {
namespace {

constexpr int kMazeCells = 16;      // per side
constexpr double kCellSize = 2.5;   // m
constexpr double kWallHeight = 2.5;
constexpr double kWallThickness = 0.2;

Mat4 wallTransform(const Vec3& centre, const Vec3& size) {
  Mat4 m = Mat4::Identity();
  m.diagonal().head<3>() = size;  // of a unit cube
  m.topRightCorner<3, 1>() = centre;
  return m;
}

// A maze of wall segments on a grid: every cell gets a wall on its north or east side
// (fixed seed, so every run measures the same scene), plus the outer border. With
// sharedMesh every wall instances one unit cube, as an engine instancing a wall prefab
// would; without, each wall brings its own mesh (and BVH), as a host exporting a level
// as separate meshes would.
SceneSnapshot makeMaze(bool sharedMesh) {
  SceneSnapshot scene;
  MeshId nextMesh = 1;
  InstanceId nextInstance = 1;
  const auto meshFor = [&](const Vec3& halfExtents) {
    const MeshId id = nextMesh++;
    scene.meshes[id] = test::share(test::makeBox(halfExtents));
    return id;
  };
  const double half = 0.5 * kMazeCells * kCellSize;
  const MeshId floor = meshFor(Vec3(half + 5, 0.5, half + 5));
  scene.instances[nextInstance++] = {floor, wallTransform(Vec3(0, -0.5, 0), Vec3::Ones()), 0};

  const MeshId cube = meshFor(Vec3(0.5, 0.5, 0.5));
  const auto addWall = [&](const Vec3& centre, const Vec3& size) {
    const MeshId mesh = sharedMesh ? cube : meshFor(Vec3(0.5, 0.5, 0.5));
    scene.instances[nextInstance++] = {mesh, wallTransform(centre, size), 0};
  };
  std::mt19937 random(2021);
  for (int i = 0; i < kMazeCells; ++i) {
    for (int j = 0; j < kMazeCells; ++j) {
      const double x = -half + (i + 0.5) * kCellSize;
      const double z = -half + (j + 0.5) * kCellSize;
      if (random() % 2 == 0)
        addWall(Vec3(x, 0.5 * kWallHeight, z - 0.5 * kCellSize),
                Vec3(kCellSize, kWallHeight, kWallThickness));
      else
        addWall(Vec3(x + 0.5 * kCellSize, 0.5 * kWallHeight, z),
                Vec3(kWallThickness, kWallHeight, kCellSize));
    }
  }
  for (int i = 0; i < kMazeCells; ++i) {
    const double along = -half + (i + 0.5) * kCellSize;
    addWall(Vec3(along, 0.5 * kWallHeight, -half), Vec3(kCellSize, kWallHeight, kWallThickness));
    addWall(Vec3(along, 0.5 * kWallHeight, half), Vec3(kCellSize, kWallHeight, kWallThickness));
    addWall(Vec3(-half, 0.5 * kWallHeight, along), Vec3(kWallThickness, kWallHeight, kCellSize));
    addWall(Vec3(half, 0.5 * kWallHeight, along), Vec3(kWallThickness, kWallHeight, kCellSize));
  }
  scene.version = 1;
  return scene;
}

// Running diagonally and turning: it hits walls, slides along them and changes cells.
PredictionInput runningThroughTheMaze() {
  PredictionInput in;
  in.t0 = 0.0;
  in.position = Vec3(0.3 * kCellSize, 0, 0.4 * kCellSize);
  in.velocity = Vec3(2.0, 0, 1.0);
  in.desiredVelocity = Vec3(3.0, 0, 1.5);
  in.yawRate = 0.4;
  in.dt = 0.05;
  in.steps = 100;
  return in;
}

void reportScene(benchmark::State& state, const SceneSnapshot& scene) {
  state.counters["instances"] = static_cast<double>(scene.instances.size());
  state.counters["substeps"] = 600;
}

void BM_BulletPrediction_Steady(benchmark::State& state) {
  const SceneSnapshot scene = makeMaze(state.range(0) != 0);
  const PredictionInput in = runningThroughTheMaze();
  BulletPredictor predictor;
  Prediction out;
  if (!predictor.predictInto(in, &scene, out)) {
    state.SkipWithError("prediction failed");
    return;
  }
  for (auto _ : state) {
    Status status = predictor.predictInto(in, &scene, out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.positions.data());
  }
  reportScene(state, scene);
}
BENCHMARK(BM_BulletPrediction_Steady)
    ->ArgName("shared_mesh")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

void BM_BulletPrediction_FirstPrediction(benchmark::State& state) {
  const SceneSnapshot scene = makeMaze(state.range(0) != 0);
  const PredictionInput in = runningThroughTheMaze();
  Prediction out;
  for (auto _ : state) {
    BulletPredictor predictor;
    Status status = predictor.predictInto(in, &scene, out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.positions.data());
  }
  reportScene(state, scene);
}
BENCHMARK(BM_BulletPrediction_FirstPrediction)
    ->ArgName("shared_mesh")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

void BM_BulletPrediction_OneDynamicMoved(benchmark::State& state) {
  SceneSnapshot scene = makeMaze(true);
  const PredictionInput in = runningThroughTheMaze();
  BulletPredictor predictor;
  Prediction out;
  InstanceRecord& moving = scene.instances.at(10);
  const Mat4 start = moving.transform;
  int frame = 0;
  for (auto _ : state) {
    moving.transform = start;
    moving.transform(1, 3) += 0.01 * (++frame % 2);
    ++scene.version;
    Status status = predictor.predictInto(in, &scene, out);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(out.positions.data());
  }
  reportScene(state, scene);
}
BENCHMARK(BM_BulletPrediction_OneDynamicMoved)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cinetrack

BENCHMARK_MAIN();
