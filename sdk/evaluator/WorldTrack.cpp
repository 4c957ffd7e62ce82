// SPDX-License-Identifier: MIT
#include "sdk/evaluator/WorldTrack.h"

#include "sdk/evaluator/EvaluationRequest.h"

namespace cinetrack {

WorldTrack::WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform,
                       double horizon)
    : track_(track), transform_(transform) {
  continuity_.horizon = horizon;
}

WorldTrack::WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform,
                       const StartContinuity& continuity, const Vec3& playedVelocity,
                       const Vec3& playedAcceleration)
    : track_(track),
      transform_(transform),
      continuity_(continuity),
      corrections_(continuity.corrections(track, transform, playedVelocity, playedAcceleration)) {}

WorldTrack WorldTrack::fromRequest(const EvaluationRequest& request, size_t trackIndex) {
  return WorldTrack((*request.tracks)[trackIndex], request.transform, request.startContinuity(),
                    request.playedVelocity, request.playedAcceleration);
}

Vec3 WorldTrack::sampledStartTangent(const CanonicalTrack& track,
                                     const AnimationTransform& transform) {
  return transform.tangentToWorld(Vec3::Zero(), track.startTangent);
}

Vec3 WorldTrack::position(double u) const {
  return StartContinuity::corrected(transform_.toWorld(track_.position(u)), continuity_.weights(u),
                                    corrections_);
}

Vec3 WorldTrack::velocity(double u) const {
  const StartContinuityWeights w = continuity_.weights(u);
  const Vec3 dqdu = transform_.tangentToWorld(track_.position(u), track_.tangent(u)) +
                    w.velocityRate * corrections_.velocity +
                    w.accelerationRate * corrections_.acceleration;
  return dqdu / continuity_.horizon;
}

Vec3 WorldTrack::acceleration(double u) const {
  const StartContinuityWeights w = continuity_.weights(u);
  const Vec3 d2qdu2 =
      transform_.curvatureToWorld(track_.position(u), track_.tangent(u), track_.curvature(u)) +
      w.velocityCurvature * corrections_.velocity +
      w.accelerationCurvature * corrections_.acceleration;
  return d2qdu2 / (continuity_.horizon * continuity_.horizon);
}

}  // namespace cinetrack
