/* SPDX-License-Identifier: MIT */
#pragma once
// The fail/success histograms of the adaptive scale (paper section 6.2, docs/DESIGN.md#adaptive-scale)
// and the one binning rule every evaluator backend must share, so that the CPU and GPU
// evaluators fill the same bins from the same camera points.
//
// A ray from a camera point is a fail when it is occluded or collided, else a success.
// It is counted on the x half-axis given by the sign of the point's canonical x, in the
// bin of canonical |x|, and likewise on a y half-axis by canonical y. Bins split
// [0, extent] of that half-axis into `resolution` equal parts; the extent is the largest
// |coordinate| any track of the set reaches there (TrackSet::halfAxisExtents), so no
// point falls outside. Points within kOnAxisTolerance of the axis (every start and goal)
// belong to neither side and are not counted on that axis.

#include <cmath>
#include <cstdint>
#include <vector>

#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {

constexpr int kMaxHistogramResolution = 64;
constexpr double kOnAxisTolerance = 1e-6;

struct HalfAxisHistograms {
  int resolution = 0;              // R bins per half-axis
  std::vector<uint32_t> fail;      // 4 * R counts, index halfAxis * R + bin (see HalfAxis)
  std::vector<uint32_t> success;   // same layout

  static HalfAxisHistograms zeros(int resolution) {
    HalfAxisHistograms h;
    h.resolution = resolution;
    h.fail.assign(4 * static_cast<size_t>(resolution), 0);
    h.success.assign(4 * static_cast<size_t>(resolution), 0);
    return h;
  }

  const uint32_t* failOf(HalfAxis axis) const { return fail.data() + axis * resolution; }
  const uint32_t* successOf(HalfAxis axis) const { return success.data() + axis * resolution; }

  // The flat index (halfAxis * R + bin) a canonical coordinate is counted in, or -1 when
  // it lies on the axis. positive/negative: the half-axes of the coordinate's sign;
  // extent: that half-axis's span over the track set.
  static int binIndex(double coordinate, HalfAxis positive, HalfAxis negative,
                      double positiveExtent, double negativeExtent, int resolution) {
    const double magnitude = std::abs(coordinate);
    if (!(magnitude >= kOnAxisTolerance)) return -1;
    const bool isPositive = coordinate > 0;
    const double extent = isPositive ? positiveExtent : negativeExtent;
    // Compared in double before the cast: the extreme point itself (or extents that
    // under-state the set) land in the last bin, and no out-of-range cast is made.
    const double scaled = magnitude / extent * resolution;
    const int bin = scaled < resolution ? static_cast<int>(scaled) : resolution - 1;
    return (isPositive ? positive : negative) * resolution + bin;
  }
  static int xBinIndex(const Vec3& canonical, const TrackSet::HalfAxisExtents& e, int resolution) {
    return binIndex(canonical.x(), kPlusX, kMinusX, e.plusX, e.minusX, resolution);
  }
  static int yBinIndex(const Vec3& canonical, const TrackSet::HalfAxisExtents& e, int resolution) {
    return binIndex(canonical.y(), kPlusY, kMinusY, e.plusY, e.minusY, resolution);
  }
};

}  // namespace cinetrack
