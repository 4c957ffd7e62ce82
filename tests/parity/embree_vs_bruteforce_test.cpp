// SPDX-License-Identifier: MIT
// Embree against the brute-force reference on random scenes of closed meshes under
// random affine transforms (rotation, non-uniform scale, mirrors), static and dynamic,
// before and after moves and removals. The rule is docs/DESIGN.md#backends's: every ray the
// reference does not call degenerate agrees, and at least 99.9 % of all rays agree.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <memory>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/LockstepScenes.h"
#include "tests/support/RandomScenes.h"

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = 1e-4f;
constexpr size_t kRaysPerPhase = 100000;
const Vec3 kLo = Vec3::Constant(-6.0), kHi = Vec3::Constant(6.0);

struct ParityReport {
  size_t rays = 0;
  size_t agree = 0;
  size_t degenerate = 0;
  size_t disagreeDegenerate = 0;
  size_t disagreeClean = 0;
  std::array<size_t, 3> referenceClasses{};

  double share(size_t n) const { return rays ? double(n) / double(rays) : 0.0; }
};

// The same edits, applied to a Scene over Embree and a Scene over the reference.
class TwinScenes : public LockstepScenes {
 public:
  TwinScenes() : LockstepScenes(backends()) {}

  RaySnapshotPtr embreeRays() const { return rays(0); }
  std::shared_ptr<const BruteForceRaySnapshot> referenceRays() const {
    return raysAs<BruteForceRaySnapshot>(1);
  }
  EmbreeRayBackend& embreeBackend() { return backendAs<EmbreeRayBackend>(0); }

 private:
  static std::vector<std::unique_ptr<RayBackend>> backends() {
    std::vector<std::unique_ptr<RayBackend>> out;
    auto created = EmbreeRayBackend::create(0);
    EXPECT_TRUE(created.isOk()) << created.status().message();
    out.push_back(std::move(created).value());
    out.push_back(std::make_unique<BruteForceRayBackend>());
    return out;
  }
};

ParityReport compare(const RaySnapshot& embree, const BruteForceRaySnapshot& reference,
                     const std::vector<RayQuery>& rays, const char* phase) {
  std::vector<RayClass> got(rays.size()), expected(rays.size());
  std::vector<uint8_t> degenerate(rays.size());
  embree.classify(rays.data(), rays.size(), kEpsilon, got.data());
  reference.classifyWithDegeneracy(rays.data(), rays.size(), kEpsilon, expected.data(),
                                   degenerate.data());
  ParityReport report;
  report.rays = rays.size();
  int shown = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    ++report.referenceClasses[static_cast<int>(expected[i])];
    report.degenerate += degenerate[i];
    if (got[i] == expected[i]) {
      ++report.agree;
    } else if (degenerate[i]) {
      ++report.disagreeDegenerate;
    } else {
      ++report.disagreeClean;
      if (shown++ < 10) {
        const RayQuery& r = rays[i];
        ADD_FAILURE() << phase << ": ray " << i << " from (" << r.origin[0] << ", " << r.origin[1]
                      << ", " << r.origin[2] << ") to (" << r.target[0] << ", " << r.target[1]
                      << ", " << r.target[2] << "): embree " << rayClassName(got[i])
                      << ", reference " << rayClassName(expected[i]);
      }
    }
  }
  std::printf(
      "[parity] %-28s rays %zu  visible %.1f%%  occluded %.1f%%  collided %.1f%%  degenerate %zu  "
      "disagree %zu (degenerate %zu)\n",
      phase, report.rays, 100 * report.share(report.referenceClasses[0]),
      100 * report.share(report.referenceClasses[1]),
      100 * report.share(report.referenceClasses[2]), report.degenerate,
      report.disagreeDegenerate + report.disagreeClean, report.disagreeDegenerate);
  return report;
}

void expectParity(const ParityReport& report, const char* phase) {
  EXPECT_EQ(report.disagreeClean, 0u) << phase;
  EXPECT_GE(report.share(report.agree), 0.999) << phase;
  // The scene must exercise every class (docs/DESIGN.md#parity), and the degenerate escape hatch
  // must stay small or the check would prove little.
  EXPECT_GE(report.share(report.referenceClasses[static_cast<int>(RayClass::Occluded)]), 0.20)
      << phase;
  EXPECT_GE(report.share(report.referenceClasses[static_cast<int>(RayClass::Collided)]), 0.05)
      << phase;
  EXPECT_LE(report.share(report.degenerate), 0.01) << phase;
}

// Small tessellations keep the reference affordable under sanitizers; ray counts stay.
struct ShapeLibrary {
  std::vector<Shape> shapes{
      Shape::box(Vec3(0.5, 0.5, 0.5)), Shape::box(Vec3(1.0, 0.25, 0.6)), Shape::sphere(0.8, 12, 7),
      Shape::sphere(0.5, 8, 5),        Shape::torus(0.8, 0.3, 16, 8),
  };
};

TEST(EmbreeParity, RandomClosedMeshesThroughEditsAndCommits) {
  Pcg32 rng(20240521);
  ShapeLibrary library;
  TwinScenes twins;
  std::vector<MeshId> meshes;
  for (const Shape& s : library.shapes) meshes.push_back(twins.addMesh(s));
  for (int i = 0; i < 48; ++i)
    twins.addInstance(meshes[rng.next() % meshes.size()], randomPlacement(rng, kLo, kHi),
                      randomInstanceFlags(rng));
  twins.commit();
  ASSERT_FALSE(HasFatalFailure());

  // Phase 1: the initial scene, in the production (packet) mode and with single rays.
  const auto firstRays = randomRays(rng, kRaysPerPhase, kLo, kHi, twins.occluders(), 0.35);
  const RaySnapshotPtr firstEmbree = twins.embreeRays();
  const auto firstReference = twins.referenceRays();
  ASSERT_NE(firstReference, nullptr);
  expectParity(compare(*firstEmbree, *firstReference, firstRays, "initial, packets"),
               "initial, packets");
  std::vector<RayClass> firstAnswers(firstRays.size());
  firstEmbree->classify(firstRays.data(), firstRays.size(), kEpsilon, firstAnswers.data());
  // The calling-thread variant the CPU evaluator uses traces the same packets unsplit.
  std::vector<RayClass> onCallingThread(firstRays.size());
  firstEmbree->classifyOnCallingThread(firstRays.data(), firstRays.size(), kEpsilon,
                                       onCallingThread.data());
  EXPECT_TRUE(onCallingThread == firstAnswers)
      << "classifyOnCallingThread answered differently from classify";

  twins.embreeBackend().setTraceMode(EmbreeTraceMode::SingleRays);
  twins.commit();
  expectParity(compare(*twins.embreeRays(), *firstReference, firstRays, "initial, single rays"),
               "initial, single rays");
  twins.embreeBackend().setTraceMode(EmbreeTraceMode::Packets16);

  // Phase 2: move static and dynamic instances, remove some, add some.
  const auto dynamicIds = twins.instanceIds(kInstanceDynamic, 0);
  const auto staticIds = twins.instanceIds(0, kInstanceDynamic);
  for (size_t k = 0; k < dynamicIds.size(); k += 2)
    twins.setTransform(dynamicIds[k], randomPlacement(rng, kLo, kHi));
  for (size_t k = 0; k < staticIds.size(); k += 3)
    twins.setTransform(staticIds[k], randomPlacement(rng, kLo, kHi));
  twins.removeInstance(dynamicIds[1]);
  twins.removeInstance(dynamicIds[3]);
  twins.removeInstance(staticIds[1]);
  twins.removeInstance(staticIds[4]);
  for (int i = 0; i < 4; ++i)
    twins.addInstance(meshes[rng.next() % meshes.size()], randomPlacement(rng, kLo, kHi),
                      randomInstanceFlags(rng));
  twins.commit();
  const auto movedRays = randomRays(rng, kRaysPerPhase, kLo, kHi, twins.occluders(), 0.35);
  expectParity(compare(*twins.embreeRays(), *twins.referenceRays(), movedRays, "after moves"),
               "after moves");

  // The first snapshot still answers for the first scene, bit for bit.
  std::vector<RayClass> again(firstRays.size());
  firstEmbree->classify(firstRays.data(), firstRays.size(), kEpsilon, again.data());
  EXPECT_TRUE(again == firstAnswers) << "an old snapshot changed after later edits";

  // Phase 3: a whole mesh goes (instances first), and only dynamic moves follow, which
  // must not disturb the static scene.
  const MeshId doomed = meshes[2];
  for (InstanceId id : twins.instancesOf(doomed)) twins.removeInstance(id);
  twins.removeMesh(doomed);
  twins.commit();
  const uint64_t staticBuilds = twins.embreeBackend().staticSceneBuildCount();
  for (InstanceId id : twins.instanceIds(kInstanceDynamic, 0))
    twins.setTransform(id, randomPlacement(rng, kLo, kHi));
  twins.commit();
  EXPECT_EQ(twins.embreeBackend().staticSceneBuildCount(), staticBuilds);
  const auto lastRays = randomRays(rng, kRaysPerPhase, kLo, kHi, twins.occluders(), 0.35);
  expectParity(compare(*twins.embreeRays(), *twins.referenceRays(), lastRays, "after removals"),
               "after removals");
}

// Thin slabs seen edge-on and rays aimed at vertices: the reference must call the
// fragile rays degenerate rather than let them pass as disagreements.
TEST(EmbreeParity, RaysAimedAtEdgesAndVerticesAreCoveredByTheDegeneracyRule) {
  Pcg32 rng(99);
  TwinScenes twins;
  const Shape box = Shape::box(Vec3(0.5, 0.5, 0.5));
  const MeshId mesh = twins.addMesh(box);
  std::vector<Mat4> placements;
  for (int i = 0; i < 12; ++i) {
    placements.push_back(randomPlacement(rng, kLo, kHi));
    twins.addInstance(mesh, placements.back(), i % 2 ? uint32_t(kInstanceDynamic) : 0u);
  }
  twins.commit();
  // Targets on box vertices and edge midpoints, from random origins.
  const std::vector<RayQuery> rays = raysAcrossEdges(rng, *box.mesh, placements, 20000, kLo, kHi);
  const ParityReport report =
      compare(*twins.embreeRays(), *twins.referenceRays(), rays, "aimed at edges");
  EXPECT_EQ(report.disagreeClean, 0u);
  EXPECT_GT(report.degenerate, 0u);
}

}  // namespace
}  // namespace cinetrack::test
