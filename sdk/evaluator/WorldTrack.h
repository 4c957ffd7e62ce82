#pragma once
// One candidate track placed in the world: exactly the curve the evaluator scores and
// the camera then plays, so the tracker and every backend agree on it.
//
// position(u) = M(p(u)) + h10(u) * correction, where p is the canonical Hermite curve,
// M the plan's AnimationTransform and correction = 0, or with C1 continuity
// h * v_played - T, T = M's image of the start tangent (dq/du at u = 0). Hermite curves
// are linear in their tangents, so this swaps the candidate's own start tangent for the
// played velocity and leaves both end points and the end tangent alone.

#include <cstddef>

#include "sdk/math/Types.h"
#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {

struct EvaluationRequest;

class WorldTrack {
 public:
  // The candidate as sampled.
  WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform, double horizon);
  // The candidate starting with startVelocity (m/s) instead: C1 continuity.
  WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform, double horizon,
             const Vec3& startVelocity);
  // Track trackIndex of a request, with the request's continuity rule applied.
  static WorldTrack fromRequest(const EvaluationRequest& request, size_t trackIndex);

  // World start tangent dq/du at u = 0 of the track as sampled (T above). At the origin
  // the tangent's own signs pick the half-axis scales.
  static Vec3 sampledStartTangent(const CanonicalTrack& track,
                                  const AnimationTransform& transform);

  // u in [0, 1] spans the horizon.
  Vec3 position(double u) const;
  // dq/dt in m/s.
  Vec3 velocity(double u) const;

  const Vec3& startTangentCorrection() const { return correction_; }

 private:
  CanonicalTrack track_;
  AnimationTransform transform_;
  double horizon_;
  Vec3 correction_ = Vec3::Zero();
};

}  // namespace cinetrack
