// SPDX-License-Identifier: MIT
// Framing (sdk/tracker/Framing.h): the zero-roll orientation that shows a point at a
// screen position, against hand-worked angles, and the dead zone.
#include "sdk/tracker/Framing.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cinetrack {
namespace {

constexpr double kPi = 3.14159265358979323846;

Quat yawPitch(double yaw, double pitch) {
  return Quat(Eigen::AngleAxisd(yaw, Vec3::UnitY())) *
         Quat(Eigen::AngleAxisd(pitch, Vec3::UnitX()));
}

void expectSameRotation(const Quat& a, const Quat& b) {
  EXPECT_NEAR(std::abs(a.dot(b)), 1.0, 1e-12)
      << a.coeffs().transpose() << " vs " << b.coeffs().transpose();
}

// 90 degrees vertical, square screen: tan(45) = 1, so x = 0.5 is the direction
// (0.5, 0, -1) in camera space. A point straight ahead along -Z is shown there by turning
// the camera left (positive yaw about +Y) by atan(0.5) = 26.565 degrees.
TEST(Framing, TurnsByTheAngleOfTheScreenOffset) {
  const auto q = Framing::showing(Vec3::Zero(), Vec3(0, 0, -10), {0.5, 0.0}, 90, 1.0);
  ASSERT_TRUE(q);
  expectSameRotation(*q, yawPitch(std::atan(0.5), 0));
  // Above the centre: the camera pitches down by atan(0.5).
  const auto down = Framing::showing(Vec3::Zero(), Vec3(0, 0, -10), {0.0, 0.5}, 90, 1.0);
  ASSERT_TRUE(down);
  expectSameRotation(*down, yawPitch(0, -std::atan(0.5)));
}

TEST(Framing, ShowsAnyPointWhereAskedWithZeroRoll) {
  const Vec3 eye(1, 1, 1), point(3, 2, -7);
  for (const ScreenPoint s : {ScreenPoint{1.0 / 3, -1.0 / 3}, ScreenPoint{-0.6, 0.2},
                              ScreenPoint{0.0, 0.0}, ScreenPoint{0.9, 0.9}}) {
    const auto q = Framing::showing(eye, point, s, 60, 2.0);
    ASSERT_TRUE(q) << s.x << " " << s.y;
    const auto seen = Framing::project(eye, *q, point, 60, 2.0);
    ASSERT_TRUE(seen);
    EXPECT_NEAR(seen->x, s.x, 1e-12);
    EXPECT_NEAR(seen->y, s.y, 1e-12);
    EXPECT_NEAR((*q * Vec3::UnitX()).y(), 0.0, 1e-12) << "the right vector stays horizontal";
  }
}

TEST(Framing, ProjectsWithTheFieldOfViewAndAspect) {
  // 60 degrees: tan(30) = 0.57735; aspect 2 doubles the horizontal extent. A point 10 m
  // ahead and 2 m right, 1 m up shows at (2 / (10 * 0.57735 * 2), 1 / (10 * 0.57735)).
  const auto p = Framing::project(Vec3::Zero(), Quat::Identity(), Vec3(2, 1, -10), 60, 2.0);
  ASSERT_TRUE(p);
  const double t = std::tan(kPi / 6);
  EXPECT_NEAR(p->x, 2.0 / (10 * t * 2), 1e-12);
  EXPECT_NEAR(p->y, 1.0 / (10 * t), 1e-12);
  EXPECT_FALSE(Framing::project(Vec3::Zero(), Quat::Identity(), Vec3(0, 0, 5), 60, 2.0))
      << "behind the camera";
}

TEST(Framing, StraightAboveHasNoZeroRollAnswerAndKeepsTheFallback) {
  EXPECT_FALSE(Framing::showing(Vec3::Zero(), Vec3(0, 5, 0), {0.3, 0.0}, 60, 1.5));
  Framing framing(FramingSettings{0.3, 0.0, 60, 1.5, 0, 0});
  const Quat fallback = yawPitch(0.2, 0.1);
  expectSameRotation(framing.orient(Vec3::Zero(), Vec3(0, 5, 0), fallback), fallback);
}

// A dead zone 0.4 wide around the centre: a point that drifts to x = 0.1 stays where it
// is on screen; one that drifts to x = 0.5 is brought back to the zone's edge, 0.2.
TEST(Framing, TheDeadZoneTurnsOnlyPastItsEdgeAndOnlyToTheEdge) {
  Framing framing(FramingSettings{0.0, 0.0, 90, 1.0, 0.4, 0.4});
  const Vec3 eye = Vec3::Zero();
  const Quat first = framing.orient(eye, Vec3(0, 0, -10), Quat::Identity());
  expectSameRotation(first, Quat::Identity());
  // x = 0.1 with the first orientation: 1 m right at 10 m.
  const Quat still = framing.orient(eye, Vec3(1, 0, -10), Quat::Identity());
  expectSameRotation(still, first);
  const Quat turned = framing.orient(eye, Vec3(5, 0, -10), Quat::Identity());
  const auto seen = Framing::project(eye, turned, Vec3(5, 0, -10), 90, 1.0);
  ASSERT_TRUE(seen);
  EXPECT_NEAR(seen->x, 0.2, 1e-12);
  EXPECT_NEAR(seen->y, 0.0, 1e-12);
  // After a restart the point is framed at the wanted position itself again.
  framing.restart();
  const auto centred = Framing::project(eye, framing.orient(eye, Vec3(5, 0, -10), Quat::Identity()),
                                        Vec3(5, 0, -10), 90, 1.0);
  ASSERT_TRUE(centred);
  EXPECT_NEAR(centred->x, 0.0, 1e-12);
}

TEST(Framing, TheCentreWithoutADeadZoneIsThePlainLookAt) {
  EXPECT_TRUE(FramingSettings{}.isPlainLookAt());
  EXPECT_FALSE((FramingSettings{0.1, 0, 60, 1, 0, 0}.isPlainLookAt()));
  EXPECT_FALSE((FramingSettings{0, 0, 60, 1, 0.2, 0}.isPlainLookAt()));
}

}  // namespace
}  // namespace cinetrack
