/* SPDX-License-Identifier: MIT */
#pragma once
// Sums one track's time-weighted costs step by step (docs/DESIGN.md#costs):
//   cost = sum over k = 1..steps of C(t_k) * weight(t_k) * dt,
// where the per-step criteria (occlusion, collision, distance range) are taken at t_k
// (collision also on the segment (t_{k-1}, t_k) with swept collision, see addStep) and
// the pair criteria (view angle, distance change) on (t_{k-1}, t_k) with the weight of
// the pair's later end. Header-only and allocation-free: it runs once per track and
// step inside the evaluator's hot loop.

#include "sdk/costs/CostBreakdown.h"
#include "sdk/costs/CostParameters.h"
#include "sdk/costs/CostTerms.h"

namespace cinetrack {

class TrackCostAccumulator {
 public:
  TrackCostAccumulator(const CostParameters& parameters, int targetSamples)
      : parameters_(parameters),
        targetSamples_(targetSamples),
        inverseSamples_(1.0 / targetSamples) {}

  // viewVector: D(t_i) = sphere centre - camera at the plan's start (k = 0).
  void start(const Vec3& viewVector) {
    previousView_ = viewVector;
    previousDistance_ = viewVector.norm();
    occlusion_ = collision_ = distanceRange_ = viewAngle_ = distanceChange_ = 0;
  }

  // The collision criterion's count at a step: max(collided / N, crossed ? 1 : 0) as a
  // number of rays out of N. A crossed step, whose segment passes through a surface (its
  // sweep ray hit, EvaluationRequest::sweptCollision) or whose camera point is inside a
  // closed mesh (its inside probe read Collided), counts as if every target ray collided:
  // the camera is inside geometry for part of the step whatever the samples say. Shared
  // with the pruned evaluation, which must sum exactly the same terms.
  static int collisionCount(int collided, bool crossed, int targetSamples) {
    return crossed ? targetSamples : collided;
  }

  // The occlusion criterion's count at a step: the occluded rays, or every ray that is
  // not collided when the camera point is nearer the sphere's centre than
  // CostParameters::nearTarget. From there the rays reach the sphere's samples while the
  // character's body fills the view, which no ray can tell; the criterion prices it as
  // the target unseen. Only the cost reads this: the histograms, the visibility texture
  // and the ray counts keep what the rays saw. Shared with the pruned evaluation and the
  // GPU's cost shader, which must sum exactly the same terms.
  static int occlusionCount(int occluded, int collided, bool nearTarget, int targetSamples) {
    return nearTarget ? targetSamples - collided : occluded;
  }
  // Whether a camera point at this distance from the sphere's centre is near the target.
  bool isNearTarget(double distance) const { return distance < parameters_.nearTarget; }

  // One step k >= 1: D(t_k), the number of occluded and collided rays out of the
  // target samples, whether the step is crossed (see collisionCount), and weight(t_k) * dt.
  void addStep(const Vec3& viewVector, int occluded, int collided, bool crossed, double weightDt) {
    const double distance = viewVector.norm();
    occlusion_ += occlusionCount(occluded, collided, isNearTarget(distance), targetSamples_) *
                  inverseSamples_ * weightDt;
    collision_ += collisionCount(collided, crossed, targetSamples_) * inverseSamples_ * weightDt;
    distanceRange_ += distanceRangeCost(distance, parameters_.distanceMin, parameters_.distanceMax,
                                        parameters_.distanceRangeRamp) *
                      weightDt;
    viewAngle_ += viewAngleCost(previousView_, viewVector) * weightDt;
    distanceChange_ +=
        distanceChangeCost(previousDistance_, distance, parameters_.distanceChangeLambda) *
        weightDt;
    previousView_ = viewVector;
    previousDistance_ = distance;
  }

  // A step without a sweep ray (or whose sweep ray hit nothing).
  void addStep(const Vec3& viewVector, int occluded, int collided, double weightDt) {
    addStep(viewVector, occluded, collided, false, weightDt);
  }

  // The weighted breakdown; transition is already weighted (see transitionCost).
  CostBreakdown finish(double transition) const {
    const CostWeights& w = parameters_.weights;
    CostBreakdown c;
    c.occlusion = w.occlusion * occlusion_;
    c.collision = w.collision * collision_;
    c.distanceRange = w.distanceRange * distanceRange_;
    c.viewAngle = w.viewAngle * viewAngle_;
    c.distanceChange = w.distanceChange * distanceChange_;
    c.transition = transition;
    c.total = c.sum();
    return c;
  }

 private:
  const CostParameters& parameters_;
  int targetSamples_;
  double inverseSamples_;
  Vec3 previousView_ = Vec3::Zero();
  double previousDistance_ = 0;
  double occlusion_ = 0, collision_ = 0, distanceRange_ = 0, viewAngle_ = 0, distanceChange_ = 0;
};

}  // namespace cinetrack
