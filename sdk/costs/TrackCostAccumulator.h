#pragma once
// Sums one track's time-weighted costs step by step (SPEC decision 5):
//   cost = sum over k = 1..steps of C(t_k) * weight(t_k) * dt,
// where the per-step criteria (occlusion, collision, distance range) are taken at t_k and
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
      : parameters_(parameters), inverseSamples_(1.0 / targetSamples) {}

  // viewVector: D(t_i) = sphere centre - camera at the plan's start (k = 0).
  void start(const Vec3& viewVector) {
    previousView_ = viewVector;
    previousDistance_ = viewVector.norm();
    occlusion_ = collision_ = distanceRange_ = viewAngle_ = distanceChange_ = 0;
  }

  // One step k >= 1: D(t_k), the number of occluded and collided rays out of the
  // target samples, and weight(t_k) * dt.
  void addStep(const Vec3& viewVector, int occluded, int collided, double weightDt) {
    const double distance = viewVector.norm();
    occlusion_ += occluded * inverseSamples_ * weightDt;
    collision_ += collided * inverseSamples_ * weightDt;
    distanceRange_ +=
        distanceRangeCost(distance, parameters_.distanceMin, parameters_.distanceMax) * weightDt;
    viewAngle_ += viewAngleCost(previousView_, viewVector) * weightDt;
    distanceChange_ +=
        distanceChangeCost(previousDistance_, distance, parameters_.distanceChangeLambda) *
        weightDt;
    previousView_ = viewVector;
    previousDistance_ = distance;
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
    c.total = c.occlusion + c.collision + c.distanceRange + c.viewAngle + c.distanceChange +
              c.transition;
    return c;
  }

 private:
  const CostParameters& parameters_;
  double inverseSamples_;
  Vec3 previousView_ = Vec3::Zero();
  double previousDistance_ = 0;
  double occlusion_ = 0, collision_ = 0, distanceRange_ = 0, viewAngle_ = 0,
         distanceChange_ = 0;
};

}  // namespace cinetrack
