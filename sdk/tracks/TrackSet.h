/* SPDX-License-Identifier: MIT */
#pragma once
// The camera animation space in its canonical frame (paper section 4.3): cubic Hermite
// tracks from q_start = (0,0,0) at u = 0 to q_goal = (0,0,1) at u = 1, with start and end
// tangents drawn uniformly in a ball of radius r. Sampled once per seed and kept; a plan
// only changes the transform that places them in the world (AnimationTransform).

#include <cstdint>
#include <vector>

#include "sdk/math/Types.h"

namespace cinetrack {

struct HermiteBasis {
  double h00, h10, h01, h11;     // position weights of p0, m0, p1, m1
  double d00, d10, d01, d11;     // their derivatives with respect to u
  static HermiteBasis at(double u);
};

struct CanonicalTrack {
  Vec3 startTangent;  // dq/du at u = 0
  Vec3 endTangent;    // dq/du at u = 1

  Vec3 position(double u) const;
  Vec3 tangent(double u) const;  // dq/du
  Vec3 curvature(double u) const;  // d^2q/du^2
};

class TrackSet {
 public:
  // count tracks whose tangents are uniform in the ball of radius tangentRadius, drawn by
  // rejection from the cube with Pcg32(seed): the same seed gives the same tracks on
  // every platform.
  static TrackSet sample(uint32_t count, double tangentRadius, uint64_t seed);

  size_t size() const { return tracks_.size(); }
  const CanonicalTrack& operator[](size_t i) const { return tracks_[i]; }
  const std::vector<CanonicalTrack>& tracks() const { return tracks_; }
  double tangentRadius() const { return tangentRadius_; }
  uint64_t seed() const { return seed_; }

  // The largest canonical |x| (or |y|) reached on the +x, -x, +y, -y half-axes by any
  // track at any of the given number of steps (u = k / steps, k = 1..steps): the span the
  // adaptive-scale histograms are binned over.
  struct HalfAxisExtents {
    double plusX = 0, minusX = 0, plusY = 0, minusY = 0;
  };
  HalfAxisExtents halfAxisExtents(int steps) const;

 private:
  std::vector<CanonicalTrack> tracks_;
  double tangentRadius_ = 0;
  uint64_t seed_ = 0;
};

}  // namespace cinetrack
