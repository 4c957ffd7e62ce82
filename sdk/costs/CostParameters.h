/* SPDX-License-Identifier: MIT */
#pragma once
// The numbers that turn ray classes and view vectors into a track's cost (docs/DESIGN.md#costs), gathered from the config once per plan so that every evaluator backend scores
// with exactly the same parameters.

#include "sdk/config/PlannerConfig.h"

namespace cinetrack {

struct CostParameters {
  CostWeights weights;
  double distanceChangeLambda = 4e-3;  // m^2
  double decaySigma = 1.25;            // s, the time weight's standard deviation
  double decayFloor = 0.25;            // the time weight's limit far from t_i
  double distanceMin = 2.0;            // m
  double distanceMax = 8.0;            // m
  double distanceRangeRamp = 0.0;      // m beyond a bound to the range cost's full 1 (0: a step)
  // m from the sphere's centre: a camera point closer sees none of the target
  // (target.radius_m + costs.near_target_margin_m).
  double nearTarget = 1.0;

  static CostParameters fromConfig(const PlannerConfig& config);
};

}  // namespace cinetrack
