// SPDX-License-Identifier: MIT
// The sight probe (sdk/tracker/SightProbe.h) on boxes: a clear view, a camera inside a
// box, a mesh the target stands in, and an occluder judged by whether the scene moved
// since the plan; each onset reported once until the condition ends.
#include <gtest/gtest.h>

#include "sdk/tracker/SightProbe.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

const Vec3 kCentre(0, 1.2, 0);
const Vec3 kCamera(0, 1.2, 6);

SightProbe probe(int replanOccludedRays = 2) {
  SightProbeSettings s;
  s.targetRadius = 0.4;
  s.replanOccludedRays = replanOccludedRays;
  return SightProbe(s);
}

TEST(SightProbe, AClearViewGivesNoVerdict) {
  BoxWorld world;
  world.addBox(Vec3(-20, -1, -20), Vec3(20, 0, 20));  // floor
  world.commit();
  SightProbe p = probe();
  const SightVerdict v = p.look(*world.scene().snapshot()->rays, kCamera, kCentre, true);
  EXPECT_FALSE(v.cameraInside);
  EXPECT_FALSE(v.occlusionOnset);
}

TEST(SightProbe, ACameraInsideABoxIsReportedOncePerOnset) {
  BoxWorld world;
  world.addBox(Vec3(-1, 0, 5), Vec3(1, 3, 7));  // around the camera
  world.commit();
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  SightProbe p = probe();
  EXPECT_TRUE(p.look(rays, kCamera, kCentre, false).cameraInside);
  EXPECT_FALSE(p.look(rays, kCamera, kCentre, false).cameraInside);          // still inside
  EXPECT_FALSE(p.look(rays, Vec3(0, 1.2, 9), kCentre, false).cameraInside);  // out: re-armed
  EXPECT_TRUE(p.look(rays, kCamera, kCentre, false).cameraInside);
  p.restart();
  EXPECT_TRUE(p.look(rays, kCamera, kCentre, false).cameraInside);
}

TEST(SightProbe, TheInsideProbeFindsTheMeshTheTargetStandsIn) {
  BoxWorld world;
  world.addBox(Vec3(-3, 0, -3), Vec3(3, 3, 9));  // camera and target both inside
  world.commit();
  SightProbe p = probe();
  EXPECT_TRUE(p.look(*world.scene().snapshot()->rays, kCamera, kCentre, false).cameraInside);
}

TEST(SightProbe, AnOccluderIsNewsOnlyWhenTheSceneMovedSinceThePlan) {
  BoxWorld world;
  world.addBox(Vec3(-2, 0, 2.5), Vec3(2, 3, 3));  // a wall across the whole view
  world.commit();
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  SightProbe p = probe();
  EXPECT_FALSE(p.look(rays, kCamera, kCentre, false).occlusionOnset);  // the plan saw it
  EXPECT_TRUE(p.look(rays, kCamera, kCentre, true).occlusionOnset);
  EXPECT_FALSE(p.look(rays, kCamera, kCentre, true).occlusionOnset);          // once per onset
  EXPECT_FALSE(p.look(rays, Vec3(6, 1.2, 0), kCentre, true).occlusionOnset);  // clear: re-armed
  EXPECT_TRUE(p.look(rays, kCamera, kCentre, true).occlusionOnset);
}

TEST(SightProbe, ZeroOccludedRaysNeverReportsAnOnset) {
  BoxWorld world;
  world.addBox(Vec3(-2, 0, 2.5), Vec3(2, 3, 3));
  world.commit();
  SightProbe p = probe(0);
  EXPECT_FALSE(p.look(*world.scene().snapshot()->rays, kCamera, kCentre, true).occlusionOnset);
}

}  // namespace
}  // namespace cinetrack
