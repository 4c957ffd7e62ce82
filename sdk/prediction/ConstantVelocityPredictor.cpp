// SPDX-License-Identifier: MIT
#include "sdk/prediction/ConstantVelocityPredictor.h"

namespace cinetrack {

Vec3 ConstantVelocityPredictor::effectiveVelocity(const PredictionInput& input) {
  if (input.velocity.norm() < kRestSpeed) return input.desiredVelocity;
  return input.velocity;
}

void ConstantVelocityPredictor::extrapolate(const PredictionInput& input, Prediction& out) {
  const Vec3 velocity = effectiveVelocity(input);
  for (size_t k = 0; k < out.positions.size(); ++k)
    out.positions[k] = input.position + velocity * (static_cast<double>(k) * input.dt);
}

Status ConstantVelocityPredictor::run(const PredictionInput& input, const SceneSnapshot*,
                                      Prediction& out) {
  extrapolate(input, out);
  return Status::ok();
}

}  // namespace cinetrack
