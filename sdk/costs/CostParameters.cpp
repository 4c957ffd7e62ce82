// SPDX-License-Identifier: MIT
#include "sdk/costs/CostParameters.h"

namespace cinetrack {

CostParameters CostParameters::fromConfig(const PlannerConfig& config) {
  CostParameters p;
  p.weights = config.weights;
  p.distanceChangeLambda = config.distanceChangeLambda;
  p.decaySigma = config.decaySigma();
  p.decayFloor = config.decayFloor;
  p.distanceMin = config.distanceMin;
  p.distanceMax = config.distanceMax;
  return p;
}

}  // namespace cinetrack
