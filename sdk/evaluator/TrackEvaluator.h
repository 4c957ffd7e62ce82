/* SPDX-License-Identifier: MIT */
#pragma once
// The backend contract for one plan's evaluation (docs/DESIGN.md#backends): trace every candidate
// track's rays against a scene snapshot and return every track's cost, the argmin, the
// adaptive-scale histograms and, on request, the visibility texture. The CPU evaluator
// works over any RaySnapshot; a GPU evaluator does it all on the device. Both must
// agree within docs/DESIGN.md#parity's parity bounds on the same request.

#include "sdk/core/Status.h"
#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/evaluator/EvaluationResult.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

class TrackEvaluator {
 public:
  virtual ~TrackEvaluator() = default;

  virtual const char* name() const = 0;

  // Errors: InvalidArgument for a request that fails EvaluationRequest::validate(), or
  // the backend's own failure (e.g. device lost). Thread-safe: concurrent calls on one
  // evaluator are allowed (the tracker runs at most one plan at a time per tracker).
  virtual Result<EvaluationResult> evaluate(const RaySnapshot& scene,
                                            const EvaluationRequest& request) = 0;

  // Whether evaluate() traces EvaluationRequest::motionSlices. One that does not is
  // never given any: the planner then scores the scene as committed, moving instances
  // frozen.
  virtual bool tracesMotionSlices() const { return false; }
};

}  // namespace cinetrack
