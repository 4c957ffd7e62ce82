// SPDX-License-Identifier: MIT
// The played curve (sdk/tracker/PlayedCurve.h): the restart position before any plan, a
// plan's track held at its end, a plan that waits for its start, and a switch fade that
// is smoothed in free space and dropped where it would cross a wall.
#include <gtest/gtest.h>

#include <memory>

#include "sdk/tracker/PlayedCurve.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

// A straight track from from to to over a 5 s horizon from startTime.
std::shared_ptr<PlanResult> straightPlan(const Vec3& from, const Vec3& to, double startTime) {
  auto plan = std::make_shared<PlanResult>();
  plan->startTime = startTime;
  plan->horizon = 5.0;
  const AnimationTransform transform =
      AnimationTransform::build(from, to, Vec3(0, 0, -1), 1.0, HalfAxisScales{});
  plan->track = WorldTrack(CanonicalTrack{Vec3(0, 0, 1), Vec3(0, 0, 1)}, transform, 5.0);
  return plan;
}

SwitchSettings smoothing(double seconds) {
  SwitchSettings s;
  s.smoothingS = seconds;
  return s;
}

void expectNear(const Vec3& a, const Vec3& b, double tolerance = 1e-9) {
  EXPECT_LT((a - b).norm(), tolerance) << a.transpose() << " vs " << b.transpose();
}

TEST(PlayedCurve, BeforeAnyPlanTheCameraWaitsWhereItRestarted) {
  PlayedCurve curve;
  curve.restart(Vec3(1, 2, 3));
  expectNear(curve.positionAt(7.0), Vec3(1, 2, 3));
  expectNear(curve.velocityAt(7.0), Vec3::Zero());
  EXPECT_FALSE(curve.playing());
}

TEST(PlayedCurve, ATrackIsHeldAtItsEndPastItsHorizon) {
  BoxWorld world;
  world.commit();
  PlayedCurve curve;
  curve.restart(Vec3::Zero());
  auto plan = straightPlan(Vec3::Zero(), Vec3(0, 0, -5), 0.0);
  const WorldTrack track = plan->track;
  EXPECT_TRUE(curve.accept(plan, 0.0, *world.scene().snapshot()->rays, smoothing(0)));
  expectNear(curve.positionAt(0.0), track.position(0.0));
  expectNear(curve.positionAt(2.5), track.position(0.5));
  expectNear(curve.positionAt(9.0), track.position(1.0));
  expectNear(curve.velocityAt(9.0), Vec3::Zero());
}

TEST(PlayedCurve, APlanAcceptedAheadOfItsStartWaitsForIt) {
  BoxWorld world;
  world.commit();
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  PlayedCurve curve;
  curve.restart(Vec3::Zero());
  EXPECT_TRUE(
      curve.accept(straightPlan(Vec3::Zero(), Vec3(0, 0, -5), 0.0), 0.0, rays, smoothing(0)));
  auto later = straightPlan(Vec3(0, 0, -1), Vec3(5, 0, -1), 1.0);
  EXPECT_TRUE(curve.accept(later, 0.5, rays, smoothing(0)));
  EXPECT_EQ(curve.next(), later);
  EXPECT_TRUE(curve.startNextIfDue(0.9, rays, smoothing(0)));
  EXPECT_EQ(curve.next(), later);
  EXPECT_TRUE(curve.startNextIfDue(1.0, rays, smoothing(0)));
  EXPECT_EQ(curve.current(), later);
  EXPECT_EQ(curve.next(), nullptr);
}

TEST(PlayedCurve, ASwitchFadesFromThePlayedCurveInFreeSpace) {
  BoxWorld world;
  world.commit();
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  PlayedCurve curve;
  curve.restart(Vec3::Zero());
  EXPECT_TRUE(
      curve.accept(straightPlan(Vec3::Zero(), Vec3(0, 0, -5), 0.0), 0.0, rays, smoothing(1.0)));
  const Vec3 before = curve.positionAt(1.0);
  // The new track starts 0.5 m aside from where the camera is: the fade starts there.
  auto next = straightPlan(before + Vec3(0.5, 0, 0), Vec3(5, 0, -5), 1.0);
  EXPECT_TRUE(curve.accept(next, 1.0, rays, smoothing(1.0)));
  expectNear(curve.positionAt(1.0), before);
  expectNear(curve.positionAt(2.5), next->track.position(1.5 / 5.0));  // faded out
}

TEST(PlayedCurve, AFadeThroughAWallIsDroppedForAnInstantSwitch) {
  BoxWorld world;
  // A thin wall between the two tracks' starts.
  world.addBox(Vec3(0.2, -5, -10), Vec3(0.3, 5, 10));
  world.commit();
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  PlayedCurve curve;
  curve.restart(Vec3::Zero());
  EXPECT_TRUE(
      curve.accept(straightPlan(Vec3::Zero(), Vec3(0, 0, -5), 0.0), 0.0, rays, smoothing(1.0)));
  const Vec3 before = curve.positionAt(1.0);
  auto next = straightPlan(before + Vec3(0.5, 0, 0), Vec3(0.5, 0, -9), 1.0);
  EXPECT_FALSE(curve.accept(next, 1.0, rays, smoothing(1.0)));
  expectNear(curve.positionAt(1.0), next->track.position(0.0));
}

}  // namespace
}  // namespace cinetrack
