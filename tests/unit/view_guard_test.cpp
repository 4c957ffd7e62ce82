// SPDX-License-Identifier: MIT
// The view guard (sdk/tracker/ViewGuard.h) on boxes whose answers are worked out by hand:
// the track's camera at (0, 1.2, 8) looks at a sphere of radius 0.4 at (0, 1.2, 0), so
// the line of sight runs along -z, the sideways axis is +x and the spots along the line
// of sight lie k * 7/16 m apart (k = 1..16, the last 1 m from the centre). The guard
// puts the shown camera at the spot it picks in the frame it is found (engageS 0, the
// default, which the spot tests use) or steers it there, and back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sdk/ray/CameraClearance.h"
#include "sdk/tracker/ViewGuard.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

const Vec3 kPlanned(0, 1.2, 8);
const Vec3 kCentre(0, 1.2, 0);
constexpr double kDt = 0.1;

ViewGuardSettings settings(double releaseS = 0.5, double engageS = 0.0) {
  ViewGuardSettings s;
  s.releaseS = releaseS;
  s.engageS = engageS;
  s.minDistanceM = 1.0;
  s.targetRadius = 0.4;
  return s;
}

// A 0.4 m cube on the line of sight, 2 m in front of the camera.
void addSmallBlocker(BoxWorld& world) {
  world.addBox(Vec3(-0.2, 1.0, 5.8), Vec3(0.2, 1.4, 6.2), true);
}

double visibilityFrom(BoxWorld& world, const Vec3& camera) {
  return test::probeVisibility(*world.scene().snapshot()->rays, camera, kCentre, 0.4);
}

TEST(ViewGuard, AClearViewLeavesTheTrackAlone) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  world.commit();
  ViewGuard guard(settings());
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  EXPECT_EQ(shown, kPlanned);
  EXPECT_EQ(guard.moves(), 0u);
}

TEST(ViewGuard, ASmallBoxIsPassedByTheSmallestJumpUp) {
  BoxWorld world;
  addSmallBlocker(world);
  world.commit();
  ASSERT_LT(visibilityFrom(world, kPlanned), 1.0);
  ViewGuard guard(settings());
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  // Lifted by 0.5 m, the lowest ray to the sphere (to y >= 0.8) is still at y >= 1.45 where
  // it leaves the cube (top y = 1.4, far face z = 5.8); up is tried before the sides,
  // which tie with it at 0.5 m.
  EXPECT_NEAR((shown - Vec3(0, 1.7, 8)).norm(), 0, 1e-12);
  EXPECT_EQ(visibilityFrom(world, shown), 1.0);
  EXPECT_EQ(guard.moves(), 1u);
}

TEST(ViewGuard, NeverJumpsThroughASurface) {
  BoxWorld world;
  addSmallBlocker(world);
  // A thin ceiling 0.3 m above the camera, ending 1 m in front of it: the lifted spots see
  // the sphere over it, but the way up crosses it.
  world.addBox(Vec3(-5, 1.5, 7), Vec3(5, 1.52, 9));
  world.commit();
  ViewGuard guard(settings());
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  // The side spot 0.5 m along +x: its rays leave the cube's depth at x >= 0.25,
  // beside the cube (|x| <= 0.2).
  EXPECT_NEAR((shown - Vec3(0.5, 1.2, 8)).norm(), 0, 1e-12);
  EXPECT_EQ(visibilityFrom(world, shown), 1.0);
}

TEST(ViewGuard, AWideWallIsPassedAlongTheLineOfSight) {
  BoxWorld world;
  // 20 m wide and high, 2 m in front of the camera: no spot within 2 m to a side or up
  // sees past it, and the first spot along the line of sight in front of it is k = 5.
  world.addBox(Vec3(-10, -8, 5.9), Vec3(10, 12, 6.1), true);
  world.commit();
  ViewGuard guard(settings());
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  EXPECT_NEAR((shown - Vec3(0, 1.2, 8 - 5 * 7.0 / 16.0)).norm(), 0, 1e-12);
  EXPECT_EQ(visibilityFrom(world, shown), 1.0);
}

TEST(ViewGuard, NeverTakesASpotInsideTheMeshTheTargetStandsIn) {
  BoxWorld world;
  // A closed box around the target, its near face at z = 3: from the track's point the
  // view is blocked, and the only spots that see the sphere are those along the line of
  // sight inside the box (k = 12..16, z = 2.75 and nearer), where every ray to the
  // target stays inside and reads Visible. Their inside probes leave through the box's
  // top: none is clear, and the camera stays on the track.
  world.addBox(Vec3(-1, 0, -1), Vec3(1, 3, 3), true);
  world.commit();
  ASSERT_EQ(visibilityFrom(world, Vec3(0, 1.2, 8 - 12 * 7.0 / 16.0)), 1.0);
  ViewGuard guard(settings());
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  EXPECT_EQ(shown, kPlanned);
  EXPECT_EQ(guard.moves(), 1u);
}

TEST(ViewGuard, ATrackThroughAWallIsShownOutOfItWhereNoSpotSeesTheTarget) {
  BoxWorld world;
  // The target's closed box as above, so that no spot sees the sphere, and a wall 0.3 m
  // thick (z 7.8..8.1) around the track's point. Every spot up or to the side stays in the
  // wall; the first spot along the line of sight, z = 8 - 7/16, lies 0.2375 m in front of
  // it, clear of a 0.2 m camera: the camera is shown there rather than inside the wall.
  world.addBox(Vec3(-1, 0, -1), Vec3(1, 3, 3), true);
  world.addBox(Vec3(-10, -8, 7.8), Vec3(10, 12, 8.1), true);
  world.commit();
  ViewGuardSettings s = settings();
  s.cameraRadius = 0.2f;
  ViewGuard guard(s);
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  ASSERT_TRUE(cameraTouchesSurface(rays, kPlanned, s.cameraRadius, s.rayEpsilon));
  const Vec3 shown = guard.apply(rays, kPlanned, kCentre, kDt, true);
  EXPECT_NEAR((shown - Vec3(0, 1.2, 8 - 7.0 / 16.0)).norm(), 0, 1e-12);
  EXPECT_FALSE(cameraTouchesSurface(rays, shown, s.cameraRadius, s.rayEpsilon));
  EXPECT_EQ(visibilityFrom(world, shown), 0.0);
  EXPECT_EQ(guard.jumps(), 1u);
  // Next frame the track is still in the wall: the camera stays out of it.
  const Vec3 next = guard.apply(rays, kPlanned, kCentre, kDt, false);
  EXPECT_FALSE(cameraTouchesSurface(rays, next, s.cameraRadius, s.rayEpsilon));
}

TEST(ViewGuard, ComesBackOnceTheViewIsClear) {
  BoxWorld world;
  const InstanceId box = world.addBox(Vec3(-10, -8, 5.9), Vec3(10, 12, 6.1), true);
  world.commit();
  ViewGuard guard(settings(0.5));
  guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  const Vec3 pulled(0, 0, -5 * 7.0 / 16.0);
  ASSERT_NEAR((guard.offset() - pulled).norm(), 0, 1e-12);
  EXPECT_EQ(guard.state(), ViewGuard::State::Holding);
  // Held while the wall still blocks the track's own view.
  guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  ASSERT_NEAR((guard.offset() - pulled).norm(), 0, 1e-12);
  EXPECT_EQ(guard.state(), ViewGuard::State::Holding);

  ASSERT_TRUE(world.scene().removeInstance(box).isOk());
  world.commit();
  // The track's view is clear: from rest, a critically damped spring of time constant T = 0.5 s (its acceleration,
  // 2.19 / T^2 = 8.75 m/s^2 at most, and speed stay inside the limits) leaves the offset
  // at pulled * (1 + t / T) * exp(-t / T); after the plan's own commit (sceneChanged
  // false) the way back still runs.
  Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  EXPECT_NEAR((shown - (kPlanned + 1.2 * std::exp(-0.2) * pulled)).norm(), 0, 1e-12);
  shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, false);
  EXPECT_NEAR((shown - (kPlanned + 1.4 * std::exp(-0.4) * pulled)).norm(), 0, 1e-12);
  for (int frame = 0; frame < 60; ++frame)
    shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, false);
  EXPECT_EQ(shown, kPlanned) << "an offset under 1 mm, slower than 1 cm/s, is dropped";
  EXPECT_EQ(guard.state(), ViewGuard::State::Idle);
  EXPECT_EQ(guard.moves(), 1u);
}

TEST(ViewGuard, TheWayToASpotIsDampedAndLimited) {
  BoxWorld world;
  addSmallBlocker(world);
  world.commit();
  ViewGuardSettings s = settings(0.5, 0.03);
  s.maxSpeedMS = 6.0;
  s.maxAccelMS2 = 100.0;
  ViewGuard guard(s);
  const double dt = 1.0 / 60.0;
  const Vec3 spot(0, 0.5, 0);  // the smallest move up, as in ASmallBoxIsPassedByTheSmallestJumpUp
  std::vector<Vec3> shown;
  for (int frame = 0; frame < 30; ++frame) {
    shown.push_back(guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, dt, true));
    if (frame == 0) {
      EXPECT_EQ(guard.state(), ViewGuard::State::Engaging);
      // The spring asks 0.5 / 0.03^2 = 556 m/s^2: the limit gives 100 m/s^2. A frame is
      // three steps of h = dt / 3 (at most a quarter of the time constant each), explicit
      // Euler while limited: the speed grows by 100 h a step, the height by h times it.
      const double h = dt / 3;
      EXPECT_NEAR(shown[0].y() - kPlanned.y(), 100.0 * h * h * (1 + 2 + 3), 1e-12);
    }
  }
  Vec3 before = kPlanned;
  Vec3 speedBefore = Vec3::Zero();
  double closest = INFINITY;
  for (const Vec3& p : shown) {
    closest = std::min(closest, (p - (kPlanned + spot)).norm());
    const Vec3 speed = (p - before) / dt;
    EXPECT_LE(speed.norm(), s.maxSpeedMS + 1e-9);
    EXPECT_LE(((speed - speedBefore) / dt).norm(), s.maxAccelMS2 + 1e-6);
    before = p;
    speedBefore = speed;
  }
  EXPECT_LT(closest, 0.01) << "arrived within 0.5 s";
  EXPECT_NEAR((shown.back() - (kPlanned + spot)).norm(), 0, 0.01);
  EXPECT_EQ(visibilityFrom(world, shown.back()), 1.0);
  EXPECT_EQ(guard.state(), ViewGuard::State::Holding) << "the box still blocks the track";
  EXPECT_EQ(guard.moves(), 1u);
  EXPECT_EQ(guard.jumps(), 0u);
}

TEST(ViewGuard, ASpotBeyondTheOccluderIsReachedAtOnce) {
  BoxWorld world;
  // The wide wall of AWideWallIsPassedAlongTheLineOfSight: the spot lies beyond it, and a
  // damped way there would pass through it.
  world.addBox(Vec3(-10, -8, 5.9), Vec3(10, 12, 6.1), true);
  world.commit();
  ViewGuard guard(settings(0.5, 0.03));
  const Vec3 shown =
      guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, 1.0 / 60.0, true);
  EXPECT_NEAR((shown - Vec3(0, 1.2, 8 - 5 * 7.0 / 16.0)).norm(), 0, 1e-12);
  EXPECT_EQ(guard.jumps(), 1u);
  EXPECT_EQ(guard.moves(), 1u);
}

TEST(ViewGuard, WhatThePlanTracedIsLeftToThePlan) {
  BoxWorld world;
  addSmallBlocker(world);
  world.commit();
  ViewGuard guard(settings());
  // No commit since the plan: the plan scored this box and chose to pass behind it.
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, false);
  EXPECT_EQ(shown, kPlanned);
  EXPECT_EQ(guard.moves(), 0u);
}

TEST(ViewGuard, ReleaseZeroTurnsItOff) {
  BoxWorld world;
  addSmallBlocker(world);
  world.commit();
  ViewGuard guard(settings(0.0));
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, kPlanned, kCentre, kDt, true);
  EXPECT_EQ(shown, kPlanned);
  EXPECT_EQ(guard.moves(), 0u);
}

TEST(ViewGuard, NeverComesCloserThanTheMinimumDistance) {
  BoxWorld world;
  // A wall 1.5 m from the centre, the camera 2 m from it: with a minimum of 1 m the
  // spots along the line of sight in front of the wall are 1.0 to 1.375 m out; with a
  // minimum of 1.6 m there are none, and the camera stays where the track has it.
  world.addBox(Vec3(-10, -8, 1.4), Vec3(10, 12, 1.6), true);
  world.commit();
  const Vec3 planned(0, 1.2, 2);
  ViewGuardSettings close = settings();
  ViewGuard guard(close);
  const Vec3 shown = guard.apply(*world.scene().snapshot()->rays, planned, kCentre, kDt, true);
  EXPECT_LT(shown.z(), 1.4);
  EXPECT_GE((shown - kCentre).norm(), 1.0 - 1e-12);
  ViewGuardSettings far = settings();
  far.minDistanceM = 1.6;
  ViewGuard farGuard(far);
  EXPECT_EQ(farGuard.apply(*world.scene().snapshot()->rays, planned, kCentre, kDt, true), planned);
}

}  // namespace
}  // namespace cinetrack
