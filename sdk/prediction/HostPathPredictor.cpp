// SPDX-License-Identifier: MIT
#include "sdk/prediction/HostPathPredictor.h"

#include <cmath>
#include <string>

#include "sdk/prediction/ConstantVelocityPredictor.h"

namespace cinetrack {

template <typename PointAt>
Status HostPathPredictor::store(PointAt pointAt, bool pointerIsNull, size_t count, double stepS,
                                std::optional<double> startTime) {
  if (pointerIsNull) return invalidArgument("positions: NULL");
  if (count == 0 || count > kMaxPoints)
    return invalidArgument("count: must be in [1, " + std::to_string(kMaxPoints) + "], got " +
                           std::to_string(count));
  if (!(stepS > 0.0) || !(stepS <= kMaxHorizonS))
    return invalidArgument("step_s: must be in (0, 60] seconds, got " + std::to_string(stepS));
  if (startTime && !std::isfinite(*startTime)) return invalidArgument("start_time: not finite");
  // Checked in full before anything is stored, so a refused path leaves the old one.
  for (size_t i = 0; i < count; ++i)
    if (!pointAt(i).allFinite())
      return invalidArgument("positions: point " + std::to_string(i) + " is NaN or infinite");

  std::lock_guard<std::mutex> lock(mutex_);
  path_.resize(count);
  for (size_t i = 0; i < count; ++i) path_[i] = pointAt(i);
  stepS_ = stepS;
  startTime_ = startTime;
  return Status::ok();
}

Status HostPathPredictor::setPath(const Vec3* positions, size_t count, double stepS,
                                  std::optional<double> startTime) {
  return store([positions](size_t i) { return positions[i]; }, positions == nullptr, count, stepS,
               startTime);
}

Status HostPathPredictor::setPath(const double* xyz, size_t count, double stepS,
                                  std::optional<double> startTime) {
  return store([xyz](size_t i) { return Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]); },
               xyz == nullptr, count, stepS, startTime);
}

void HostPathPredictor::clearPath() {
  std::lock_guard<std::mutex> lock(mutex_);
  path_.clear();  // keeps the capacity for the next path
}

bool HostPathPredictor::hasPath() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !path_.empty();
}

Status HostPathPredictor::run(const PredictionInput& input, const SceneSnapshot*, Prediction& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (path_.empty()) {
    ConstantVelocityPredictor::extrapolate(input, out);
    out.usedFallback = true;
    return Status::ok();
  }
  // The offset is taken first so that large absolute times do not cost precision.
  const double offset = startTime_ ? input.t0 - *startTime_ : 0.0;
  const double last = static_cast<double>(path_.size() - 1);
  for (size_t k = 0; k < out.positions.size(); ++k) {
    const double u = (offset + static_cast<double>(k) * input.dt) / stepS_;
    if (u <= 0.0) {
      out.positions[k] = path_.front();
    } else if (u >= last) {
      out.positions[k] = path_.back();
    } else {
      const auto i = static_cast<size_t>(u);
      const double f = u - static_cast<double>(i);
      out.positions[k] = path_[i] + f * (path_[i + 1] - path_[i]);
    }
  }
  return Status::ok();
}

}  // namespace cinetrack
