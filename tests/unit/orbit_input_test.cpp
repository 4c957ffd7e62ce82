// SPDX-License-Identifier: MIT
// The orbit input stage (sdk/tracker/OrbitInput.h) on answers worked out by hand: the
// track's camera at (0, 1.2, 4) looks at the sphere's centre (0, 1.2, 0), so its orbit is
// azimuth 0, elevation 0, distance 4, and a yaw to the right moves it towards -x.
#include <gtest/gtest.h>

#include <cmath>

#include "sdk/tracker/OrbitInput.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

const Vec3 kPlayed(0, 1.2, 4);
const Vec3 kCentre(0, 1.2, 0);
constexpr double kDt = 0.25;  // a binary fraction: the idle clock adds up exactly

OrbitSettings settings() {
  OrbitSettings s;
  s.pitchMinRad = -0.2;
  s.pitchMaxRad = 0.5;
  s.recenterIdleS = 1.0;
  s.recenterTimeS = 1.0;
  s.distanceMinM = 2.0;
  s.distanceMaxM = 6.0;
  s.cameraRadius = 0.2f;
  return s;
}

LookInput stick(double yaw, double pitch = 0, double zoom = 0) {
  return LookInput{LookMode::Rate, yaw, pitch, zoom};
}
LookInput mouse(double yaw, double pitch = 0, double zoom = 0) {
  return LookInput{LookMode::Delta, yaw, pitch, zoom};
}

Vec3 onOrbit(double azimuth, double elevation, double distance) {
  return OrbitInput::positionOf(Orbit{azimuth, elevation, distance}, kCentre);
}

class OrbitInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  }
  const RaySnapshot& rays() {
    if (!committed) {
      world.commit();
      committed = true;
    }
    return *world.scene().snapshot()->rays;
  }
  BoxWorld world;
  bool committed = false;
  OrbitInput orbit{settings()};
};

TEST_F(OrbitInputTest, WithoutInputTheTrackIsShownAsItIs) {
  for (int frame = 0; frame < 10; ++frame)
    EXPECT_EQ(orbit.apply(rays(), kPlayed, kCentre, kDt), kPlayed);
  EXPECT_EQ(orbit.state(), OrbitInput::State::Off);
  EXPECT_FALSE(orbit.goalViewpoint(Vec3(0, 0, -1)));
}

TEST_F(OrbitInputTest, AStickTurnsTheShownCameraInTheFirstFrame) {
  orbit.setInput(stick(1.0));  // 1 rad/s to the right
  Vec3 shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.25, 0, 4)).norm(), 0, 1e-12);
  EXPECT_NEAR(orbit.offsetDeg(), 0.25 * 180 / M_PI, 1e-9);
  // The track stays where it is: after 4 frames the offset is the whole turn, 1 rad.
  for (int frame = 1; frame < 4; ++frame) shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-1.0, 0, 4)).norm(), 0, 1e-12);
  EXPECT_NEAR(orbit.offsetDeg(), 180 / M_PI, 1e-9);
  EXPECT_EQ(orbit.state(), OrbitInput::State::Steering);
}

TEST_F(OrbitInputTest, PitchStopsAtItsLimit) {
  orbit.setInput(stick(0, 1.0));  // 1 rad/s up, limit 0.5 rad: reached in 2 frames
  Vec3 shown;
  for (int frame = 0; frame < 6; ++frame) shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(0, 0.5, 4)).norm(), 0, 1e-12);
  orbit.setInput(stick(0, -4.0));  // down: -1 rad a frame, limit -0.2 rad (0.4 m over the floor)
  shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(0, -0.2, 4)).norm(), 0, 1e-12);
}

TEST_F(OrbitInputTest, MouseDeltasAddUpAndAreSpentOnce) {
  orbit.setInput(mouse(0.1));
  orbit.setInput(mouse(0.1, 0.2));
  Vec3 shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.2, 0.2, 4)).norm(), 0, 1e-12);
  // No new delta: the camera holds its direction about the centre.
  shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.2, 0.2, 4)).norm(), 0, 1e-12);
}

TEST_F(OrbitInputTest, ZoomScalesTheDistanceWithinTheRange) {
  orbit.setInput(mouse(0, 0, std::log(1.25)));
  Vec3 shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(0, 0, 5)).norm(), 0, 1e-12);
  orbit.setInput(mouse(0, 0, std::log(2.0)));  // 10 m asked, 6 m the range's far end
  shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(0, 0, 6)).norm(), 0, 1e-12);
}

TEST_F(OrbitInputTest, TheRequestIsTheGoalUntilTheRecenteringFadesItOut) {
  orbit.setInput(mouse(0.5));
  orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_TRUE(orbit.takeGoalChange());
  // The target faces -z, so its back is +z: the camera 0.5 rad to its left of behind.
  const auto goal = orbit.goalViewpoint(Vec3(0, 0, -1));
  ASSERT_TRUE(goal);
  EXPECT_NEAR(goal->azimuthDeg, -0.5 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(goal->elevationDeg, 0, 1e-9);
  EXPECT_NEAR(goal->distance, 4, 1e-12);
  // Idle 0.25, 0.5, 0.75: held. At 1.0 the recentering begins at weight 1; at 1.25 the
  // smoothstep of 0.25 is 0.15625, at 1.5 that of 0.5 is 0.5.
  Vec3 shown;
  for (int frame = 0; frame < 4; ++frame) shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.5, 0, 4)).norm(), 0, 1e-12);
  EXPECT_EQ(orbit.state(), OrbitInput::State::Recentering);
  EXPECT_TRUE(orbit.takeGoalChange());
  EXPECT_FALSE(orbit.goalViewpoint(Vec3(0, 0, -1)));
  shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.5 * 0.84375, 0, 4)).norm(), 0, 1e-12);
  shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.25, 0, 4)).norm(), 0, 1e-12);
  orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_EQ(orbit.apply(rays(), kPlayed, kCentre, kDt), kPlayed);
  EXPECT_EQ(orbit.state(), OrbitInput::State::Off);
  EXPECT_EQ(orbit.offsetDeg(), 0);
}

TEST_F(OrbitInputTest, InputDuringTheRecenteringSteersFromWhereTheCameraIs) {
  orbit.setInput(mouse(0.5));
  for (int frame = 0; frame < 7; ++frame) orbit.apply(rays(), kPlayed, kCentre, kDt);
  // Idle 1.5: shown at -0.25 rad. A delta of 0.1 takes it on from there.
  orbit.setInput(mouse(0.1));
  const Vec3 shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-0.35, 0, 4)).norm(), 0, 1e-12);
  EXPECT_EQ(orbit.state(), OrbitInput::State::Steering);
}

TEST_F(OrbitInputTest, ABlockedTurnStopsAtTheNearestClearDirection) {
  // A wall whose face is the plane x = -2: the orbit of radius 4 meets it at -30 degrees,
  // and a camera of radius 0.2 keeps clear of it up to x = -1.8, -26.7 degrees.
  world.addBox(Vec3(-2.5, 0, -1), Vec3(-2, 3, 10));
  const double clearLimit = std::asin(-1.8 / 4.0);
  // A quarter turn at once: half of it (-45 degrees) is blocked, a quarter of it,
  // -22.5 degrees (x = -1.53), is clear.
  orbit.setInput(mouse(M_PI / 2));
  Vec3 shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
  EXPECT_NEAR((shown - onOrbit(-M_PI / 8, 0, 4)).norm(), 0, 1e-12);
  // Pushing on with the stick never takes it past the clear limit.
  orbit.setInput(stick(1.0));
  for (int frame = 0; frame < 20; ++frame) {
    shown = orbit.apply(rays(), kPlayed, kCentre, kDt);
    const double azimuth = OrbitInput::orbitOf(shown - kCentre).azimuth;
    ASSERT_GE(azimuth, clearLimit) << "frame " << frame;
    ASSERT_GE(shown.x(), -1.8) << "frame " << frame;
  }
  EXPECT_LT(OrbitInput::orbitOf(shown - kCentre).azimuth, -M_PI / 8)
      << "the stick brought it nearer the wall than the first stop";
}

TEST_F(OrbitInputTest, NothingClearOnTheArcShowsTheTrack) {
  // A box round the track's camera's left: every point of the arc to the left is inside.
  world.addBox(Vec3(-10, 0, 0.5), Vec3(-0.5, 3, 10));
  orbit.setInput(mouse(M_PI / 2));
  EXPECT_EQ(orbit.apply(rays(), kPlayed, kCentre, kDt), kPlayed);
}

TEST_F(OrbitInputTest, ARestartDropsTheRequest) {
  orbit.setInput(stick(1.0));
  orbit.apply(rays(), kPlayed, kCentre, kDt);
  orbit.restart();
  EXPECT_EQ(orbit.apply(rays(), kPlayed, kCentre, kDt), kPlayed);
  EXPECT_EQ(orbit.state(), OrbitInput::State::Off);
}

}  // namespace
}  // namespace cinetrack
