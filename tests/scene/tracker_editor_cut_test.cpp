// SPDX-License-Identifier: MIT
// A target walks through a closed door into a room the camera cannot follow it into: the
// room's walls, ceiling and door are solid, so no track reaches inside. With cuts on
// (sdk/tracker/EditorCut.h) the tracker cuts to a viewpoint in the room once the target
// has been out of sight for cuts.unseen_s; with them off the camera waits outside until
// the safety net finds it lost.
#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

#include "sdk/tracker/EditorCut.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

// The room: x in [-5, 5], z in [-12, -4], under a 2.4 m ceiling; the walls are 2 m thick
// (as thick as the track steps cannot cross between two samples) and the target's path
// crosses the front one (z = -4 to -2) at x = 0, where a door stands closed.
constexpr double kRoomFrontZ = -4;
void buildRoom(BoxWorld& world) {
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // ground
  world.addBox(Vec3(-7, 0, -4), Vec3(7, 4.4, -2));    // front wall with the closed door
  world.addBox(Vec3(-7, 0, -14), Vec3(7, 4.4, -12));
  world.addBox(Vec3(-7, 0, -12), Vec3(-5, 4.4, -4));
  world.addBox(Vec3(5, 0, -12), Vec3(7, 4.4, -4));
  world.addBox(Vec3(-5, 2.4, -12), Vec3(5, 4.4, -4));  // ceiling
  world.commit();
}

bool insideRoom(const Vec3& p) {
  return p.x() > -5 && p.x() < 5 && p.z() > -12 && p.z() < kRoomFrontZ && p.y() < 2.4;
}

struct DoorRun {
  std::vector<FrameRecord> frames;
  int unseenInRoomFrames = 0;  // frames with the target in the room and out of sight
};

DoorRun walkThroughTheDoor(bool cuts) {
  PlannerConfig config = fastTestConfig();
  config.cuts.enabled = cuts;
  // Collisions cost five times the default, so that no plan takes the camera through the
  // walls after the target: the camera stays outside, as it would outside a real building.
  config.costs.weights.collision = 5;
  BoxWorld world;
  buildRoom(world);
  // In through the door, then across the room to its left; 15.6 m at 1.5 m/s.
  const ScriptedTarget target({Vec3(0, 0, 4), Vec3(0, 0, -7), Vec3(-3, 0, -9), Vec3(-3, 0, -9.5)},
                              1.5);
  DoorRun run;
  run.frames = runTracker(world, config, target);
  for (const FrameRecord& f : run.frames)
    if (f.target.position.z() < kRoomFrontZ - 0.4 && f.visibility == 0) ++run.unseenInRoomFrames;
  return run;
}

TEST(TrackerEditorCut, TheCameraCutsIntoTheRoomTheTargetEntered) {
  const DoorRun run = walkThroughTheDoor(true);
  ASSERT_FALSE(run.frames.empty());
  const PlannerConfig config = fastTestConfig();
  int cutFrame = -1;
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const FrameRecord& f = run.frames[i];
    if (f.pose.cut != CutReason::None) {
      EXPECT_EQ(f.pose.cut, CutReason::Editor) << "frame " << i;
      if (cutFrame < 0) cutFrame = static_cast<int>(i);
    }
  }
  ASSERT_GT(cutFrame, 0) << "no editor cut";
  const FrameRecord& before = run.frames[cutFrame - 1];
  const FrameRecord& at = run.frames[cutFrame];
  EXPECT_EQ(at.stats.editorCuts, before.stats.editorCuts + 1);
  EXPECT_EQ(at.stats.teleportCuts, 0u);
  EXPECT_LT(at.target.position.z(), kRoomFrontZ) << "a cut before the target was in the room";
  EXPECT_TRUE(insideRoom(at.pose.position));
  EXPECT_EQ(at.visibility, 1.0);
  const Vec3 centre = at.target.position + config.target.offsetM;
  EXPECT_TRUE(cutKeepsContinuity(before.pose.position, at.pose.position, centre, at.target.velocity,
                                 config.cuts.minAngleDeg));
  // At most one cut per cuts.min_interval_s over the 10.4 s run.
  EXPECT_EQ(run.frames.back().stats.editorCuts, 1u);
  std::printf("editor cut at %.2f s (frame %d)\n", at.time, cutFrame);
}

TEST(TrackerEditorCut, CutsShortenTheTimeTheTargetIsUnseen) {
  const DoorRun with = walkThroughTheDoor(true);
  const DoorRun without = walkThroughTheDoor(false);
  ASSERT_FALSE(without.frames.empty());
  EXPECT_EQ(without.frames.back().stats.editorCuts, 0u);
  // Without editor cuts the camera outside is cut back only by the safety net once it has
  // drifted off past twice its reach (a lost-camera cut).
  for (const FrameRecord& f : without.frames) EXPECT_NE(f.pose.cut, CutReason::Editor);
  std::printf("unseen frames in the room: %d with cuts, %d without\n", with.unseenInRoomFrames,
              without.unseenInRoomFrames);
  EXPECT_LT(with.unseenInRoomFrames, without.unseenInRoomFrames);
}

}  // namespace
}  // namespace cinetrack::test
