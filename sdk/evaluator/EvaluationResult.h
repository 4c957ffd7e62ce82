/* SPDX-License-Identifier: MIT */
#pragma once
// What one plan's evaluation returns, the same for every backend.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/costs/CostBreakdown.h"

namespace cinetrack {

// The paper's figure 5: per track and step, how many of the N rays were occluded and
// how many collided. Track-major: index = track * steps + (k - 1), k = 1..steps.
// crossed: 1 where the step's sweep ray (EvaluationRequest::sweptCollision) hit a
// surface between the camera points k - 1 and k, or where its inside probe read Collided
// (the camera point at k is inside a closed mesh), else 0.
struct VisibilityTexture {
  int tracks = 0;
  int steps = 0;
  std::vector<uint8_t> occluded;
  std::vector<uint8_t> collided;
  std::vector<uint8_t> crossed;

  size_t index(size_t track, int k) const { return track * steps + static_cast<size_t>(k - 1); }
};

struct EvaluationResult {
  // Per track, transition included in total.
  std::vector<CostBreakdown> costs;
  // argmin of costs[j].total; ties go to the lowest index.
  size_t bestTrack = 0;
  // Empty (tracks = steps = 0) unless the request asked for it.
  VisibilityTexture visibilityTexture;
  HalfAxisHistograms histograms;
  // Every ray cast, the sweep rays and inside probes included (tracks * steps * (N + 2)
  // for an exhaustive evaluation with swept collision). occludedRays and collidedRays
  // count target rays only, as the histograms do; crossedSteps counts the steps marked
  // crossed (sweep hit or probe inside).
  uint64_t rayCount = 0;
  uint64_t occludedRays = 0;
  uint64_t collidedRays = 0;
  uint64_t crossedSteps = 0;

  // Pruned evaluations only (EvaluationRequest::mode). Per track, 1 where
  // costs[j] is the track's exact cost; 0 where tracing stopped early, and costs[j] holds
  // a lower bound of it (total and parts as summed so far), never to be used as a cost.
  // Empty: every cost is exact. rayCount, occludedRays, collidedRays and crossedSteps
  // count the rays actually cast.
  std::vector<uint8_t> exactCost;
  // The histograms count target ray s of step k where (k + s) % histogramStride == 0
  // (EvaluationRequest::isHistogramRay), every track.
  uint32_t histogramStride = 1;

  bool costIsExact(size_t track) const { return exactCost.empty() || exactCost[track] != 0; }
  double bestCost() const { return costs.empty() ? 0.0 : costs[bestTrack].total; }
};

// The argmin rule every backend shares: the lowest index among equal minima.
inline size_t lowestCostTrack(const std::vector<CostBreakdown>& costs) {
  size_t best = 0;
  for (size_t j = 1; j < costs.size(); ++j)
    if (costs[j].total < costs[best].total) best = j;
  return best;
}

}  // namespace cinetrack
