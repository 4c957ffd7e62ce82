/* SPDX-License-Identifier: MIT */
#pragma once
// Target anticipation (docs/DESIGN.md#prediction, paper section 4.1): every predictor turns the
// target's current state into B(t), the positions it is expected to pass over the
// planning horizon, sampled at the plan's own dt. The planner only ever sees that curve,
// so a physics predictor, a path the host supplies and the constant-velocity fallback
// are interchangeable behind this interface.

#include <vector>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/scene/Scene.h"

namespace cinetrack {

// Largest horizon a prediction accepts; protects against a corrupt step count turning
// into a huge allocation.
constexpr int kMaxPredictionSteps = 1 << 20;

struct PredictionInput {
  double t0 = 0.0;                      // the plan's start time t_i, seconds
  Vec3 position = Vec3::Zero();         // the target at t0, metres
  Vec3 velocity = Vec3::Zero();         // its current velocity, m/s
  Vec3 desiredVelocity = Vec3::Zero();  // the player's input, m/s
  double yawRate = 0.0;                 // rad/s about world up, right-handed (+ turns left)
  int behavior = 0;                     // host-defined behaviour id (walk, run, ...)
  double dt = 0.05;                     // the plan's time step
  int steps = 100;                      // samples after t0; B has steps + 1 of them
};

struct Prediction {
  double t0 = 0.0;
  double dt = 0.0;
  std::vector<Vec3> positions;  // B(t0 + k dt), k = 0..steps
  // True when the predictor could not do its own job (e.g. no host path yet) and
  // answered with constant velocity instead; stats report it.
  bool usedFallback = false;

  // B(t), linear between samples and held beyond either end, for comparing the target
  // with where it was expected to be.
  Vec3 at(double t) const;
};

// NaN or infinite numbers, a non-positive dt and a step count outside
// [1, kMaxPredictionSteps] are InvalidArgument, the message naming the field.
Status validatePredictionInput(const PredictionInput& input);

class Predictor {
 public:
  virtual ~Predictor() = default;

  virtual const char* name() const = 0;

  // Validates input, then fills out with steps + 1 positions. out's buffer is reused, so
  // a caller that keeps one Prediction per tracker allocates only when the step count
  // grows. On a validation error out is left untouched; on a later error its positions
  // are unspecified and the caller should keep its previous prediction.
  //
  // scene may be null (no geometry committed yet); a predictor that needs geometry then
  // predicts in empty space. Predictors that simulate must treat the snapshot as frozen:
  // dynamic instances stay where the snapshot has them for the whole horizon.
  //
  // One thread at a time per predictor object.
  Status predictInto(const PredictionInput& input, const SceneSnapshot* scene, Prediction& out);

  // The same, into a fresh Prediction (allocates; for tests and one-off use).
  Result<Prediction> predict(const PredictionInput& input, const SceneSnapshot* scene);

 protected:
  // Called with validated input and out.positions already sized steps + 1, out.t0,
  // out.dt set and out.usedFallback false.
  virtual Status run(const PredictionInput& input, const SceneSnapshot* scene, Prediction& out) = 0;
};

}  // namespace cinetrack
