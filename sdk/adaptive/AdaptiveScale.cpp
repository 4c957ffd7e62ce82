// SPDX-License-Identifier: MIT
#include "sdk/adaptive/AdaptiveScale.h"

#include <algorithm>

namespace cinetrack {

AdaptiveScale::AdaptiveScale(const AdaptiveScaleConfig& config) : config_(config) {
  reset();
}

void AdaptiveScale::reset() {
  const double start = config_.enabled ? std::clamp(1.0, config_.min, config_.max) : 1.0;
  scales_.value.fill(start);
}

int AdaptiveScale::medianBin(const uint32_t* counts, int resolution) {
  uint64_t total = 0;
  for (int i = 0; i < resolution; ++i) total += counts[i];
  if (total == 0) return 0;
  uint64_t cumulative = 0;
  for (int i = 0; i < resolution; ++i) {
    cumulative += counts[i];
    if (2 * cumulative >= total) return i + 1;
  }
  return resolution;  // not reached: the full sum always reaches half of itself
}

double AdaptiveScale::nextScale(double scale, const uint32_t* fail, const uint32_t* success,
                                int resolution, double inflation) {
  const int failMedian = medianBin(fail, resolution);
  const int successMedian = medianBin(success, resolution);
  const bool hasFails = failMedian > 0;
  const bool hasSuccesses = successMedian > 0;
  if (hasFails && (!hasSuccesses || successMedian < failMedian))
    return scale * static_cast<double>(failMedian) / resolution;
  return scale * inflation;
}

HalfAxisScales AdaptiveScale::nextScales(const HalfAxisScales& from,
                                         const HalfAxisHistograms& histograms,
                                         const AdaptiveScaleConfig& config) {
  HalfAxisScales next = from;
  for (int a = 0; a < 4; ++a) {
    const auto axis = static_cast<HalfAxis>(a);
    next.value[a] =
        std::clamp(nextScale(from.value[a], histograms.failOf(axis), histograms.successOf(axis),
                             histograms.resolution, config.inflation),
                   config.min, config.max);
  }
  return next;
}

void AdaptiveScale::update(const HalfAxisHistograms& histograms) {
  if (!config_.enabled || histograms.resolution != config_.resolution) return;
  const size_t expected = 4 * static_cast<size_t>(histograms.resolution);
  if (histograms.fail.size() != expected || histograms.success.size() != expected) return;
  scales_ = nextScales(scales_, histograms, config_);
}

}  // namespace cinetrack
