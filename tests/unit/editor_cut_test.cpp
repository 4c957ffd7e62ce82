// SPDX-License-Identifier: MIT
// The editor's cut (sdk/tracker/EditorCut.h) on cases worked out by hand. The target
// sphere's centre is at (0, 1.2, 0) and the target heads along -z, so its right (the +1
// side of the line of action) is +x.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "sdk/planner/Planner.h"
#include "sdk/tracker/EditorCut.h"
#include "tests/support/TrackerHarness.h"

#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "tests/support/VulkanTestContext.h"
#endif

namespace cinetrack {
namespace {

using test::BoxWorld;

const Vec3 kCentre(0, 1.2, 0);
const Vec3 kHeading(0, 0, -1);
// Behind the target and to its right: (2, 0, 4) from the centre.
const Vec3 kCamera(2, 1.2, 4);
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

EditorCutSettings settings() {
  EditorCutSettings s;
  s.minIntervalS = 10;
  s.unseenS = 1;
  s.minAngleDeg = 30;
  s.targetRadius = 0.4;
  s.cameraRadius = 0.2f;
  s.nearDistanceM = 2;
  s.farDistanceM = 5;
  return s;
}

TEST(EditorCut, SideOfTheLineOfAction) {
  EXPECT_EQ(sideOfLineOfAction(Vec3(3, 0, 0), kHeading), 1);
  EXPECT_EQ(sideOfLineOfAction(Vec3(-3, 1, 2), kHeading), -1);
  // 0.1 m across at 4 m along: atan(0.1 / 4) = 1.4 degrees, within the 5 degrees of the line.
  EXPECT_EQ(sideOfLineOfAction(Vec3(0.1, 0, 4), kHeading), 0);
  // 0.5 m across at 4 m: 7.1 degrees off the line.
  EXPECT_EQ(sideOfLineOfAction(Vec3(0.5, 0, 4), kHeading), 1);
  EXPECT_EQ(sideOfLineOfAction(Vec3(0, 3, 0), kHeading), 0);  // straight above
  // Heading +x: its right is +x cross +y = +z.
  EXPECT_EQ(sideOfLineOfAction(Vec3(0, 0, 2), Vec3(1, 0, 0)), 1);
  EXPECT_EQ(sideOfLineOfAction(Vec3(0, 0, -2), Vec3(1, 0, 0)), -1);
}

TEST(EditorCut, TheViewingDirectionTurnsByTheMinimumAngle) {
  // From (2, 0, 4) to (4, 0, 2): cos = (8 + 8) / 20 = 0.8, 36.9 degrees, same side.
  EXPECT_TRUE(cutKeepsContinuity(kCamera, Vec3(4, 1.2, 2), kCentre, kHeading, 30));
  EXPECT_FALSE(cutKeepsContinuity(kCamera, Vec3(4, 1.2, 2), kCentre, kHeading, 37));
  // To (2.5, 0, 4): atan(2.5 / 4) - atan(2 / 4) = 5.4 degrees.
  EXPECT_FALSE(cutKeepsContinuity(kCamera, Vec3(2.5, 1.2, 4), kCentre, kHeading, 30));
  // To straight behind, (0, 0, 5): 26.6 degrees, on the line.
  EXPECT_FALSE(cutKeepsContinuity(kCamera, Vec3(0, 1.2, 5), kCentre, kHeading, 30));
  EXPECT_TRUE(cutKeepsContinuity(kCamera, Vec3(0, 1.2, 5), kCentre, kHeading, 26));
  // A candidate at the centre has no viewing direction.
  EXPECT_FALSE(cutKeepsContinuity(kCamera, kCentre, kCentre, kHeading, 0));
}

TEST(EditorCut, ACutKeepsToTheSideOfTheLineOfAction) {
  // To (-4, 0, 2): 90 degrees, but across the line.
  EXPECT_FALSE(cutKeepsContinuity(kCamera, Vec3(-4, 1.2, 2), kCentre, kHeading, 30));
  // To (4, 0, -2), ahead on the right: cos = (-8 + 8) / 20 = 0, 90 degrees, same side.
  EXPECT_TRUE(cutKeepsContinuity(kCamera, Vec3(4, 1.2, -2), kCentre, kHeading, 30));
  // To straight ahead, (0, 0, -5): 153 degrees, on the line, which crosses no side.
  EXPECT_TRUE(cutKeepsContinuity(kCamera, Vec3(0, 1.2, -5), kCentre, kHeading, 30));
  // From straight behind either side may follow: 90 degrees to (-4, 0, 0) and (4, 0, 0).
  EXPECT_TRUE(cutKeepsContinuity(Vec3(0, 1.2, 4), Vec3(-4, 1.2, 0), kCentre, kHeading, 30));
  EXPECT_TRUE(cutKeepsContinuity(Vec3(0, 1.2, 4), Vec3(4, 1.2, 0), kCentre, kHeading, 30));
  // A target without a heading has no line to keep to.
  EXPECT_TRUE(cutKeepsContinuity(kCamera, Vec3(-4, 1.2, 2), kCentre, Vec3::Zero(), 30));
}

// A floor, and a wall across the line of sight from kCamera: from z = 1.5 to 2, 6 m wide
// and 3 m high, so nothing behind the target sees it.
void buildWallBehind(BoxWorld& world) {
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
  world.addBox(Vec3(-3, 0, 1.5), Vec3(3, 3, 2));
  world.commit();
}

bool chooseIn(BoxWorld& world, EditorCut& cut, double now, Vec3& chosen,
              const Vec3& heading = kHeading) {
  const std::vector<Viewpoint> viewpoints = GoalConfig::defaultViewpoints();
  return cut.choose(*world.scene().snapshot()->rays, now, kCamera, kCentre, heading, viewpoints,
                    chosen);
}

TEST(EditorCut, NoCutWhileTheTargetIsInView) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
  world.commit();
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  EditorCut cut(settings());
  for (int i = 0; i < 50; ++i) cut.observe(rays, kCamera, kCentre, 0.1);
  EXPECT_EQ(cut.unseenForS(), 0.0);
  EXPECT_FALSE(cut.due(rays, 5.0, nullptr, nullptr));
}

TEST(EditorCut, ACutIsDueAfterTheUnseenTimeAndAtMostOncePerInterval) {
  BoxWorld world;
  buildWallBehind(world);
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  EditorCut cut(settings());
  // Steps of 1/8 s, exact in binary: 7 of them are 0.875 s unseen, 8 the whole second.
  for (int i = 0; i < 7; ++i) cut.observe(rays, kCamera, kCentre, 0.125);
  EXPECT_FALSE(cut.due(rays, 0.875, nullptr, nullptr));
  cut.observe(rays, kCamera, kCentre, 0.125);
  EXPECT_EQ(cut.unseenForS(), 1.0);
  ASSERT_TRUE(cut.due(rays, 1.0, nullptr, nullptr));
  Vec3 chosen;
  ASSERT_TRUE(chooseIn(world, cut, 1.0, chosen));
  EXPECT_EQ(cut.unseenForS(), 0.0);
  // Unseen again for 2 s: the next cut waits for the interval, 10 s after the first.
  for (int i = 0; i < 16; ++i) cut.observe(rays, kCamera, kCentre, 0.125);
  EXPECT_FALSE(cut.due(rays, 3.0, nullptr, nullptr));
  EXPECT_FALSE(cut.due(rays, 10.99, nullptr, nullptr));
  EXPECT_TRUE(cut.due(rays, 11.0, nullptr, nullptr));
  // One frame that sees the target starts the unseen time over.
  cut.observe(rays, Vec3(5, 1.2, 0), kCentre, 0.125);
  EXPECT_EQ(cut.unseenForS(), 0.0);
  EXPECT_FALSE(cut.due(rays, 11.0, nullptr, nullptr));
  for (int i = 0; i < 8; ++i) cut.observe(rays, kCamera, kCentre, 0.125);
  EXPECT_TRUE(cut.due(rays, 11.0, nullptr, nullptr));
  cut.setSettings([] {
    EditorCutSettings s = settings();
    s.enabled = false;
    return s;
  }());
  EXPECT_FALSE(cut.due(rays, 11.0, nullptr, nullptr));
}

TEST(EditorCut, APlanThatBringsTheTargetBackHoldsTheCut) {
  BoxWorld world;
  buildWallBehind(world);
  const RaySnapshot& rays = *world.scene().snapshot()->rays;
  EditorCut cut(settings());
  for (int i = 0; i < 20; ++i) cut.observe(rays, kCamera, kCentre, 0.1);
  // A plan from t = 0 over 2 s in 4 steps of 10 target samples: blocked 10, 10, 6, 10. Its
  // track stays at the origin, so its way is clear.
  PlanResult plan;
  plan.startTime = 0;
  plan.horizon = 2;
  plan.targetSamples = 10;
  plan.chosenTrackBlocked = {10, 10, 6, 10};
  // At t = 1 its step at 1.5 s expects 0.4 of the target: no way out.
  EXPECT_TRUE(cut.due(rays, 1.0, &plan, nullptr));
  plan.chosenTrackBlocked = {10, 10, 5, 10};  // 0.5 at 1.5 s
  EXPECT_FALSE(cut.due(rays, 1.0, &plan, nullptr));
  EXPECT_FALSE(cut.due(rays, 1.0, nullptr, &plan));  // the plan waiting for its start counts too
  EXPECT_TRUE(cut.due(rays, 1.6, &plan, nullptr));   // past that step
}

TEST(EditorCut, TheChosenViewpointSeesTheTargetAndKeepsTheRules) {
  BoxWorld world;
  buildWallBehind(world);
  EditorCut cut(settings());
  Vec3 chosen;
  ASSERT_TRUE(chooseIn(world, cut, 1.0, chosen));
  EXPECT_EQ(test::probeVisibility(*world.scene().snapshot()->rays, chosen, kCentre, 0.4), 1.0);
  EXPECT_TRUE(cutKeepsContinuity(kCamera, chosen, kCentre, kHeading, 30));
  // The first default viewpoint that qualifies: (4 m, 20 deg, 30 deg) and (4, 20, -30) are
  // behind the wall (z = 3.3 > 2), (4, 15, 0) too; (4, 10, 90) on the right at x = 3.94
  // sees past the wall's end (x = 3) and turns the view by 90 - 26.6 = 63.4 degrees about
  // the vertical.
  const double elevation = 10 * kDegToRad;
  const Vec3 expected = kCentre + Vec3(4 * std::cos(elevation), 4 * std::sin(elevation), 0);
  EXPECT_NEAR((chosen - expected).norm(), 0, 1e-9);
}

TEST(EditorCut, NoCandidateInsideGeometryOrAcrossTheLine) {
  // Solid boxes fill the target's right (from x = 0.6) and what lies ahead of it (from
  // z = -0.6), under a ceiling at 2.6 m; behind it stands the wall. The views left are on
  // its left, across the line of action from kCamera, and the cut takes none of them.
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
  world.addBox(Vec3(-3, 0, 1.5), Vec3(3, 3, 2));
  world.addBox(Vec3(0.6, 0, -20), Vec3(20, 2.6, 20));
  world.addBox(Vec3(-20, 0, -20), Vec3(0.6, 2.6, -0.6));
  world.addBox(Vec3(-40, 2.6, -40), Vec3(40, 3, 40));
  world.commit();
  EditorCut cut(settings());
  Vec3 chosen;
  EXPECT_FALSE(chooseIn(world, cut, 1.0, chosen));
  // Without a line of action the left side is open.
  EditorCut unbound(settings());
  ASSERT_TRUE(chooseIn(world, unbound, 1.0, chosen, Vec3::Zero()));
  EXPECT_LT(chosen.x(), -0.5);
  EXPECT_EQ(test::probeVisibility(*world.scene().snapshot()->rays, chosen, kCentre, 0.4), 1.0);
}

#if CINETRACK_HAS_VULKAN
TEST(EditorCut, BothBackendsChooseTheSameViewpoint) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  auto backend = VulkanRayBackend::create(context);
  ASSERT_TRUE(backend.isOk()) << backend.status().message();
  BoxWorld vulkan(std::move(backend).value());
  BoxWorld embree;
  buildWallBehind(vulkan);
  buildWallBehind(embree);
  EditorCut onVulkan(settings()), onEmbree(settings());
  Vec3 fromVulkan, fromEmbree;
  ASSERT_TRUE(chooseIn(vulkan, onVulkan, 1.0, fromVulkan));
  ASSERT_TRUE(chooseIn(embree, onEmbree, 1.0, fromEmbree));
  EXPECT_EQ(fromVulkan, fromEmbree);
}
#endif

}  // namespace
}  // namespace cinetrack
