/* SPDX-License-Identifier: MIT */
#pragma once
// The single-criterion costs of docs/DESIGN.md#costs, each in [0, 1], as plain functions so
// that the CPU evaluator, the tests and any reference scorer share one definition.

#include <algorithm>
#include <cmath>

#include "sdk/math/Types.h"

namespace cinetrack {

// Below this speed (m/s) a velocity has no meaningful direction: the transition cost is
// then 0 rather than an angle decided by noise.
constexpr double kTransitionMinSpeed = 0.05;

// The unsigned angle between two vectors in [0, pi]. atan2 of the cross and dot products
// stays accurate for nearly parallel vectors, where acos of a normalised dot product
// loses half its digits, and needs no normalisation (zero vectors give 0, not NaN).
inline double angleBetween(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Paper equation 4: how far the view direction turns between two time steps.
inline double viewAngleCost(const Vec3& viewBefore, const Vec3& viewAfter) {
  return angleBetween(viewBefore, viewAfter) / M_PI;
}

// Paper equation 5 with the decay E(x, lambda) = exp(-x / lambda) of the squared change
// of distance to the target between two time steps.
inline double distanceChangeCost(double distanceBefore, double distanceAfter, double lambda) {
  const double change = distanceBefore - distanceAfter;
  return 1.0 - std::exp(-(change * change) / lambda);
}

// Paper equation 6 with a ramp: 0 inside the preferred distance range (bounds included);
// outside, the distance beyond the nearer bound over rampM, at most 1. rampM 0 is the
// paper's step (1 anywhere outside). The ramp lets a camera a little inside the minimum
// in a doorway cost little while one far out costs the whole weight
// (docs/DESIGN.md#costs).
inline double distanceRangeCost(double distance, double distanceMin, double distanceMax,
                                double rampM) {
  const double excess = distance < distanceMin   ? distanceMin - distance
                        : distance > distanceMax ? distance - distanceMax
                                                 : 0.0;
  if (!(excess > 0)) return 0.0;
  return rampM > 0 ? std::min(excess / rampM, 1.0) : 1.0;
}

// Paper equation 9 times its weight: the turn between the velocity the camera is playing
// and a candidate's start velocity. Added once per track, not time-weighted.
inline double transitionCost(const Vec3& playedVelocity, const Vec3& candidateVelocity,
                             double weight) {
  if (playedVelocity.norm() < kTransitionMinSpeed ||
      candidateVelocity.norm() < kTransitionMinSpeed)
    return 0.0;
  return weight * angleBetween(playedVelocity, candidateVelocity) / M_PI;
}

// A change of the velocity by this much (m/s) or more costs costs.weights.velocity_change
// whole. Blend's fade removes the change with jerk of about 5.8 x the change / T_b^2
// (StartContinuity.h): 145 m/s^3 at 4 m/s and the default 0.4 s, where the static scenes'
// p95 lies (docs/RESULTS.md, "Smooth where nothing happens").
constexpr double kFullVelocityChangeMS = 4.0;

// How much a candidate changes the velocity the camera plays, in [0, weight]: linear in
// the size of the difference up to kFullVelocityChangeMS. Added once per track.
inline double velocityChangeCost(const Vec3& playedVelocity, const Vec3& candidateVelocity,
                                 double weight) {
  if (!(weight > 0)) return 0.0;
  const double change = (candidateVelocity - playedVelocity).norm();
  return weight * std::min(change / kFullVelocityChangeMS, 1.0);
}

// The once-per-track costs of a candidate starting with candidateVelocity where the camera
// plays playedVelocity: the turn (paper equation 9) and the velocity change, weighted.
inline double startCost(const Vec3& playedVelocity, const Vec3& candidateVelocity,
                        double transitionWeight, double velocityChangeWeight) {
  return transitionCost(playedVelocity, candidateVelocity, transitionWeight) +
         velocityChangeCost(playedVelocity, candidateVelocity, velocityChangeWeight);
}

}  // namespace cinetrack
