// SPDX-License-Identifier: MIT
// The ray guard: rays a backend can trace pass unchanged; a ray with an end beyond
// kMaxRayCoordinate is not traced and reads Collided, the rest of its batch traced as
// without it; a non-finite ray or epsilon (a bug) aborts with a report where ray checks
// are on, and reads Collided where they are off.

#include "sdk/ray/GuardedRaySnapshot.h"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <vector>

#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// A box of half-extent 1 at the origin; the backend lives as long as the test program.
RaySnapshotPtr unitBox() {
  static BruteForceRayBackend backend;
  static bool built = false;
  if (!built) {
    EXPECT_TRUE(backend.addMesh(1, share(makeBox(Vec3(1, 1, 1)))).isOk());
    EXPECT_TRUE(backend.addInstance(1, 1, Mat4::Identity(), 0).isOk());
    built = true;
  }
  auto snapshot = backend.commit();
  EXPECT_TRUE(snapshot.isOk());
  return snapshot.value();
}

// Through the box (occluded), from inside it (collided), past it (visible).
const std::vector<RayQuery> kGoodRays = {
    {{0, 0, -5}, {0, 0, 5}}, {{0, 0, 0}, {0, 0, 5}}, {{5, 5, 5}, {6, 6, 6}}};
const std::vector<RayClass> kGoodClasses = {RayClass::Occluded, RayClass::Collided,
                                            RayClass::Visible};

TEST(RayGuard, TraceableRaysAreFiniteAndWithinTheRayBound) {
  EXPECT_TRUE(rayIsTraceable({{0, 0, 0}, {1e8f, -1e8f, 0}}));
  EXPECT_FALSE(rayIsTraceable({{0, 0, 0}, {1.5e8f, 0, 0}}));
  EXPECT_FALSE(rayIsTraceable({{0, kNaN, 0}, {1, 1, 1}}));
  EXPECT_FALSE(rayIsTraceable({{0, 0, 0}, {1, -kInf, 1}}));
  EXPECT_TRUE(rayIsFinite({{0, 0, 0}, {1.5e8f, 0, 0}}));
  EXPECT_FALSE(rayIsFinite({{0, 0, 0}, {1, -kInf, 1}}));
  EXPECT_TRUE(epsilonIsTraceable(0.0f));
  EXPECT_FALSE(epsilonIsTraceable(-1e-4f));
  EXPECT_FALSE(epsilonIsTraceable(kNaN));
}

TEST(RayGuard, TraceableRaysPassThroughUnchanged) {
  const RaySnapshotPtr traced = unitBox();
  for (bool abortOnBug : {false, true}) {
    const GuardedRaySnapshot guard(traced, abortOnBug);
    std::vector<RayClass> classes(kGoodRays.size());
    guard.classify(kGoodRays.data(), kGoodRays.size(), 1e-4f, classes.data());
    EXPECT_EQ(classes, kGoodClasses);
    guard.classifyOnCallingThread(kGoodRays.data(), kGoodRays.size(), 1e-4f, classes.data());
    EXPECT_EQ(classes, kGoodClasses);
    EXPECT_TRUE(
        guard.classifyChecked(kGoodRays.data(), kGoodRays.size(), 1e-4f, classes.data()).isOk());
    EXPECT_EQ(classes, kGoodClasses);
    EXPECT_EQ(&guard.traced(), traced.get());
  }
}

// A camera point out of the world (the target at the coordinate bound, a track reaching
// past it) reads Collided; the batch's other rays keep their classes and order.
TEST(RayGuard, ARayBeyondTheBoundReadsCollidedAndTheRestAreTraced) {
  const GuardedRaySnapshot guard(unitBox(), true);
  std::vector<RayQuery> rays = kGoodRays;
  rays.insert(rays.begin() + 1, RayQuery{{0, 0, 2e8f}, {0, 0, 5}});
  rays.push_back(RayQuery{{0, 0, 0}, {-3e8f, 0, 0}});
  std::vector<RayClass> classes(rays.size(), RayClass::Visible);
  guard.classifyOnCallingThread(rays.data(), rays.size(), 1e-4f, classes.data());
  EXPECT_EQ(classes, (std::vector<RayClass>{RayClass::Occluded, RayClass::Collided,
                                             RayClass::Collided, RayClass::Visible,
                                             RayClass::Collided}));
}

TEST(RayGuard, WithoutRayChecksANonFiniteRayReadsCollided) {
  const GuardedRaySnapshot guard(unitBox(), false);
  std::vector<RayQuery> rays = kGoodRays;
  rays[2] = {{0, kNaN, 0}, {0, 0, 5}};
  std::vector<RayClass> classes(rays.size());
  guard.classify(rays.data(), rays.size(), 1e-4f, classes.data());
  EXPECT_EQ(classes, (std::vector<RayClass>{RayClass::Occluded, RayClass::Collided,
                                             RayClass::Collided}));
  guard.classify(kGoodRays.data(), kGoodRays.size(), -1.0f, classes.data());
  EXPECT_EQ(classes, std::vector<RayClass>(3, RayClass::Collided));
}

TEST(RayGuardDeathTest, WithRayChecksANonFiniteRayIsReportedAndAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const GuardedRaySnapshot guard(unitBox(), true);
  std::vector<RayQuery> rays = {{{0, 0, -5}, {0, 0, 5}}, {{0, kNaN, 0}, {0, 0, 5}}};
  std::vector<RayClass> classes(rays.size());
  EXPECT_DEATH(guard.classify(rays.data(), rays.size(), 1e-4f, classes.data()),
               "ray 1 of 2 cannot be traced");
  rays[1] = {{0, 0, 0}, {kInf, 0, 0}};
  EXPECT_DEATH(guard.classifyOnCallingThread(rays.data(), rays.size(), 1e-4f, classes.data()),
               "ray 1 of 2 cannot be traced");
  rays[1] = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_DEATH(static_cast<void>(
                   guard.classifyChecked(rays.data(), rays.size(), -1.0f, classes.data())),
               "ray 0 of 2 cannot be traced");
}

// Scene publishes every snapshot through the guard, aborting on bugs where the build
// enables ray checks (the option is the core library's own, so the test asks it).
TEST(RayGuardDeathTest, ScenesPublishTheirSnapshotsGuarded) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const RaySnapshotPtr traced = unitBox();
  const RaySnapshotPtr published = guarded(traced);
  ASSERT_NE(published.get(), traced.get());
  EXPECT_EQ(&published->traced(), traced.get());
  std::vector<RayQuery> rays = {{{0, 0, 0}, {0, kNaN, 0}}};
  std::vector<RayClass> classes(1);
  if (rayChecksAbort()) {
    EXPECT_DEATH(published->classify(rays.data(), 1, 1e-4f, classes.data()), "cannot be traced");
  } else {
    published->classify(rays.data(), 1, 1e-4f, classes.data());
    EXPECT_EQ(classes[0], RayClass::Collided);
  }
}

}  // namespace
}  // namespace cinetrack::test
