// SPDX-License-Identifier: MIT
// The Vulkan ray backend against Embree, the reference, on random scenes of closed
// meshes under random affine transforms (rotation, non-uniform scale, mirrors), static,
// dynamic and not occluding, through moves (a top-level refit), removals and additions
// (rebuilds) and a mesh removal. docs/DESIGN.md#parity's rule: at least 99.9 % of rays agree and
// every disagreement is degenerate, which the brute-force reference decides for the rays
// in question. Sizes keep the test to a few seconds on lavapipe.

#include <gtest/gtest.h>

#if CINETRACK_HAS_VULKAN

#include <array>
#include <cstdio>
#include <memory>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/LockstepScenes.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/VulkanTestContext.h"

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = 1e-4f;
constexpr size_t kRaysPerPhase = 40000;
const Vec3 kLo = Vec3::Constant(-6.0), kHi = Vec3::Constant(6.0);

// The same edits applied to a Scene over Vulkan, one over Embree and one over the
// brute-force reference (asked only about the rays the other two disagree on).
class TripleScenes : public LockstepScenes {
 public:
  // ready() is false when a backend could not be created (a failure of the test).
  explicit TripleScenes(std::shared_ptr<VulkanContext> context)
      : LockstepScenes(backends(std::move(context))) {}
  bool ready() const { return size() == 3; }

  RaySnapshotPtr vulkanRays() const { return rays(0); }
  RaySnapshotPtr embreeRays() const { return rays(1); }
  std::shared_ptr<const BruteForceRaySnapshot> referenceRays() const {
    return raysAs<BruteForceRaySnapshot>(2);
  }
  VulkanRayBackend& vulkanBackend() { return backendAs<VulkanRayBackend>(0); }

 private:
  static std::vector<std::unique_ptr<RayBackend>> backends(std::shared_ptr<VulkanContext> context) {
    auto vulkan = VulkanRayBackend::create(std::move(context));
    EXPECT_TRUE(vulkan.isOk()) << vulkan.status().message();
    auto embree = EmbreeRayBackend::create(0);
    EXPECT_TRUE(embree.isOk()) << embree.status().message();
    std::vector<std::unique_ptr<RayBackend>> out;
    if (!vulkan || !embree) return out;
    out.push_back(std::move(vulkan).value());
    out.push_back(std::move(embree).value());
    out.push_back(std::make_unique<BruteForceRayBackend>());
    return out;
  }
};

struct ParityReport {
  size_t rays = 0;
  size_t agree = 0;
  size_t disagreeDegenerate = 0;
  size_t disagreeClean = 0;
  std::array<size_t, 3> embreeClasses{};
  // [vulkan][embree] counts of the rays they disagree on.
  std::array<std::array<size_t, 3>, 3> disagreements{};

  double share(size_t n) const { return rays ? double(n) / double(rays) : 0.0; }
};

ParityReport compare(const TripleScenes& scenes, const std::vector<RayQuery>& rays,
                     const char* phase) {
  std::vector<RayClass> vulkan(rays.size()), embree(rays.size());
  const auto& vulkanSnapshot = dynamic_cast<const VulkanRaySnapshot&>(scenes.vulkanRays()->traced());
  const Status s =
      vulkanSnapshot.classifyChecked(rays.data(), rays.size(), kEpsilon, vulkan.data());
  EXPECT_TRUE(s.isOk()) << s.message();
  scenes.embreeRays()->classify(rays.data(), rays.size(), kEpsilon, embree.data());

  ParityReport report;
  report.rays = rays.size();
  std::vector<RayQuery> disputed;
  std::vector<size_t> disputedIndex;
  for (size_t i = 0; i < rays.size(); ++i) {
    ++report.embreeClasses[static_cast<int>(embree[i])];
    if (vulkan[i] == embree[i]) {
      ++report.agree;
    } else {
      ++report.disagreements[static_cast<int>(vulkan[i])][static_cast<int>(embree[i])];
      disputed.push_back(rays[i]);
      disputedIndex.push_back(i);
    }
  }
  if (!disputed.empty()) {
    std::vector<RayClass> reference(disputed.size());
    std::vector<uint8_t> degenerate(disputed.size());
    scenes.referenceRays()->classifyWithDegeneracy(disputed.data(), disputed.size(), kEpsilon,
                                                   reference.data(), degenerate.data());
    int shown = 0;
    for (size_t k = 0; k < disputed.size(); ++k) {
      if (degenerate[k]) {
        ++report.disagreeDegenerate;
        continue;
      }
      ++report.disagreeClean;
      const size_t i = disputedIndex[k];
      const RayQuery& r = rays[i];
      if (shown++ < 10)
        ADD_FAILURE() << phase << ": ray " << i << " from (" << r.origin[0] << ", " << r.origin[1]
                      << ", " << r.origin[2] << ") to (" << r.target[0] << ", " << r.target[1]
                      << ", " << r.target[2] << "): vulkan " << rayClassName(vulkan[i])
                      << ", embree " << rayClassName(embree[i]) << ", reference "
                      << rayClassName(reference[k]);
    }
  }
  std::printf(
      "[parity] %-26s rays %zu  visible %.1f%%  occluded %.1f%%  collided %.1f%%  disagree %zu "
      "(degenerate %zu)\n",
      phase, report.rays, 100 * report.share(report.embreeClasses[0]),
      100 * report.share(report.embreeClasses[1]), 100 * report.share(report.embreeClasses[2]),
      report.disagreeDegenerate + report.disagreeClean, report.disagreeDegenerate);
  const char letters[] = "VOC";
  for (int v = 0; v < 3; ++v)
    for (int e = 0; e < 3; ++e)
      if (report.disagreements[v][e])
        std::printf("[parity]   vulkan %c, embree %c: %zu\n", letters[v], letters[e],
                    report.disagreements[v][e]);
  return report;
}

void expectParity(const ParityReport& report, const char* phase) {
  EXPECT_EQ(report.disagreeClean, 0u) << phase;
  EXPECT_GE(report.share(report.agree), 0.999) << phase;
  // The scene must exercise every class (docs/DESIGN.md#parity).
  EXPECT_GE(report.share(report.embreeClasses[static_cast<int>(RayClass::Occluded)]), 0.20)
      << phase;
  EXPECT_GE(report.share(report.embreeClasses[static_cast<int>(RayClass::Collided)]), 0.05)
      << phase;
}

struct ShapeLibrary {
  std::vector<Shape> shapes{
      Shape::box(Vec3(0.5, 0.5, 0.5)), Shape::box(Vec3(1.0, 0.25, 0.6)), Shape::sphere(0.8, 16, 9),
      Shape::sphere(0.5, 8, 5),        Shape::torus(0.8, 0.3, 24, 10),
  };
};

TEST(VulkanParity, RandomClosedMeshesThroughEditsAndCommits) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  std::printf("[parity] Vulkan device: %s\n", context->describe().c_str());
  Pcg32 rng(20251213);
  ShapeLibrary library;
  TripleScenes scenes(context);
  ASSERT_TRUE(scenes.ready());
  std::vector<MeshId> meshes;
  for (const Shape& s : library.shapes) meshes.push_back(scenes.addMesh(s));
  for (int i = 0; i < 48; ++i)
    scenes.addInstance(meshes[rng.next() % meshes.size()], randomPlacement(rng, kLo, kHi),
                       randomInstanceFlags(rng));
  scenes.commit();
  ASSERT_FALSE(HasFatalFailure());

  const auto firstRays = randomRays(rng, kRaysPerPhase, kLo, kHi, scenes.occluders(), 0.35);
  const RaySnapshotPtr firstVulkan = scenes.vulkanRays();
  expectParity(compare(scenes, firstRays, "initial"), "initial");
  std::vector<RayClass> firstAnswers(firstRays.size());
  firstVulkan->classify(firstRays.data(), firstRays.size(), kEpsilon, firstAnswers.data());

  // Moves of dynamic instances only: the top level is refitted.
  const uint64_t refits = scenes.vulkanBackend().topLevelRefitCount();
  for (InstanceId id : scenes.instanceIds(kInstanceDynamic, 0))
    if (rng.nextDouble() < 0.5) scenes.setTransform(id, randomPlacement(rng, kLo, kHi));
  scenes.commit();
  EXPECT_EQ(scenes.vulkanBackend().topLevelRefitCount(), refits + 1);
  const auto movedRays = randomRays(rng, kRaysPerPhase, kLo, kHi, scenes.occluders(), 0.35);
  expectParity(compare(scenes, movedRays, "after moves (refit)"), "after moves (refit)");

  // Moves of static instances: the static occluders are baked again.
  const uint64_t bakes = scenes.vulkanBackend().staticBuildCount();
  for (InstanceId id : scenes.instanceIds(0, kInstanceDynamic))
    if (rng.nextDouble() < 0.5) scenes.setTransform(id, randomPlacement(rng, kLo, kHi));
  scenes.commit();
  EXPECT_EQ(scenes.vulkanBackend().staticBuildCount(), bakes + 1);
  const auto rebakedRays = randomRays(rng, kRaysPerPhase, kLo, kHi, scenes.occluders(), 0.35);
  expectParity(compare(scenes, rebakedRays, "after static moves (bake)"),
               "after static moves (bake)");

  // Removals and additions: a rebuild.
  const uint64_t builds = scenes.vulkanBackend().topLevelBuildCount();
  const auto dynamicIds = scenes.instanceIds(kInstanceDynamic, 0);
  const auto staticIds = scenes.instanceIds(0, kInstanceDynamic);
  scenes.removeInstance(dynamicIds[1]);
  scenes.removeInstance(dynamicIds[3]);
  scenes.removeInstance(staticIds[1]);
  scenes.removeInstance(staticIds[4]);
  for (int i = 0; i < 4; ++i)
    scenes.addInstance(meshes[rng.next() % meshes.size()], randomPlacement(rng, kLo, kHi),
                       randomInstanceFlags(rng));
  scenes.commit();
  EXPECT_EQ(scenes.vulkanBackend().topLevelBuildCount(), builds + 1);
  const auto editedRays = randomRays(rng, kRaysPerPhase, kLo, kHi, scenes.occluders(), 0.35);
  expectParity(compare(scenes, editedRays, "after removals, additions"),
               "after removals, additions");

  // The first snapshot still answers for the first scene, bit for bit.
  std::vector<RayClass> again(firstRays.size());
  firstVulkan->classify(firstRays.data(), firstRays.size(), kEpsilon, again.data());
  EXPECT_TRUE(again == firstAnswers) << "an old snapshot changed after later edits";

  // A whole mesh goes (its instances first).
  const MeshId doomed = meshes[2];
  for (InstanceId id : scenes.instancesOf(doomed)) scenes.removeInstance(id);
  scenes.removeMesh(doomed);
  scenes.commit();
  const auto lastRays = randomRays(rng, kRaysPerPhase, kLo, kHi, scenes.occluders(), 0.35);
  expectParity(compare(scenes, lastRays, "after a mesh removal"), "after a mesh removal");
}

// Rays aimed past box edges and vertices, where watertightness and tie-breaking differ
// between implementations: every disagreement must still be degenerate.
TEST(VulkanParity, RaysAimedAtEdgesAndVerticesDisagreeOnlyWhereDegenerate) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  Pcg32 rng(99);
  TripleScenes scenes(context);
  ASSERT_TRUE(scenes.ready());
  const Shape box = Shape::box(Vec3(0.5, 0.5, 0.5));
  const MeshId mesh = scenes.addMesh(box);
  std::vector<Mat4> placements;
  for (int i = 0; i < 12; ++i) {
    placements.push_back(randomPlacement(rng, kLo, kHi));
    scenes.addInstance(mesh, placements.back(), i % 2 ? uint32_t(kInstanceDynamic) : 0u);
  }
  scenes.commit();
  ASSERT_FALSE(HasFatalFailure());
  const std::vector<RayQuery> rays = raysAcrossEdges(rng, *box.mesh, placements, 20000, kLo, kHi);
  const ParityReport report = compare(scenes, rays, "aimed at edges");
  EXPECT_EQ(report.disagreeClean, 0u);
}

}  // namespace
}  // namespace cinetrack::test

#else

TEST(VulkanParity, NeedsTheVulkanBackend) {
  GTEST_SKIP() << "built without the Vulkan backend (CINETRACK_WITH_VULKAN=OFF)";
}

#endif
