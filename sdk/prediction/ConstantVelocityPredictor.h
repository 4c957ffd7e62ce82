/* SPDX-License-Identifier: MIT */
#pragma once
// The fallback predictor: the target keeps its current velocity for the whole horizon,
// B(t0 + k dt) = position + velocity * k dt. Ignores the scene.
//
// A target standing still while the player already pushes the stick has no velocity yet
// but is about to move the way the input says; below kRestSpeed the desired velocity
// is used instead, so the first plan after a start already anticipates the move. With
// no input either, the target is predicted to stay where it is.

#include "sdk/prediction/Predictor.h"

namespace cinetrack {

class ConstantVelocityPredictor final : public Predictor {
 public:
  // 1 mm/s: below any intended motion, above the jitter of a physics body at rest.
  static constexpr double kRestSpeed = 1e-3;

  const char* name() const override { return "constant_velocity"; }

  // The velocity this predictor extrapolates with for a given input.
  static Vec3 effectiveVelocity(const PredictionInput& input);

  // Writes B for input into out.positions (already sized steps + 1); shared with the
  // predictors that fall back to it.
  static void extrapolate(const PredictionInput& input, Prediction& out);

 protected:
  Status run(const PredictionInput& input, const SceneSnapshot* scene, Prediction& out) override;
};

}  // namespace cinetrack
