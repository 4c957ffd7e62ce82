// SPDX-License-Identifier: MIT
// The player's orbit input through the whole tracker (Tracker::setLookInput): the shown
// camera turns at the stick's rate from the first frame, the plans take the request as
// their first goal, a wall stops the camera short of it, and after the idle time the
// camera recenters onto the planner's own track. The target stands still at the origin,
// so the sphere's centre is (0, 1.2, 0) throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

const Vec3 kCentre(0, 1.2, 0);
constexpr double kDt = 1.0 / 60.0;

double azimuthOf(const Vec3& camera) {
  return OrbitInput::orbitOf(camera - kCentre).azimuth;
}

double wrap(double a) {
  return std::remainder(a, 2 * M_PI);
}

class TrackerOrbit : public ::testing::Test {
 protected:
  void SetUp() override { world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40)); }  // floor

  void start() {
    world.commit();
    PlannerConfig config = test::fastTestConfig();
    config.orbit.recenterIdleS = 1.0;
    config.orbit.recenterTimeS = 0.5;
    auto created = Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                                   sharedTbbWorkerPool(1));
    ASSERT_TRUE(created) << created.status().message();
    tracker = std::move(created).value();
    run(120);  // the planner settles on its camera
  }
  void run(int frames) {
    for (int f = 0; f < frames; ++f) ASSERT_TRUE(tracker->update(kDt, TargetState{}, pose));
  }

  BoxWorld world;
  std::unique_ptr<Tracker> tracker;
  CameraPose pose;
};

TEST_F(TrackerOrbit, TheStickTurnsTheCameraFromTheFirstFrameAndThePlansFollow) {
  start();
  ASSERT_TRUE(tracker->setLookInput(LookInput{LookMode::Rate, 1.0, 0, 0}));
  run(1);
  const double first = azimuthOf(pose.position);
  EXPECT_EQ(tracker->stats().lookState, static_cast<int>(OrbitInput::State::Steering));
  // The first frame showed the track's orbit turned by 1/60 rad; 29 frames more turn it
  // by 29/60 rad from there, whatever the plans do meanwhile.
  run(29);
  EXPECT_NEAR(wrap(first - azimuthOf(pose.position)), 29.0 / 60.0, 1e-9);
  const double held = azimuthOf(pose.position);
  ASSERT_TRUE(tracker->setLookInput(LookInput{LookMode::Rate, 0, 0, 0}));
  run(1);
  const double offsetAtRelease = tracker->stats().lookOffsetDeg;
  EXPECT_GT(offsetAtRelease, 5.0);
  // Idle for 0.9 s: the camera holds the request, and the plans made since aim at it.
  run(53);
  EXPECT_NEAR(wrap(azimuthOf(pose.position) - held), 0, 1e-9);
  const auto plan = tracker->currentPlan();
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->goal.index, 0);
  EXPECT_EQ(plan->goal.viewpoints.size(), tracker->viewpoints().size() + 1);
  EXPECT_NEAR(wrap(azimuthOf(plan->goal.position) - held), 0, 1e-9);
  EXPECT_LT(tracker->stats().lookOffsetDeg, 0.9 * offsetAtRelease)
      << "the played track came round towards the request";
}

TEST_F(TrackerOrbit, AfterTheIdleTimeTheCameraRecentersOntoTheTrack) {
  start();
  ASSERT_TRUE(tracker->setLookInput(LookInput{LookMode::Delta, 1.0, 0, 0}));
  run(1);
  // Idle 1.0 s, then 0.5 s of recentering.
  run(59);
  EXPECT_EQ(tracker->stats().lookState, static_cast<int>(OrbitInput::State::Steering));
  run(2);
  EXPECT_EQ(tracker->stats().lookState, static_cast<int>(OrbitInput::State::Recentering));
  run(30);
  EXPECT_EQ(tracker->stats().lookState, static_cast<int>(OrbitInput::State::Off));
  EXPECT_EQ(tracker->stats().lookOffsetDeg, 0);
  // The plans aim at the configured viewpoints again: the request is no longer among
  // them, so the goal is one of the configured eight.
  run(30);
  const auto plan = tracker->currentPlan();
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->goal.viewpoints.size(), tracker->viewpoints().size());
}

TEST_F(TrackerOrbit, AWallStopsTheCameraOutsideIt) {
  // Its face is the plane x = -1.5, on the target's left; the camera of radius 0.2 keeps
  // to x >= -1.3. The stick turns the view right, the camera towards -x.
  world.addBox(Vec3(-2.5, 0, -10), Vec3(-1.5, 4, 10));
  start();
  ASSERT_TRUE(tracker->setLookInput(LookInput{LookMode::Rate, 2.0, 0, 0}));
  bool blocked = false;
  for (int f = 0; f < 120; ++f) {
    run(1);
    ASSERT_GE(pose.position.x(), -1.3) << "frame " << f;
    blocked = blocked || tracker->stats().lookBlocked;
  }
  EXPECT_TRUE(blocked);
}

TEST_F(TrackerOrbit, NonFiniteInputIsRefusedByName) {
  start();
  const Status s = tracker->setLookInput(LookInput{LookMode::Rate, 0, NAN, 0});
  EXPECT_EQ(s.code(), StatusCode::InvalidArgument);
  EXPECT_NE(s.message().find("look_input.pitch"), std::string::npos) << s.message();
  const Vec3 before = pose.position;
  run(1);
  EXPECT_EQ(tracker->stats().lookState, static_cast<int>(OrbitInput::State::Off));
  EXPECT_LT((pose.position - before).norm(), 0.1);
}

}  // namespace
}  // namespace cinetrack
