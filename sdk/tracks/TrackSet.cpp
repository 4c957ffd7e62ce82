// SPDX-License-Identifier: MIT
#include "sdk/tracks/TrackSet.h"

#include <algorithm>
#include <cmath>

#include "sdk/tracks/Pcg32.h"

namespace cinetrack {

HermiteBasis HermiteBasis::at(double u) {
  const double u2 = u * u;
  const double u3 = u2 * u;
  HermiteBasis b{};
  b.h00 = 2 * u3 - 3 * u2 + 1;
  b.h10 = u3 - 2 * u2 + u;
  b.h01 = -2 * u3 + 3 * u2;
  b.h11 = u3 - u2;
  b.d00 = 6 * u2 - 6 * u;
  b.d10 = 3 * u2 - 4 * u + 1;
  b.d01 = -6 * u2 + 6 * u;
  b.d11 = 3 * u2 - 2 * u;
  return b;
}

Vec3 CanonicalTrack::position(double u) const {
  const HermiteBasis b = HermiteBasis::at(u);
  return b.h10 * startTangent + b.h01 * Vec3(0, 0, 1) + b.h11 * endTangent;
}

Vec3 CanonicalTrack::tangent(double u) const {
  const HermiteBasis b = HermiteBasis::at(u);
  return b.d10 * startTangent + b.d01 * Vec3(0, 0, 1) + b.d11 * endTangent;
}

Vec3 CanonicalTrack::curvature(double u) const {
  // Second derivatives of h10, h01 and h11.
  return (6 * u - 4) * startTangent + (6 - 12 * u) * Vec3(0, 0, 1) + (6 * u - 2) * endTangent;
}

namespace {
Vec3 sampleBall(Pcg32& rng, double radius) {
  for (;;) {
    // One draw per statement: the order in which a call's arguments are evaluated is
    // unspecified, and the same seed must give the same tracks under every compiler. z is
    // drawn first, as GCC evaluated the three arguments, so the frozen sets stay.
    const double z = rng.uniform(-1, 1);
    const double y = rng.uniform(-1, 1);
    const double x = rng.uniform(-1, 1);
    const Vec3 p(x, y, z);
    if (p.squaredNorm() <= 1.0) return radius * p;
  }
}
}  // namespace

TrackSet TrackSet::sample(uint32_t count, double tangentRadius, uint64_t seed) {
  TrackSet set;
  set.tangentRadius_ = tangentRadius;
  set.seed_ = seed;
  set.tracks_.reserve(count);
  Pcg32 rng(seed);
  for (uint32_t i = 0; i < count; ++i) {
    CanonicalTrack t;
    t.startTangent = sampleBall(rng, tangentRadius);
    t.endTangent = sampleBall(rng, tangentRadius);
    set.tracks_.push_back(t);
  }
  return set;
}

TrackSet::HalfAxisExtents TrackSet::halfAxisExtents(int steps) const {
  HalfAxisExtents e;
  for (const CanonicalTrack& t : tracks_) {
    for (int k = 1; k <= steps; ++k) {
      const Vec3 p = t.position(static_cast<double>(k) / steps);
      e.plusX = std::max(e.plusX, p.x());
      e.minusX = std::max(e.minusX, -p.x());
      e.plusY = std::max(e.plusY, p.y());
      e.minusY = std::max(e.minusY, -p.y());
    }
  }
  return e;
}

}  // namespace cinetrack
