// SPDX-License-Identifier: MIT
// The aim (sdk/tracker/Aim.h): the look-at point at the centre or smoothed towards it,
// a zero-roll orientation looking along -Z at it, and the last orientation kept where
// looking straight down leaves roll undefined.
#include "sdk/tracker/Aim.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cinetrack {
namespace {

TEST(Aim, WithoutDampingItLooksAtTheCentre) {
  Aim aim(0.0);
  EXPECT_EQ(aim.follow(Vec3(1, 2, 3), 0.1), Vec3(1, 2, 3));
  EXPECT_EQ(aim.follow(Vec3(4, 5, 6), 0.1), Vec3(4, 5, 6));
}

TEST(Aim, DampingMovesTowardsTheCentreWithItsTimeConstant) {
  Aim aim(1.0);
  aim.follow(Vec3::Zero(), 0.1);  // the first frame looks at the centre itself
  aim.orient(Vec3(0, 0, 5));
  const Vec3 next = aim.follow(Vec3(10, 0, 0), 1.0);
  EXPECT_NEAR(next.x(), 10.0 * (1.0 - std::exp(-1.0)), 1e-12);
  aim.restart();
  EXPECT_EQ(aim.follow(Vec3(3, 0, 0), 1.0), Vec3(3, 0, 0));
}

TEST(Aim, TheOrientationLooksAlongMinusZAtTheLookAtPointWithZeroRoll) {
  Aim aim(0.0);
  aim.follow(Vec3(0, 0, -10), 0.1);
  const Quat q = aim.orient(Vec3::Zero());
  const Vec3 forward = q * Vec3(0, 0, -1);
  const Vec3 right = q * Vec3(1, 0, 0);
  EXPECT_NEAR((forward - Vec3(0, 0, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(right.y(), 0.0, 1e-12);  // zero roll
}

TEST(Aim, StraightDownKeepsTheLastOrientation) {
  Aim aim(0.0);
  aim.follow(Vec3(5, 0, 0), 0.1);
  const Quat before = aim.orient(Vec3::Zero());
  aim.follow(Vec3(0, -3, 0), 0.1);
  const Quat after = aim.orient(Vec3::Zero());
  EXPECT_EQ(before.coeffs(), after.coeffs());
}

}  // namespace
}  // namespace cinetrack
