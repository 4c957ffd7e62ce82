// SPDX-License-Identifier: MIT
#include "sdk/tracker/ReplanSchedule.h"

#include <algorithm>
#include <vector>

namespace cinetrack {

void ReplanSchedule::restart(int32_t targetBehavior) {
  restartPending_ = true;
  retryRequested_ = false;
  behaviorAtLastLaunch_ = targetBehavior;
  lastLaunchStart_ = -1e300;
}

void ReplanSchedule::launched(double startTime, int32_t targetBehavior) {
  lastLaunchStart_ = startTime;
  behaviorAtLastLaunch_ = targetBehavior;
  restartPending_ = false;
  retryRequested_ = false;
}

Vec3 ReplanSchedule::expectedTargetAt(const PlanResult& played, double now) {
  const std::vector<Vec3>& path = played.predictedPath;
  const double dt = played.horizon / (path.size() - 1);
  const double x = std::clamp((now - played.startTime) / dt, 0.0, double(path.size() - 1));
  const size_t i = std::min(static_cast<size_t>(x), path.size() - 2);
  return path[i] + (x - i) * (path[i + 1] - path[i]);
}

bool ReplanSchedule::due(const ScheduleInputs& in) const {
  if (restartPending_ || in.sight.cameraInside) return true;
  const double sinceLaunch = in.startTime - lastLaunchStart_;
  if (sinceLaunch < settings_.minIntervalS) return false;
  if (retryRequested_ || in.sight.occlusionOnset || !in.played) return true;
  if (sinceLaunch >= settings_.intervalS) return true;
  const PlanResult& played = *in.played;
  if ((in.startTime - played.startTime) / played.horizon >= settings_.progress) return true;
  if (in.targetBehavior != behaviorAtLastLaunch_) return true;
  return (in.targetPosition - expectedTargetAt(played, in.now)).norm() > settings_.deviationM;
}

}  // namespace cinetrack
