// SPDX-License-Identifier: MIT
#include "sdk/prediction/Predictor.h"

#include <cmath>
#include <string>

namespace cinetrack {

Vec3 Prediction::at(double t) const {
  if (positions.empty()) return Vec3::Zero();
  const double u = dt > 0.0 ? (t - t0) / dt : 0.0;
  const double last = static_cast<double>(positions.size() - 1);
  if (!(u > 0.0)) return positions.front();  // also catches NaN
  if (u >= last) return positions.back();
  const auto i = static_cast<size_t>(u);
  const double f = u - static_cast<double>(i);
  return positions[i] + f * (positions[i + 1] - positions[i]);
}

Status validatePredictionInput(const PredictionInput& input) {
  if (!std::isfinite(input.t0)) return invalidArgument("t0: not finite");
  if (!input.position.allFinite())
    return invalidArgument("position: a coordinate is NaN or infinite");
  if (!input.velocity.allFinite())
    return invalidArgument("velocity: a coordinate is NaN or infinite");
  if (!input.desiredVelocity.allFinite())
    return invalidArgument("desired_velocity: a coordinate is NaN or infinite");
  if (!std::isfinite(input.yawRate)) return invalidArgument("yaw_rate: not finite");
  if (!(input.dt > 0.0) || !std::isfinite(input.dt))
    return invalidArgument("dt: must be positive and finite, got " + std::to_string(input.dt));
  if (input.steps < 1 || input.steps > kMaxPredictionSteps)
    return invalidArgument("steps: must be in [1, " + std::to_string(kMaxPredictionSteps) +
                           "], got " + std::to_string(input.steps));
  return Status::ok();
}

Status Predictor::predictInto(const PredictionInput& input, const SceneSnapshot* scene,
                              Prediction& out) {
  Status valid = validatePredictionInput(input);
  if (!valid) return valid;
  out.t0 = input.t0;
  out.dt = input.dt;
  out.usedFallback = false;
  out.positions.resize(static_cast<size_t>(input.steps) + 1);
  return run(input, scene, out);
}

Result<Prediction> Predictor::predict(const PredictionInput& input, const SceneSnapshot* scene) {
  Prediction prediction;
  Status status = predictInto(input, scene, prediction);
  if (!status) return status;
  return prediction;
}

}  // namespace cinetrack
