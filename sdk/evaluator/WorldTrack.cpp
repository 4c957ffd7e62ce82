#include "sdk/evaluator/WorldTrack.h"

#include "sdk/evaluator/EvaluationRequest.h"

namespace cinetrack {

WorldTrack::WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform,
                       double horizon)
    : track_(track), transform_(transform), horizon_(horizon) {}

WorldTrack::WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform,
                       double horizon, const Vec3& startVelocity)
    : WorldTrack(track, transform, horizon) {
  correction_ = horizon * startVelocity - sampledStartTangent(track, transform);
}

WorldTrack WorldTrack::fromRequest(const EvaluationRequest& request, size_t trackIndex) {
  const CanonicalTrack& track = (*request.tracks)[trackIndex];
  if (request.replacesStartVelocity())
    return WorldTrack(track, request.transform, request.horizon(), request.playedVelocity);
  return WorldTrack(track, request.transform, request.horizon());
}

Vec3 WorldTrack::sampledStartTangent(const CanonicalTrack& track,
                                     const AnimationTransform& transform) {
  return transform.tangentToWorld(Vec3::Zero(), track.startTangent);
}

Vec3 WorldTrack::position(double u) const {
  return transform_.toWorld(track_.position(u)) + HermiteBasis::at(u).h10 * correction_;
}

Vec3 WorldTrack::velocity(double u) const {
  const Vec3 dqdu = transform_.tangentToWorld(track_.position(u), track_.tangent(u)) +
                    HermiteBasis::at(u).d10 * correction_;
  return dqdu / horizon_;
}

}  // namespace cinetrack
