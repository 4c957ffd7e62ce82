// SPDX-License-Identifier: MIT
// Where the tracker starts the camera after a reset: at the first goal viewpoint that
// sees the target, and, where none does at its own distance (a wall nearer than every
// viewpoint, a corridor narrower), at the first one that does once pulled in towards the
// target, never behind the wall it failed on.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

bool inBox(const Vec3& p, const Vec3& min, const Vec3& max) {
  return (p.array() > min.array()).all() && (p.array() < max.array()).all();
}

// The Godot corridor level's first leg: 3 m wide under a 2.6 m ceiling, its end wall 2 m
// behind the target, who walks away from it along -Z. Every default viewpoint is 4 m or
// more from the target's centre, so none fits between the walls at the start.
TEST(TrackerStart, ACorridorNarrowerThanTheViewpointsStartsTheCameraInsideIt) {
  BoxWorld world;
  world.addBox(Vec3(-10, -1, -30), Vec3(10, 0, 10));        // floor
  world.addBox(Vec3(-1.8, 0, -24), Vec3(-1.5, 2.6, 2.3));   // left wall
  world.addBox(Vec3(1.5, 0, -24), Vec3(1.8, 2.6, 2.3));     // right wall
  world.addBox(Vec3(-1.8, 2.6, -24), Vec3(1.8, 2.9, 2.3));  // ceiling
  world.addBox(Vec3(-1.5, 0, 2.0), Vec3(1.5, 2.6, 2.3));    // end wall
  world.commit();
  const PlannerConfig config = fastTestConfig();
  const ScriptedTarget target({Vec3(0, 0, 0), Vec3(0, 0, -12)}, 2.0);
  const std::vector<FrameRecord> frames = runTracker(world, config, target);
  ASSERT_GE(frames.size(), 60u);
  const Vec3 corridorMin(-1.5, 0, -24), corridorMax(1.5, 2.6, 2.0);
  int blind = 0, outside = 0;
  for (size_t f = 0; f < 60; ++f) {  // the first second
    blind += frames[f].visibility < 1.0;
    outside += !inBox(frames[f].pose.position, corridorMin, corridorMax);
  }
  const Vec3 start = frames[0].pose.position;
  const double distance = (start - (frames[0].target.position + config.target.offsetM)).norm();
  std::printf(
      "first pose (%.3f, %.3f, %.3f), %.3f m from the centre; of the first 60 frames %d "
      "not fully visible, %d outside the corridor\n",
      start.x(), start.y(), start.z(), distance, blind, outside);
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(blind, 0);
  EXPECT_GE(distance, config.costs.distanceMinM - 0.1);
}

// In the open every viewpoint qualifies: the camera starts at the first one, at its own
// distance, pulled in by nothing.
TEST(TrackerStart, InTheOpenTheCameraStartsAtTheFirstViewpointsDistance) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  world.commit();
  const PlannerConfig config = fastTestConfig();
  const ScriptedTarget target({Vec3(0, 0, 0), Vec3(0, 0, -12)}, 2.0);
  const std::vector<FrameRecord> frames = runTracker(world, config, target);
  ASSERT_FALSE(frames.empty());
  const double distance =
      (frames[0].pose.position - (frames[0].target.position + config.target.offsetM)).norm();
  EXPECT_NEAR(distance, config.goal.viewpoints.front().distance, 0.1);
  EXPECT_EQ(frames[0].visibility, 1.0);
}

}  // namespace
}  // namespace cinetrack::test
