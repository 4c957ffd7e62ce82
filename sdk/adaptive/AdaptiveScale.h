/* SPDX-License-Identifier: MIT */
#pragma once
// The four half-axis scales of the animation space and their update after each plan
// (paper section 6.2, docs/DESIGN.md#adaptive-scale). Where the fails of a half-axis lie further out
// than its successes, the space shrinks on that side to where the fails begin to
// dominate; otherwise it inflates passively, so it grows back once the geometry allows.
//
// Medians: the median bin of a histogram is the smallest 1-based index i whose
// cumulative count c_1 + ... + c_i reaches half the total (2 * cumulative >= total); an
// empty histogram has none (0). With i_f and i_s the medians of fails and successes:
//   fails and (no successes or i_s < i_f):  scale *= i_f / R
//   otherwise:                              scale *= inflation
// then clamped to [min, max].
//
// Scales start at 1 (the canonical z scale, the paper's naive choice) clamped to
// [min, max]. Disabled, every scale stays 1 and update() changes nothing, which is the
// paper's "naive scale" baseline of figure 8.

#include <cstdint>

#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/config/PlannerConfig.h"
#include "sdk/tracks/AnimationTransform.h"

namespace cinetrack {

class AdaptiveScale {
 public:
  explicit AdaptiveScale(const AdaptiveScaleConfig& config);

  const HalfAxisScales& scales() const { return scales_; }
  const AdaptiveScaleConfig& config() const { return config_; }

  // Back to the starting scales (e.g. when the tracker is reset).
  void reset();

  // Applies one plan's histograms. Histograms of another resolution than the config's
  // are ignored (they belong to a plan made before a config change).
  void update(const HalfAxisHistograms& histograms);

  // The 1-based median bin as defined above, 0 when every count is zero.
  static int medianBin(const uint32_t* counts, int resolution);

  // The four scales after a plan's histograms, from the given ones and clamped: what
  // update() does, for callers that compare histograms (pruned against exhaustive).
  static HalfAxisScales nextScales(const HalfAxisScales& from, const HalfAxisHistograms& histograms,
                                   const AdaptiveScaleConfig& config);

  // One half-axis's next scale, before clamping.
  static double nextScale(double scale, const uint32_t* fail, const uint32_t* success,
                          int resolution, double inflation);

 private:
  AdaptiveScaleConfig config_;
  HalfAxisScales scales_;
};

}  // namespace cinetrack
