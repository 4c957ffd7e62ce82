/* SPDX-License-Identifier: MIT */
#pragma once
// B(t) supplied by the host (ct_tracker_set_prediction): the host knows its game best,
// e.g. a scripted path, a navmesh route or its own character controller run ahead.
// The host samples at its own step; each plan resamples linearly at the plan's dt and
// holds the last point beyond the end (a finished path means the target stops there).
// Until a path is set, or after clearPath(), predictions come from constant velocity
// and say so through Prediction::usedFallback.
//
// The positions are taken as they are: B(t0) is the path at t0, not the target's
// reported position, since the host's path is the authority on where it goes.
//
// setPath/clearPath may run on the host thread while a plan's predictInto runs on a
// worker; a mutex guards the stored path (held for one copy or one resampling, a few
// microseconds).

#include <cstddef>
#include <mutex>
#include <optional>
#include <vector>

#include "sdk/prediction/Predictor.h"

namespace cinetrack {

class HostPathPredictor final : public Predictor {
 public:
  // Largest path accepted: the C ABI cannot know the buffer's length.
  static constexpr size_t kMaxPoints = size_t{1} << 20;

  const char* name() const override { return "host"; }

  // positions[i] is B(startTime + i * stepS). Without a startTime the path is relative:
  // positions[0] is at each plan's t0. Rejects (InvalidArgument naming the argument,
  // stored path unchanged) a null pointer, count 0 or above kMaxPoints, a non-positive
  // or non-finite step, a non-finite start time and NaN or infinite coordinates.
  // Reuses the stored buffer, so a host that sets a path of similar length every frame
  // does not allocate.
  Status setPath(const Vec3* positions, size_t count, double stepS,
                 std::optional<double> startTime);
  // The same from xyz triples (the C ABI's layout).
  Status setPath(const double* xyz, size_t count, double stepS, std::optional<double> startTime);

  // Back to the constant-velocity fallback.
  void clearPath();
  bool hasPath() const;

 protected:
  Status run(const PredictionInput& input, const SceneSnapshot* scene, Prediction& out) override;

 private:
  template <typename PointAt>
  Status store(PointAt pointAt, bool pointerIsNull, size_t count, double stepS,
               std::optional<double> startTime);

  mutable std::mutex mutex_;
  std::vector<Vec3> path_;
  double stepS_ = 0.0;
  std::optional<double> startTime_;
};

}  // namespace cinetrack
