// SPDX-License-Identifier: MIT
// Cut detection (sdk/tracker/CutDetection.h): long frames, jumps beyond the reported
// speeds, a camera left behind once it came near, and a lost camera one horizon on.
#include <gtest/gtest.h>

#include "sdk/tracker/CutDetection.h"

namespace cinetrack {
namespace {

CutSettings settings(double teleportDistanceM = 10.0) {
  CutSettings s;
  s.teleportDistanceM = teleportDistanceM;
  s.horizonS = 5.0;
  return s;
}

TargetState at(const Vec3& position, const Vec3& velocity = Vec3::Zero()) {
  TargetState t;
  t.position = position;
  t.velocity = velocity;
  return t;
}

TEST(CutDetection, AFrameOfOneHorizonIsALongFrame) {
  const TargetState still = at(Vec3::Zero());
  EXPECT_EQ(cutBeforeAdvance(4.99, still, still, settings()), CutReason::None);
  EXPECT_EQ(cutBeforeAdvance(5.0, still, still, settings()), CutReason::LongFrame);
  // Even with jumps switched off: no played track reaches across it.
  EXPECT_EQ(cutBeforeAdvance(6.0, still, still, settings(0.0)), CutReason::LongFrame);
}

TEST(CutDetection, AJumpBeyondTheLimitIsCut) {
  const TargetState from = at(Vec3::Zero());
  EXPECT_EQ(cutBeforeAdvance(0.1, from, at(Vec3(9.9, 0, 0)), settings()), CutReason::None);
  EXPECT_EQ(cutBeforeAdvance(0.1, from, at(Vec3(10.1, 0, 0)), settings()), CutReason::TargetJumped);
  EXPECT_EQ(cutBeforeAdvance(0.1, from, at(Vec3(100, 0, 0)), settings(0.0)), CutReason::None);
}

TEST(CutDetection, TheReportedSpeedExcusesTheDistanceItCovers) {
  // 20 m/s for 1 s covers 20 m: 25 m is within 10 m of that.
  const TargetState from = at(Vec3::Zero(), Vec3(20, 0, 0));
  EXPECT_EQ(cutBeforeAdvance(1.0, from, at(Vec3(25, 0, 0)), settings()), CutReason::None);
  EXPECT_EQ(cutBeforeAdvance(1.0, from, at(Vec3(31, 0, 0)), settings()), CutReason::TargetJumped);
  // The faster of the two frames' speeds counts.
  EXPECT_EQ(cutBeforeAdvance(1.0, at(Vec3::Zero()), at(Vec3(25, 0, 0), Vec3(20, 0, 0)), settings()),
            CutReason::None);
}

TEST(CutDetection, ACameraStartedFarOutIsNotLeftBehindUntilItCameNear) {
  LeftBehindWatch watch;
  EXPECT_FALSE(watch.observe(30.0, settings()));  // started far out, flying in
  EXPECT_FALSE(watch.observe(8.0, settings()));   // came within 10 m
  EXPECT_TRUE(watch.observe(12.0, settings()));   // and then fell behind
  watch.restart();
  EXPECT_FALSE(watch.observe(12.0, settings()));
}

TEST(CutDetection, NoTeleportDistanceNeverLeavesTheCameraBehind) {
  LeftBehindWatch watch;
  EXPECT_FALSE(watch.observe(1.0, settings(0.0)));
  EXPECT_FALSE(watch.observe(1000.0, settings(0.0)));
}

TEST(CutDetection, ACameraIsLostPastTwiceItsReachOneHorizonAfterARestart) {
  EXPECT_FALSE(cameraIsLost(4.9, 100.0, 8.0, settings()));  // too soon after the restart
  EXPECT_FALSE(cameraIsLost(5.0, 16.0, 8.0, settings()));
  EXPECT_TRUE(cameraIsLost(5.0, 16.1, 8.0, settings()));
}

}  // namespace
}  // namespace cinetrack
