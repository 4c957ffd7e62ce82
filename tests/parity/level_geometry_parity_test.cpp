// SPDX-License-Identifier: MIT
// Classification parity on level geometry as games build it: the four shipped scene
// files exactly as they are (walls standing on floors face on face, ceilings on walls)
// and the modular kit (floor tiles side by side, wall modules end to end across the
// tiles' seams, duplicated modules, a slab coplanar with the floor, stacked crates, a
// staircase of boxes). Rays are drawn the way the planner casts them (camera points
// around the target's path, a share of them inside the floor and the walls, towards the
// target sphere) and between random points of the level. Under the tie rule
// (docs/ARCHITECTURE.md, "When surfaces meet") Vulkan agrees with Embree on at least
// 99.999 % of them, every disagreement is one the brute-force reference names
// degenerate, and on a sample Embree agrees with the reference the same way.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/parity/VulkanEvaluatorFixtures.h"
#include "tests/support/LockstepScenes.h"
#include "tests/support/MirroredRayBackend.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/VulkanTestContext.h"

namespace cinetrack::test {
namespace {

#if CINETRACK_VULKAN_PARITY_TESTS

constexpr float kEpsilon = 1e-4f;  // the planner's default ray epsilon
constexpr size_t kRaysPerScene = 240000;
constexpr size_t kReferenceSample = 20000;
constexpr double kMinAgreement = 0.99999;

Vec3 uniformIn(Pcg32& rng, const Vec3& lo, const Vec3& hi) {
  return Vec3(lo.x() + (hi.x() - lo.x()) * rng.nextDouble(),
              lo.y() + (hi.y() - lo.y()) * rng.nextDouble(),
              lo.z() + (hi.z() - lo.z()) * rng.nextDouble());
}

// A point of the path, uniformly along a random segment.
Vec3 pathPoint(Pcg32& rng, const std::vector<Vec3>& path) {
  const size_t i = rng.next() % (path.size() - 1);
  return path[i] + rng.nextDouble() * (path[i + 1] - path[i]);
}

std::vector<RayQuery> levelRays(Pcg32& rng, const std::vector<Vec3>& path, size_t count) {
  Vec3 lo = path.front(), hi = path.front();
  for (const Vec3& p : path) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo += Vec3(-6, -0.6, -6);
  hi += Vec3(6, 4.0, 6);
  std::vector<RayQuery> rays;
  rays.reserve(count);
  const Vec3 targetOffset(0, 1.2, 0);
  while (rays.size() < count) {
    const Vec3 feet = pathPoint(rng, path);
    const Vec3 target =
        feet + targetOffset + uniformIn(rng, Vec3::Constant(-0.4), Vec3::Constant(0.4));
    Vec3 from, to = target;
    switch (rays.size() % 4) {
      case 0:  // a camera point around the target, towards it
        from = feet + uniformIn(rng, Vec3(-5, -0.6, -5), Vec3(5, 3.5, 5));
        break;
      case 1:  // a camera point inside the floor slab, towards the target
        from = feet + uniformIn(rng, Vec3(-5, -0.45, -5), Vec3(5, -0.05, 5));
        break;
      case 2:  // between two points of the level
        from = uniformIn(rng, lo, hi);
        to = uniformIn(rng, lo, hi);
        break;
      default:  // level with the walls and the floor: along modules, through seams
        from = uniformIn(rng, lo, hi);
        from.y() = -0.5 + 3.6 * rng.nextDouble();
        to = uniformIn(rng, lo, hi);
        to.y() = from.y() + 0.3 * (rng.nextDouble() - 0.5);
        break;
    }
    rays.push_back(ray(from, to));
  }
  return rays;
}

struct Tally {
  size_t rays = 0, agree = 0, degenerate = 0, clean = 0;
  std::array<size_t, 3> classes{};
};

// The disputed rays of a and b, judged by the reference; a failure names the clean ones.
void judge(const BruteForceRaySnapshot& reference, const std::vector<RayQuery>& rays,
           const std::vector<RayClass>& a, const std::vector<RayClass>& b, const char* aName,
           const char* bName, const std::string& scene, Tally& tally) {
  std::vector<RayQuery> disputed;
  std::vector<size_t> index;
  tally.rays += rays.size();
  for (size_t i = 0; i < rays.size(); ++i) {
    ++tally.classes[static_cast<int>(b[i])];
    if (a[i] == b[i]) {
      ++tally.agree;
      continue;
    }
    disputed.push_back(rays[i]);
    index.push_back(i);
  }
  if (disputed.empty()) return;
  std::vector<RayClass> expected(disputed.size());
  std::vector<uint8_t> degenerate(disputed.size());
  reference.classifyWithDegeneracy(disputed.data(), disputed.size(), kEpsilon, expected.data(),
                                   degenerate.data());
  for (size_t k = 0; k < disputed.size(); ++k) {
    if (degenerate[k]) {
      ++tally.degenerate;
      continue;
    }
    ++tally.clean;
    const RayQuery& r = disputed[k];
    if (tally.clean <= 10)
      ADD_FAILURE() << scene << ": ray " << index[k] << " from (" << r.origin[0] << ", "
                    << r.origin[1] << ", " << r.origin[2] << ") to (" << r.target[0] << ", "
                    << r.target[1] << ", " << r.target[2] << "): " << aName << " "
                    << rayClassName(a[index[k]]) << ", " << bName << " "
                    << rayClassName(b[index[k]]) << ", reference " << rayClassName(expected[k])
                    << ", not degenerate";
  }
}

class LevelGeometryParity : public ::testing::TestWithParam<const char*> {};

TEST_P(LevelGeometryParity, VulkanAgreesWithEmbreeAndTheReference) {
  std::string whyNot;
  std::shared_ptr<VulkanContext> context = testVulkanContext(&whyNot);
  if (!context) GTEST_SKIP() << "no Vulkan ray-tracing device: " << whyNot;
  const std::string file = GetParam();
  auto loaded = loadMirroredScene(file, context);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
  const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  const BruteForceRaySnapshot& reference = *loaded.value().reference;

  Pcg32 rng(20261224);
  const std::vector<RayQuery> rays = levelRays(rng, loaded.value().waypoints, kRaysPerScene);
  std::vector<RayClass> embree(rays.size()), vulkan(rays.size());
  mirrored.primary().classify(rays.data(), rays.size(), kEpsilon, embree.data());
  const Status s =
      mirrored.secondary().classifyChecked(rays.data(), rays.size(), kEpsilon, vulkan.data());
  ASSERT_TRUE(s.isOk()) << s.message();

  Tally gpu;
  judge(reference, rays, vulkan, embree, "vulkan", "embree", file, gpu);
  std::printf(
      "[level parity] %-18s vulkan/embree: %zu rays, visible %.1f%% occluded %.1f%% collided "
      "%.1f%%, agree %.4f%%, %zu disagree (%zu degenerate)\n",
      file.c_str(), gpu.rays, 100.0 * gpu.classes[0] / gpu.rays, 100.0 * gpu.classes[1] / gpu.rays,
      100.0 * gpu.classes[2] / gpu.rays, 100.0 * gpu.agree / gpu.rays, gpu.rays - gpu.agree,
      gpu.degenerate);
  EXPECT_EQ(gpu.clean, 0u);
  EXPECT_GE(double(gpu.agree) / gpu.rays, kMinAgreement);
  // The rays must reach inside geometry, where the ties are, and behind it (the dynamic
  // scene is mostly open ground).
  EXPECT_GE(double(gpu.classes[static_cast<int>(RayClass::Collided)]) / gpu.rays, 0.10);
  EXPECT_GE(double(gpu.classes[static_cast<int>(RayClass::Occluded)]) / gpu.rays, 0.05);

  // Embree against the reference itself, on a sample.
  const std::vector<RayQuery> sample(rays.begin(), rays.begin() + kReferenceSample);
  std::vector<RayClass> expected(sample.size());
  reference.classify(sample.data(), sample.size(), kEpsilon, expected.data());
  const std::vector<RayClass> embreeSample(embree.begin(), embree.begin() + kReferenceSample);
  Tally cpu;
  judge(reference, sample, embreeSample, expected, "embree", "reference", file, cpu);
  std::printf("[level parity] %-18s embree/reference: %zu rays, %zu disagree (%zu degenerate)\n",
              file.c_str(), cpu.rays, cpu.rays - cpu.agree, cpu.degenerate);
  EXPECT_EQ(cpu.clean, 0u);
  EXPECT_GE(double(cpu.agree) / cpu.rays, kMinAgreement);
}

INSTANTIATE_TEST_SUITE_P(SceneFiles, LevelGeometryParity,
                         ::testing::Values("toy_maze.json", "columns_gate.json", "spheres.json",
                                           "dynamic.json", "modular_kit.json"),
                         [](const auto& info) {
                           std::string name = info.param;
                           name = name.substr(0, name.find('.'));
                           name.erase(std::remove(name.begin(), name.end(), '_'), name.end());
                           return name;
                         });

#else

TEST(LevelGeometryParity, VulkanAgreesWithEmbreeAndTheReference) {
  GTEST_SKIP() << "built without the Vulkan backend or the samples' scene loader";
}

#endif

}  // namespace
}  // namespace cinetrack::test
