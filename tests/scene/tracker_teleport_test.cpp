// SPDX-License-Identifier: MIT
// Jumps of the target that the host does not announce with a reset (a respawn, a
// networking correction, a cutscene): the tracker notices them by itself
// (schedule.teleport_distance_m) and cuts as a reset would, while fast but continuous motion,
// long frames included, never looks like a jump.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

constexpr double kFrame = 1.0 / 60.0;

// A floor wide enough for a 46 m jump and a 30 m/s drive.
void buildOpenGround(BoxWorld& world) {
  world.addBox(Vec3(-200, -1, -200), Vec3(200, 0, 200));
  world.addBox(Vec3(3, 0, -8), Vec3(4, 3, -7));  // something to plan around
  world.commit();
}

std::unique_ptr<Tracker> makeTracker(BoxWorld& world, const PlannerConfig& config) {
  auto created = Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                                 sharedTbbWorkerPool(2));
  if (!created) {
    ADD_FAILURE() << created.status().message();
    return nullptr;
  }
  return std::move(created).value();
}

double distanceToSphere(const CameraPose& pose, const TargetState& target,
                        const PlannerConfig& config) {
  return (pose.position - (target.position + config.target.offsetM)).norm();
}

// A target walking along -Z at speed from start.
TargetState walking(const Vec3& start, double speed, double t) {
  TargetState s;
  s.velocity = Vec3(0, 0, -speed);
  s.desiredVelocity = s.velocity;
  s.position = start + t * s.velocity;
  return s;
}

struct JumpRun {
  uint64_t cuts = 0;
  double distanceAtJump = 0;  // camera to sphere centre, the frame of the jump
  double farthestAfter = 0;   // the largest such distance after the jump
  double backInRangeAfterS = -1;
  uint64_t plansAtJump = 0, plansAfterJumpFrame = 0;
};

// Walks for 3 s, jumps by `jump` without a reset, walks on for 6 s.
JumpRun runJump(const PlannerConfig& config, const Vec3& jump) {
  BoxWorld world;
  buildOpenGround(world);
  JumpRun run;
  auto tracker = makeTracker(world, config);
  if (!tracker) return run;
  CameraPose pose;
  const int jumpFrame = 180;
  for (int frame = 1; frame <= jumpFrame + 360; ++frame) {
    const double t = frame * kFrame;
    const Vec3 start = frame >= jumpFrame ? jump : Vec3::Zero();
    const TargetState target = walking(start, 1.5, t);
    if (frame == jumpFrame) run.plansAtJump = tracker->stats().plans;
    EXPECT_TRUE(tracker->update(kFrame, target, pose).isOk());
    if (frame < jumpFrame) continue;
    const double distance = distanceToSphere(pose, target, config);
    if (frame == jumpFrame) {
      run.distanceAtJump = distance;
      run.plansAfterJumpFrame = tracker->stats().plans;
    }
    run.farthestAfter = std::max(run.farthestAfter, distance);
    if (run.backInRangeAfterS < 0 && distance >= config.costs.distanceMinM &&
        distance <= config.costs.distanceMaxM)
      run.backInRangeAfterS = (frame - jumpFrame) * kFrame;
  }
  run.cuts = tracker->stats().teleportCuts;
  return run;
}

TEST(TrackerTeleport, UnannouncedJumpCutsBackIntoTheDistanceRangeAtOnce) {
  const PlannerConfig config = fastTestConfig();
  const JumpRun run = runJump(config, Vec3(46, 0, 0));
  std::printf(
      "46 m jump: camera %.2f m from the target on the jump's frame, at most %.2f m after\n",
      run.distanceAtJump, run.farthestAfter);
  EXPECT_EQ(run.cuts, 1u);
  // The cut plans in the same update (sync), from the best viewpoint.
  EXPECT_EQ(run.plansAfterJumpFrame, run.plansAtJump + 1);
  EXPECT_GE(run.distanceAtJump, config.costs.distanceMinM);
  EXPECT_LE(run.distanceAtJump, config.costs.distanceMaxM);
  EXPECT_LE(run.farthestAfter, 2 * config.costs.distanceMaxM);
}

TEST(TrackerTeleport, AsyncCutShowsTheBestViewpointBeforeThePlanArrives) {
  PlannerConfig config = fastTestConfig();
  config.threads.async = true;
  BoxWorld world;
  buildOpenGround(world);
  auto tracker = makeTracker(world, config);
  ASSERT_TRUE(tracker);
  CameraPose pose;
  for (int frame = 1; frame <= 30; ++frame)
    ASSERT_TRUE(tracker->update(kFrame, walking(Vec3::Zero(), 1.5, frame * kFrame), pose).isOk());
  const TargetState jumped = walking(Vec3(0, 0, 46), 1.5, 31 * kFrame);
  ASSERT_TRUE(tracker->update(kFrame, jumped, pose).isOk());
  EXPECT_EQ(tracker->stats().teleportCuts, 1u);
  const double distance = distanceToSphere(pose, jumped, config);
  EXPECT_GE(distance, config.costs.distanceMinM);
  EXPECT_LE(distance, config.costs.distanceMaxM);
}

TEST(TrackerTeleport, ZeroTurnsTheDetectorOff) {
  PlannerConfig config = fastTestConfig();
  config.schedule.teleportDistanceM = 0;
  const JumpRun run = runJump(config, Vec3(46, 0, 0));
  EXPECT_EQ(run.cuts, 0u);
  // Without the cut the camera is still where it was: about 46 m away.
  EXPECT_GT(run.distanceAtJump, 30.0);
}

// A target that travels far over a few frames, each step under the limit (a networking
// correction spread out, a host moving the player along a spline at speed without
// telling its velocity): the camera is left behind and the distance to it is the signal.
TEST(TrackerTeleport, TargetDraggedAwayOverSeveralFramesIsCaughtByItsDistanceFromTheCamera) {
  const PlannerConfig config = fastTestConfig();
  BoxWorld world;
  buildOpenGround(world);
  auto tracker = makeTracker(world, config);
  ASSERT_TRUE(tracker);
  CameraPose pose;
  Vec3 offset = Vec3::Zero();
  int cutFrame = 0, backInRangeFrame = 0;
  for (int frame = 1; frame <= 300; ++frame) {
    if (frame > 120 && frame <= 130) offset.x() += 5.0;  // 50 m in ten frames
    TargetState target = walking(Vec3::Zero(), 1.5, frame * kFrame);
    target.position += offset;
    ASSERT_TRUE(tracker->update(kFrame, target, pose).isOk());
    if (cutFrame == 0 && tracker->stats().teleportCuts > 0) cutFrame = frame;
    const double distance = distanceToSphere(pose, target, config);
    // The cut comes mid-drag; what is left of it is followed by re-planning.
    if (cutFrame > 0) {
      EXPECT_LE(distance, config.schedule.teleportDistanceM) << "frame " << frame;
    }
    if (frame > 130 && backInRangeFrame == 0 && distance >= config.costs.distanceMinM &&
        distance <= config.costs.distanceMaxM)
      backInRangeFrame = frame;
  }
  std::printf("dragged 50 m in ten frames: cut at frame %d, back in range at frame %d\n", cutFrame,
              backInRangeFrame);
  EXPECT_EQ(tracker->stats().teleportCuts, 1u);
  EXPECT_GT(cutFrame, 120);
  EXPECT_LE(cutFrame, 130);
  ASSERT_GT(backInRangeFrame, 0) << "never back in the distance range";
  EXPECT_LE((backInRangeFrame - 130) * kFrame, config.tracks.horizonS + config.schedule.intervalS);
}

// A car at 30 m/s (0.5 m per 60 Hz frame), turning, with a few long frames (a 0.5 s
// hitch covers 15 m, a 1 s one 30 m, more than the limit): it moves no further than its
// speed says, and the camera keeps up, so nothing is taken for a jump.
TEST(TrackerTeleport, FastContinuousTargetNeverCuts) {
  PlannerConfig config = fastTestConfig();
  // The product's track count: 600 tracks cannot follow 30 m/s, and the camera they lose
  // is cut on purpose (docs/RELIABILITY.md).
  config.tracks.count = PlannerConfig{}.tracks.count;
  BoxWorld world;
  buildOpenGround(world);
  auto tracker = makeTracker(world, config);
  ASSERT_TRUE(tracker);
  CameraPose pose;
  const double speed = 30.0, turnRate = 0.15;  // rad/s: a 200 m radius
  double t = 0, farthest = 0;
  for (int frame = 1; frame <= 600; ++frame) {
    const double dt = frame == 200 ? 0.5 : frame == 400 ? 1.0 : kFrame;
    t += dt;
    const double heading = turnRate * t;
    const double radius = speed / turnRate;
    TargetState target;
    target.position = Vec3(radius * (1 - std::cos(heading)), 0, -radius * std::sin(heading));
    target.velocity = speed * Vec3(std::sin(heading), 0, -std::cos(heading));
    target.desiredVelocity = target.velocity;
    target.yawRate = -turnRate;
    ASSERT_TRUE(tracker->update(dt, target, pose).isOk());
    farthest = std::max(farthest, distanceToSphere(pose, target, config));
    ASSERT_EQ(tracker->stats().teleportCuts, 0u) << "frame " << frame << ", t = " << t;
  }
  std::printf("30 m/s for %.1f s: the camera at most %.2f m from the target\n", t, farthest);
  EXPECT_LT(farthest, config.schedule.teleportDistanceM);
}

// A host that starts the camera far out on purpose (ct_tracker_reset with a camera
// position) lets it fly in: the distance check waits until the camera has come within
// the limit once.
TEST(TrackerTeleport, ResetWithADistantCameraIsNotCut) {
  const PlannerConfig config = fastTestConfig();
  BoxWorld world;
  buildOpenGround(world);
  auto tracker = makeTracker(world, config);
  ASSERT_TRUE(tracker);
  const Vec3 farCamera(0, 10, 40);
  ASSERT_TRUE(tracker->reset(walking(Vec3::Zero(), 1.5, 0), &farCamera).isOk());
  CameraPose pose;
  double closest = 1e300;
  for (int frame = 1; frame <= 300; ++frame) {
    const TargetState target = walking(Vec3::Zero(), 1.5, frame * kFrame);
    ASSERT_TRUE(tracker->update(kFrame, target, pose).isOk());
    closest = std::min(closest, distanceToSphere(pose, target, config));
  }
  EXPECT_EQ(tracker->stats().teleportCuts, 0u);
  EXPECT_LT(closest, config.costs.distanceMaxM);  // it did fly in
}

// A jump under the limit is not cut: re-planning brings the camera back, well within
// one plan, and never carries it further away than the jump left it.
TEST(TrackerTeleport, JumpUnderTheLimitIsFollowedByReplanning) {
  const PlannerConfig config = fastTestConfig();
  for (const Vec3& jump : {Vec3(20, 0, 0), Vec3(0, 0, -20), Vec3(0, 0, 20)}) {
    const JumpRun run = runJump(config, jump);
    std::printf(
        "20 m jump along (%.0f, %.0f, %.0f): %.2f m away, at most %.2f m, back after %.3f s\n",
        jump.x(), jump.y(), jump.z(), run.distanceAtJump, run.farthestAfter, run.backInRangeAfterS);
    EXPECT_EQ(run.cuts, 0u);
    EXPECT_GE(run.backInRangeAfterS, 0.0) << "never back in the distance range";
    EXPECT_LE(run.backInRangeAfterS, config.tracks.horizonS + config.schedule.intervalS);
    EXPECT_LE(run.farthestAfter, run.distanceAtJump + 0.5);
  }
}

TEST(TrackerTeleport, ConfigKeyParsesAndRoundTrips) {
  EXPECT_EQ(PlannerConfig{}.schedule.teleportDistanceM, 24.0);
  const auto off = parsePlannerConfig(R"({"schedule": {"teleport_distance_m": 0}})");
  ASSERT_TRUE(off.isOk()) << off.status().message();
  EXPECT_EQ(off.value().schedule.teleportDistanceM, 0.0);
  const auto negative = parsePlannerConfig(R"({"schedule": {"teleport_distance_m": -1}})");
  ASSERT_FALSE(negative.isOk());
  EXPECT_NE(negative.status().message().find("schedule.teleport_distance_m"), std::string::npos);
  PlannerConfig c;
  c.schedule.teleportDistanceM = 12.5;
  const auto again = parsePlannerConfig(plannerConfigToJson(c).c_str());
  ASSERT_TRUE(again.isOk()) << again.status().message();
  EXPECT_EQ(again.value().schedule.teleportDistanceM, 12.5);
}

}  // namespace
}  // namespace cinetrack::test
