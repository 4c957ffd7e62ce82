/* SPDX-License-Identifier: MIT */
#pragma once
// One candidate track placed in the world: exactly the curve the evaluator scores and
// the camera then plays, so the tracker and every backend agree on it.
//
// position(u) = M(p(u)) + w_v(u) * c_v + w_a(u) * c_a, where p is the canonical Hermite
// curve, M the plan's AnimationTransform and the correction that of the plan's
// continuity rule (StartContinuity.h): zero under penalty, the start tangent swapped for
// the played velocity under C1, a fade from the played velocity and acceleration under
// blend.

#include <cstddef>

#include "sdk/evaluator/StartContinuity.h"
#include "sdk/math/Types.h"
#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {

struct EvaluationRequest;

class WorldTrack {
 public:
  // The candidate as sampled.
  WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform, double horizon);
  // The candidate under a continuity rule, for a camera playing this velocity (m/s) and
  // acceleration (m/s^2) at its start.
  WorldTrack(const CanonicalTrack& track, const AnimationTransform& transform,
             const StartContinuity& continuity, const Vec3& playedVelocity,
             const Vec3& playedAcceleration);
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
  // d^2q/dt^2 in m/s^2. Where the canonical curve crosses a half-axis plane M changes
  // its linear piece, so the velocity has a kink there and this is one-sided.
  Vec3 acceleration(double u) const;

 private:
  CanonicalTrack track_;
  AnimationTransform transform_;
  StartContinuity continuity_;
  StartContinuity::Corrections corrections_;
};

}  // namespace cinetrack
