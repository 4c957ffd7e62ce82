// SPDX-License-Identifier: MIT
#pragma once
// The re-plan schedule (docs/DESIGN.md#scheduling): whether a plan starting at a given
// time is due. Everything it reads is handed to due(); what it keeps is the time and
// behaviour of the last launch and whether a restart or a retry is pending, so it can be
// driven by a fake clock.

#include <cstdint>

#include "sdk/math/Types.h"
#include "sdk/planner/Planner.h"
#include "sdk/tracker/SightProbe.h"

namespace cinetrack {

struct ReplanSettings {
  // No two launches closer than this (s), except after a restart or with the camera
  // inside geometry; too small and plans that change nothing eat the plan budget.
  double minIntervalS = 0.1;
  // A plan at least this often (s).
  double intervalS = 0.25;
  // ... or once this fraction (0..1] of the played track has played.
  double progress = 0.1;
  // ... or once the target is this far (m) from where the played plan predicted it.
  double deviationM = 0.5;
};

// What the schedule reads about the frame in which a plan would be launched.
struct ScheduleInputs {
  double startTime = 0;  // s: where the plan would start
  double now = 0;        // s: the tracker's clock
  Vec3 targetPosition = Vec3::Zero();
  int32_t targetBehavior = 0;
  const PlanResult* played = nullptr;  // the plan being played, null before the first
  // What the sight probe found since the last launch: it looks at the end of a frame, so
  // its verdict reaches the schedule in the next frame's update.
  SightVerdict sight;
};

class ReplanSchedule {
 public:
  explicit ReplanSchedule(const ReplanSettings& settings) : settings_(settings) {}

  // After a reset or cut: the next plan is due at once, without the rate limit.
  void restart(int32_t targetBehavior);
  // A dropped or failed plan asks for another as soon as the rate limit allows.
  void requestRetry() { retryRequested_ = true; }
  bool due(const ScheduleInputs& in) const;
  // A plan starting at startTime was launched for a target showing targetBehavior.
  void launched(double startTime, int32_t targetBehavior);

  void setSettings(const ReplanSettings& settings) { settings_ = settings; }
  const ReplanSettings& settings() const { return settings_; }

 private:
  // Where the played plan expected the target to be at time now.
  static Vec3 expectedTargetAt(const PlanResult& played, double now);

  ReplanSettings settings_;
  bool restartPending_ = true;
  bool retryRequested_ = false;
  double lastLaunchStart_ = -1e300;
  int32_t behaviorAtLastLaunch_ = 0;
};

}  // namespace cinetrack
