// The ray-check layer: every ray and epsilon a backend may be handed passes unchanged,
// and one that is not (non-finite, beyond the coordinate bound, a bad epsilon) ends the
// process with a report naming the ray, as an assertion would.

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <vector>

#include "sdk/ray/CheckedRaySnapshot.h"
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

TEST(RayChecks, TraceableRaysAreFiniteAndWithinTheCoordinateBound) {
  EXPECT_TRUE(rayIsTraceable({{0, 0, 0}, {1e7f, -1e7f, 0}}));
  EXPECT_FALSE(rayIsTraceable({{0, kNaN, 0}, {1, 1, 1}}));
  EXPECT_FALSE(rayIsTraceable({{0, 0, 0}, {1, -kInf, 1}}));
  EXPECT_FALSE(rayIsTraceable({{1.5e7f, 0, 0}, {1, 1, 1}}));
  EXPECT_TRUE(epsilonIsTraceable(0.0f));
  EXPECT_TRUE(epsilonIsTraceable(1e-4f));
  EXPECT_FALSE(epsilonIsTraceable(-1e-4f));
  EXPECT_FALSE(epsilonIsTraceable(kNaN));
}

TEST(RayChecks, GoodRaysPassThroughUnchanged) {
  const RaySnapshotPtr traced = unitBox();
  const CheckedRaySnapshot checked(traced);
  const std::vector<RayQuery> rays = {{{0, 0, -5}, {0, 0, 5}},  // through the box: occluded
                                      {{0, 0, 0}, {0, 0, 5}},   // from inside: collided
                                      {{5, 5, 5}, {6, 6, 6}}};  // past it: visible
  std::vector<RayClass> direct(rays.size()), viaCheck(rays.size());
  traced->classify(rays.data(), rays.size(), 1e-4f, direct.data());
  checked.classify(rays.data(), rays.size(), 1e-4f, viaCheck.data());
  EXPECT_EQ(direct, viaCheck);
  EXPECT_EQ(viaCheck,
            (std::vector<RayClass>{RayClass::Occluded, RayClass::Collided, RayClass::Visible}));
  checked.classifyOnCallingThread(rays.data(), rays.size(), 1e-4f, viaCheck.data());
  EXPECT_EQ(direct, viaCheck);
  EXPECT_TRUE(checked.classifyChecked(rays.data(), rays.size(), 1e-4f, viaCheck.data()).isOk());
  EXPECT_EQ(direct, viaCheck);
  EXPECT_EQ(&checked.traced(), traced.get());
}

TEST(RayChecksDeathTest, AnUntraceableRayIsReportedAndAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const CheckedRaySnapshot checked(unitBox());
  std::vector<RayQuery> rays = {{{0, 0, -5}, {0, 0, 5}}, {{0, kNaN, 0}, {0, 0, 5}}};
  std::vector<RayClass> classes(rays.size());
  EXPECT_DEATH(checked.classify(rays.data(), rays.size(), 1e-4f, classes.data()),
               "ray 1 of 2 cannot be traced");
  rays[1] = {{0, 0, 0}, {2e7f, 0, 0}};
  EXPECT_DEATH(checked.classifyOnCallingThread(rays.data(), rays.size(), 1e-4f, classes.data()),
               "ray 1 of 2 cannot be traced");
  rays[1] = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_DEATH(
      static_cast<void>(checked.classifyChecked(rays.data(), rays.size(), -1.0f, classes.data())),
      "ray 0 of 2 cannot be traced");
}

// Scene publishes its snapshots through the layer exactly when the build enables it.
TEST(RayChecks, ScenesWrapTheirSnapshotsWhereTheBuildAsksForIt) {
  const RaySnapshotPtr traced = unitBox();
  const RaySnapshotPtr published = withRayChecks(traced);
#if defined(CINETRACK_RAY_CHECKS)
  EXPECT_NE(published.get(), traced.get());
  EXPECT_EQ(&published->traced(), traced.get());
#else
  EXPECT_EQ(published.get(), traced.get());
#endif
}

}  // namespace
}  // namespace cinetrack::test
