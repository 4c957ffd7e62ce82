// SPDX-License-Identifier: MIT
// The transform M (docs/DESIGN.md#tracks) on points worked out by hand: end points, the
// half-axis scale picked by the sign of each canonical coordinate, and the degenerate
// frames (vertical z, goal at the start) that fall back to the target's heading.

#include <gtest/gtest.h>

#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {
namespace {

void expectNear(const Vec3& actual, const Vec3& expected, double tolerance = 1e-12) {
  EXPECT_LT((actual - expected).norm(), tolerance) << "actual " << actual.transpose()
                                                    << " expected " << expected.transpose();
}

HalfAxisScales scales(double plusX, double minusX, double plusY, double minusY) {
  HalfAxisScales s;
  s.value = {plusX, minusX, plusY, minusY};
  return s;
}

TEST(AnimationTransform, MapsCanonicalStartAndGoalOntoTheViewpoints) {
  const Vec3 qStart(1, 2, 3), qGoal(-4, 5, 0.5);
  const AnimationTransform m =
      AnimationTransform::build(qStart, qGoal, Vec3(0, 0, -1), 1.0, scales(0.3, 0.7, 1.2, 0.5));
  expectNear(m.toWorld(Vec3(0, 0, 0)), qStart);
  expectNear(m.toWorld(Vec3(0, 0, 1)), qGoal);
  // Every canonical track then runs from q_start to q_goal.
  const TrackSet set = TrackSet::sample(10, 5.0, 1);
  for (const CanonicalTrack& t : set.tracks()) {
    expectNear(m.toWorld(t.position(0.0)), qStart);
    expectNear(m.toWorld(t.position(1.0)), qGoal);
  }
}

TEST(AnimationTransform, HorizontalFrameAndHalfAxisScalesByHand) {
  // z = (0, 0, 4): length 4; x = up x z = (1, 0, 0); y = z x x = (0, 1, 0).
  const AnimationTransform m = AnimationTransform::build(
      Vec3(1, 2, 3), Vec3(1, 2, 7), Vec3(0, 0, -1), 1.0, scales(0.5, 0.25, 1.0, 0.75));
  expectNear(m.unitX(), Vec3(1, 0, 0));
  expectNear(m.unitY(), Vec3(0, 1, 0));
  EXPECT_DOUBLE_EQ(m.baseLength(), 4.0);
  // (0.5, -0.2, 0.5): z: 3 + 0.5 * 4 = 5; +x scale 0.5: 1 + 0.5 * 4 * 0.5 = 2;
  // -y scale 0.75: 2 - 0.2 * 4 * 0.75 = 1.4.
  expectNear(m.toWorld(Vec3(0.5, -0.2, 0.5)), Vec3(2, 1.4, 5));
  // (-0.5, 0.2, 0.25): -x scale 0.25: 1 - 0.5 * 4 * 0.25 = 0.5; +y scale 1: 2.8; z: 4.
  expectNear(m.toWorld(Vec3(-0.5, 0.2, 0.25)), Vec3(0.5, 2.8, 4));
  // The half-axis vectors carry their sign.
  expectNear(m.halfAxisVector(kPlusX), Vec3(2, 0, 0));
  expectNear(m.halfAxisVector(kMinusX), Vec3(-1, 0, 0));
  expectNear(m.halfAxisVector(kPlusY), Vec3(0, 4, 0));
  expectNear(m.halfAxisVector(kMinusY), Vec3(0, -3, 0));
}

TEST(AnimationTransform, GoalAlongWorldXGivesXOnMinusWorldZ) {
  // z dir (1, 0, 0): x = up x z = (0, 0, -1), y = z x x = (0, 1, 0): +y stays up.
  const AnimationTransform m = AnimationTransform::build(
      Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 0, -1), 1.0, scales(1, 1, 1, 1));
  expectNear(m.unitX(), Vec3(0, 0, -1));
  expectNear(m.unitY(), Vec3(0, 1, 0));
  expectNear(m.toWorld(Vec3(0.5, 0.25, 0.5)), Vec3(1, 0.5, -1));
}

TEST(AnimationTransform, TangentsUseTheScaleOfTheirPointOrOnTheAxisTheirOwnSign) {
  const AnimationTransform m = AnimationTransform::build(
      Vec3(0, 0, 0), Vec3(0, 0, 2), Vec3(0, 0, -1), 1.0, scales(0.5, 0.25, 1.0, 0.75));
  // At the origin the tangent (-1, 1, 3) uses -x (0.25) and +y (1.0):
  // (-1 * 2 * 0.25, 1 * 2 * 1.0, 3 * 2) = (-0.5, 2, 6).
  expectNear(m.tangentToWorld(Vec3::Zero(), Vec3(-1, 1, 3)), Vec3(-0.5, 2, 6));
  // Off the axis the point's signs decide: point (+0.1, -0.1) -> +x 0.5, -y 0.75.
  expectNear(m.tangentToWorld(Vec3(0.1, -0.1, 0.5), Vec3(-1, 1, 3)), Vec3(-1, 1.5, 6));
}

TEST(AnimationTransform, VerticalZUsesTheHeadingForX) {
  // z = (0, 3, 0) is vertical: x = up x heading = (0,1,0) x (0,0,-1) = (-1, 0, 0), and
  // y = z x x = (0,1,0) x (-1,0,0) = (0, 0, 1).
  const AnimationTransform m = AnimationTransform::build(
      Vec3(1, 1, 1), Vec3(1, 4, 1), Vec3(0, 0, -1), 1.0, scales(1, 1, 1, 1));
  expectNear(m.unitX(), Vec3(-1, 0, 0));
  expectNear(m.unitY(), Vec3(0, 0, 1));
  expectNear(m.toWorld(Vec3(0, 0, 1)), Vec3(1, 4, 1));
  // Base length 3: (0.1, 0.2, 0.5) -> (1 - 0.3, 1 + 1.5, 1 + 0.6).
  expectNear(m.toWorld(Vec3(0.1, 0.2, 0.5)), Vec3(0.7, 2.5, 1.6));
  // A heading with a vertical part only counts horizontally.
  const AnimationTransform tilted = AnimationTransform::build(
      Vec3(1, 1, 1), Vec3(1, 4, 1), Vec3(0, 5, -2), 1.0, scales(1, 1, 1, 1));
  expectNear(tilted.unitX(), Vec3(-1, 0, 0));
}

TEST(AnimationTransform, GoalAtStartKeepsRoomOfMinExtentAlongTheHeading) {
  // No z length: the frame comes from heading (1, 0, 0): x = up x h = (0, 0, -1),
  // z dir = h, y = h x x = (0, 1, 0); extents are tracks.min_extent_m = 1.5.
  const Vec3 q(2, 0, 2);
  const AnimationTransform m =
      AnimationTransform::build(q, q, Vec3(1, 0, 0), 1.5, scales(1.0, 0.5, 1.0, 1.0));
  EXPECT_DOUBLE_EQ(m.baseLength(), 1.5);
  expectNear(m.unitX(), Vec3(0, 0, -1));
  expectNear(m.unitY(), Vec3(0, 1, 0));
  expectNear(m.toWorld(Vec3(0, 0, 1)), q);  // the goal is the start
  // (-0.2, 0.4, 0.5): z adds nothing; -x (0.5): -0.2 * 1.5 * 0.5 along (0,0,-1) = +0.15
  // in world z; +y: 0.4 * 1.5 = 0.6.
  expectNear(m.toWorld(Vec3(-0.2, 0.4, 0.5)), Vec3(2, 0.6, 2.15));
  // A zero heading still gives a frame (looking along -z).
  const AnimationTransform still = AnimationTransform::build(q, q, Vec3::Zero(), 1.0, {});
  expectNear(still.unitX(), Vec3(-1, 0, 0));
  expectNear(still.unitY(), Vec3(0, 1, 0));
}

TEST(AnimationTransform, ShortMoveStillSpansMinExtentSideways) {
  // |q_goal - q_start| = 0.25 < tracks.min_extent_m = 1: x and y span 1, z keeps 0.25.
  const AnimationTransform m = AnimationTransform::build(
      Vec3(0, 0, 0), Vec3(0, 0, 0.25), Vec3(0, 0, -1), 1.0, scales(1, 1, 1, 1));
  EXPECT_DOUBLE_EQ(m.baseLength(), 1.0);
  expectNear(m.toWorld(Vec3(0.5, 0.5, 1)), Vec3(0.5, 0.5, 0.25));
}

}  // namespace
}  // namespace cinetrack
