// SPDX-License-Identifier: MIT
#include "sdk/tracker/CutDetection.h"

#include <algorithm>

namespace cinetrack {

namespace {

// The speeds the host reports excuse the distance they cover, so a long frame of a fast
// vehicle is not taken for a jump.
bool targetJumped(double dt, const TargetState& previous, const TargetState& now, double limitM) {
  if (limitM <= 0) return false;
  const double covered = std::max(previous.velocity.norm(), now.velocity.norm()) * dt;
  return (now.position - previous.position).norm() > limitM + covered;
}

}  // namespace

CutReason cutBeforeAdvance(double dt, const TargetState& previous, const TargetState& now,
                           const CutSettings& settings) {
  if (dt >= settings.horizonS) return CutReason::LongFrame;
  if (targetJumped(dt, previous, now, settings.teleportDistanceM)) return CutReason::TargetJumped;
  return CutReason::None;
}

bool cameraIsLost(double sinceRestartS, double distanceM, double reachM,
                  const CutSettings& settings) {
  if (sinceRestartS < settings.horizonS) return false;
  return distanceM > kLostCameraReachRatio * reachM;
}

bool LeftBehindWatch::observe(double distanceM, const CutSettings& settings) {
  const double limit = settings.teleportDistanceM;
  if (limit <= 0) return false;
  if (distanceM <= limit) {
    cameWithin_ = true;
    return false;
  }
  return cameWithin_;
}

}  // namespace cinetrack
