// SPDX-License-Identifier: MIT
#pragma once
// What an evaluator's preparation of a track set depends on: the canonical tracks, the
// step count and the histogram binning. Canonical coordinates do not move with the
// transform, so neither do their bins; a request whose key matches the prepared one
// reuses the preparation, any other prepares again. Both evaluators keep one.

#include <algorithm>
#include <vector>

#include "sdk/evaluator/EvaluationRequest.h"

namespace cinetrack {

struct PreparedTrackSetKey {
  std::vector<CanonicalTrack> tracks;  // the content the preparation is valid for
  int steps = 0;
  int resolution = 0;
  TrackSet::HalfAxisExtents extents;

  static PreparedTrackSetKey of(const EvaluationRequest& r) {
    PreparedTrackSetKey key;
    key.tracks = r.tracks->tracks();
    key.steps = r.steps;
    key.resolution = r.histogramResolution;
    key.extents = r.halfAxisExtents;
    return key;
  }

  bool matches(const EvaluationRequest& r) const {
    const TrackSet::HalfAxisExtents& e = r.halfAxisExtents;
    return steps == r.steps && resolution == r.histogramResolution && extents.plusX == e.plusX &&
           extents.minusX == e.minusX && extents.plusY == e.plusY && extents.minusY == e.minusY &&
           tracks.size() == r.tracks->size() &&
           std::equal(tracks.begin(), tracks.end(), r.tracks->tracks().begin(),
                      [](const CanonicalTrack& a, const CanonicalTrack& b) {
                        return a.startTangent == b.startTangent && a.endTangent == b.endTangent;
                      });
  }
};

}  // namespace cinetrack
