// SPDX-License-Identifier: MIT
// The re-plan schedule (sdk/tracker/ReplanSchedule.h) on a fake clock: every trigger,
// the rate limit, and the sight verdicts that bypass it or wait for it.
#include <gtest/gtest.h>

#include <memory>

#include "sdk/tracker/ReplanSchedule.h"

namespace cinetrack {
namespace {

ReplanSettings settings() {
  ReplanSettings s;
  s.minIntervalS = 0.1;
  s.intervalS = 0.25;
  s.progress = 0.1;
  s.deviationM = 0.5;
  return s;
}

// A played plan starting at startTime over a 5 s horizon, predicting the target still at
// the origin.
std::unique_ptr<PlanResult> playedFrom(double startTime) {
  auto plan = std::make_unique<PlanResult>();
  plan->startTime = startTime;
  plan->horizon = 5.0;
  plan->predictedPath.assign(101, Vec3::Zero());
  return plan;
}

ScheduleInputs inputsAt(double t, const PlanResult* played) {
  ScheduleInputs in;
  in.startTime = t;
  in.now = t;
  in.played = played;
  return in;
}

TEST(ReplanSchedule, ARestartIsDueAtOnceAndALaunchClearsIt) {
  ReplanSchedule schedule(settings());
  schedule.restart(0);
  EXPECT_TRUE(schedule.due(inputsAt(0.0, nullptr)));
  schedule.launched(0.0, 0);
  const auto played = playedFrom(0.0);
  EXPECT_FALSE(schedule.due(inputsAt(0.05, played.get())));
}

TEST(ReplanSchedule, TheIntervalFiresAndNothingFiresBeforeIt) {
  ReplanSchedule schedule(settings());
  schedule.launched(0.0, 0);
  const auto played = playedFrom(0.0);
  EXPECT_FALSE(schedule.due(inputsAt(0.24, played.get())));
  EXPECT_TRUE(schedule.due(inputsAt(0.25, played.get())));
}

TEST(ReplanSchedule, ProgressFiresOnceTheShareOfTheTrackHasPlayed) {
  ReplanSettings s = settings();
  s.intervalS = 100.0;  // only progress can fire
  ReplanSchedule schedule(s);
  schedule.launched(0.0, 0);
  const auto played = playedFrom(0.0);
  EXPECT_FALSE(schedule.due(inputsAt(0.49, played.get())));
  EXPECT_TRUE(schedule.due(inputsAt(0.5, played.get())));
}

TEST(ReplanSchedule, ABehaviourChangeAndADeviationFireAfterTheRateLimit) {
  ReplanSchedule schedule(settings());
  schedule.launched(0.0, 3);
  const auto played = playedFrom(0.0);
  ScheduleInputs in = inputsAt(0.15, played.get());
  in.targetBehavior = 3;
  EXPECT_FALSE(schedule.due(in));
  in.targetBehavior = 4;
  EXPECT_TRUE(schedule.due(in));
  in.targetBehavior = 3;
  in.targetPosition = Vec3(0.6, 0, 0);  // 0.6 m from the predicted origin
  EXPECT_TRUE(schedule.due(in));
  in.startTime = in.now = 0.05;  // within the rate limit, nothing fires
  EXPECT_FALSE(schedule.due(in));
}

TEST(ReplanSchedule, NothingPlayingIsDueOnceTheRateLimitAllows) {
  ReplanSchedule schedule(settings());
  schedule.launched(0.0, 0);
  EXPECT_FALSE(schedule.due(inputsAt(0.05, nullptr)));
  EXPECT_TRUE(schedule.due(inputsAt(0.1, nullptr)));
}

TEST(ReplanSchedule, ARetryWaitsForTheRateLimitAndALaunchClearsIt) {
  ReplanSchedule schedule(settings());
  schedule.launched(0.0, 0);
  const auto played = playedFrom(0.0);
  schedule.requestRetry();
  EXPECT_FALSE(schedule.due(inputsAt(0.05, played.get())));
  EXPECT_TRUE(schedule.due(inputsAt(0.1, played.get())));
  schedule.launched(0.1, 0);
  EXPECT_FALSE(schedule.due(inputsAt(0.2, played.get())));
}

TEST(ReplanSchedule, TheCameraInsideBypassesTheRateLimitAnOcclusionOnsetDoesNot) {
  ReplanSchedule schedule(settings());
  schedule.launched(0.0, 0);
  const auto played = playedFrom(0.0);
  ScheduleInputs in = inputsAt(0.02, played.get());
  in.sight.occlusionOnset = true;
  EXPECT_FALSE(schedule.due(in));
  in.startTime = in.now = 0.1;
  EXPECT_TRUE(schedule.due(in));
  in = inputsAt(0.02, played.get());
  in.sight.cameraInside = true;
  EXPECT_TRUE(schedule.due(in));
}

TEST(SightVerdict, MergedVerdictsKeepEveryOnset) {
  SightVerdict held;
  held.merge(SightVerdict{true, false});
  held.merge(SightVerdict{false, true});
  held.merge(SightVerdict{});
  EXPECT_TRUE(held.cameraInside);
  EXPECT_TRUE(held.occlusionOnset);
}

}  // namespace
}  // namespace cinetrack
