// SPDX-License-Identifier: MIT
// The camera's radius (evaluation.camera_radius_m, sdk/ray/CameraClearance.h) on the four
// shipped scenes: each played through the tracker in sync mode with the default config,
// and each frame's shown camera measured against every static triangle of the scene, by
// brute force over the triangles (the SDK's point-triangle distance, unit-tested on its
// own, independent of every ray the tracker casts). The camera must never come closer to a static
// surface than the radius. The closest approach to moving instances, which the plans only predict,
// is printed for docs/CONFIG.md.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "sdk/prediction/CapsuleTriangle.h"
#include "tests/samples/SyncRun.h"

namespace ctsamples {
namespace {

using Triangle = std::array<Eigen::Vector3d, 3>;

// Default camera radius, metres (PlannerConfig's evaluation.cameraRadiusM).
constexpr double kDefaultRadiusM = 0.2;
// What float rounding of the camera point and of the rays' ends may take off the radius.
constexpr double kRoundingM = 1e-4;

double distanceToBox(const Eigen::Vector3d& p, const Aabb& box) {
  return (p.cwiseMax(box.min).cwiseMin(box.max) - p).norm();
}

// The distance from p to the nearest triangle of the instances for which pick(instance)
// holds, skipping an instance whose bounds lie farther than the best found.
template <typename Pick>
double nearestSurface(const SceneGeometry& geometry, const Eigen::Vector3d& p, Pick pick) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < geometry.instances.size(); ++i) {
    if (!pick(geometry.instances[i]) || distanceToBox(p, geometry.worldBounds(i)) >= best) continue;
    for (const Triangle& t : geometry.worldTriangles(i))
      best = std::min(best, (cinetrack::closestOnTriangle(p, t[0], t[1], t[2]) - p).norm());
  }
  return best;
}

struct Approach {
  double staticM = std::numeric_limits<double>::infinity();
  int staticFrame = -1;
  double movingM = std::numeric_limits<double>::infinity();
  int movingFrame = -1;
};

Approach closestApproach(const std::string& name) {
  Approach closest;
  test::runSyncScene(
      name, R"({"threads": {"async": false}})",
      [&](int frame, const ct_camera_pose& pose, const SceneGeometry& geometry) {
        const Eigen::Vector3d camera(pose.position[0], pose.position[1], pose.position[2]);
        const double still = nearestSurface(geometry, camera,
                                            [](const GeometryInstance& g) { return !g.dynamic(); });
        const double moving =
            nearestSurface(geometry, camera, [](const GeometryInstance& g) { return g.dynamic(); });
        if (still < closest.staticM) closest = {still, frame, closest.movingM, closest.movingFrame};
        if (moving < closest.movingM) {
          closest.movingM = moving;
          closest.movingFrame = frame;
        }
      });
  std::printf("%s: closest to static geometry %.4f m (frame %d), to moving %.4f m (frame %d)\n",
              name.c_str(), closest.staticM, closest.staticFrame, closest.movingM,
              closest.movingFrame);
  return closest;
}

void expectRadiusKept(const std::string& name) {
  const Approach closest = closestApproach(name);
  ASSERT_GE(closest.staticFrame, 0) << name << ": no frame was measured";
  EXPECT_GE(closest.staticM, kDefaultRadiusM - kRoundingM)
      << name << ": the shown camera came closer than its radius to a static surface at frame "
      << closest.staticFrame;
}

TEST(CameraRadius, ToyMazeKeepsTheRadiusFromStaticSurfaces) {
  expectRadiusKept("toy_maze");
}
TEST(CameraRadius, ColumnsGateKeepsTheRadiusFromStaticSurfaces) {
  expectRadiusKept("columns_gate");
}
TEST(CameraRadius, SpheresKeepTheRadiusFromStaticSurfaces) {
  expectRadiusKept("spheres");
}
TEST(CameraRadius, DynamicKeepsTheRadiusFromStaticSurfaces) {
  expectRadiusKept("dynamic");
}

}  // namespace
}  // namespace ctsamples
