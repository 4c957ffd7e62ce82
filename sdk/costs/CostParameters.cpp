// SPDX-License-Identifier: MIT
#include "sdk/costs/CostParameters.h"

namespace cinetrack {

CostParameters CostParameters::fromConfig(const PlannerConfig& config) {
  CostParameters p;
  p.weights = config.costs.weights;
  p.distanceChangeLambda = config.costs.distanceChangeLambdaM2;
  p.decaySigma = config.decaySigma();
  p.decayFloor = config.costs.decayFloor;
  p.distanceMin = config.costs.distanceMinM;
  p.distanceMax = config.costs.distanceMaxM;
  p.distanceRangeRamp = config.costs.distanceRangeRampM;
  p.nearTarget = config.target.radiusM + config.costs.nearTargetMarginM;
  return p;
}

}  // namespace cinetrack
