// SPDX-License-Identifier: MIT
// The track generator (docs/DESIGN.md#tracks): PCG32 against the published reference stream,
// and the canonical tracks of seed 1 against values committed here. If either changes,
// every recorded run, benchmark and GPU parity figure changes with it, so these tests
// exist to fail loudly.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "sdk/tracks/Pcg32.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {
namespace {

TEST(Pcg32, MatchesTheReferenceImplementationStream) {
  // pcg32-demo of the PCG reference C library: pcg32_srandom_r(&rng, 42u, 54u).
  Pcg32 rng(42, 54);
  const uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u,
                               0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (uint32_t e : expected) EXPECT_EQ(rng.next(), e);
}

TEST(Pcg32, SeedOneDefaultStreamIsFrozen) {
  Pcg32 rng(1);
  const uint32_t expected[] = {0x8f233800u, 0x33ffc3ebu, 0xc07f0c27u,
                               0xc880a4ffu, 0x0d006127u, 0xb8f8863fu};
  for (uint32_t e : expected) EXPECT_EQ(rng.next(), e);
}

TEST(Pcg32, DoublesAreBuiltExactlyFromTwoDraws) {
  Pcg32 bits(1);
  Pcg32 doubles(1);
  for (int i = 0; i < 1000; ++i) {
    const uint64_t hi = bits.next() >> 5;
    const uint64_t lo = bits.next() >> 6;
    const double d = doubles.nextDouble();
    EXPECT_EQ(d, static_cast<double>((hi << 26) | lo) / 9007199254740992.0);
    ASSERT_GE(d, 0.0);
    ASSERT_LT(d, 1.0);
  }
  Pcg32 first(1);
  EXPECT_DOUBLE_EQ(first.nextDouble(), 0.55913114699066735);
  EXPECT_DOUBLE_EQ(first.nextDouble(), 0.75193859475264657);
}

TEST(TrackSet, SeedOneFirstTracksAreFrozen) {
  const TrackSet set = TrackSet::sample(2400, 5.0, 1);
  ASSERT_EQ(set.size(), 2400u);
  const double expected[3][2][3] = {
      {{-0.38295509705047248, 4.0359002816025349, 1.9254569153388623},
       {4.9182877359705586, -0.17932639289503727, 0.37352178311520268}},
      {{2.931318823950261, 1.0956041936813332, 0.72883894717903464},
       {1.5400037666629329, 0.34292268005000293, -4.0821600436158425}},
      {{1.1682949722453173, 0.11831444851442607, -2.2668055094726558},
       {-1.8193664697471645, -2.1405053585234102, 3.168725530653985}}};
  for (int j = 0; j < 3; ++j)
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(set[j].startTangent[c], expected[j][0][c], 1e-12) << "track " << j;
      EXPECT_NEAR(set[j].endTangent[c], expected[j][1][c], 1e-12) << "track " << j;
    }
}

TEST(TrackSet, SeedOneWholeSetIsFrozen) {
  const TrackSet set = TrackSet::sample(2400, 5.0, 1);
  Vec3 startSum = Vec3::Zero(), endSum = Vec3::Zero();
  double squares = 0;
  uint64_t hash = 1469598103934665603ull;  // FNV-1a over the bit patterns
  for (const CanonicalTrack& t : set.tracks()) {
    startSum += t.startTangent;
    endSum += t.endTangent;
    squares += t.startTangent.squaredNorm() + t.endTangent.squaredNorm();
    for (int c = 0; c < 3; ++c)
      for (double d : {t.startTangent[c], t.endTangent[c]}) {
        uint64_t bits = 0;
        std::memcpy(&bits, &d, sizeof bits);
        hash = (hash ^ bits) * 1099511628211ull;
      }
  }
  EXPECT_NEAR(startSum.x(), 84.1642682502561, 1e-9);
  EXPECT_NEAR(startSum.y(), 23.728280772039472, 1e-9);
  EXPECT_NEAR(startSum.z(), 24.341077113116551, 1e-9);
  EXPECT_NEAR(endSum.x(), 43.555173447143986, 1e-9);
  EXPECT_NEAR(endSum.y(), -127.84727691890311, 1e-9);
  EXPECT_NEAR(endSum.z(), 39.857825042191543, 1e-9);
  EXPECT_NEAR(squares, 72664.691742030511, 1e-7);
  // Bit-exact on IEEE-754 platforms: uniform(-1, 1) and the scale by r are exact or
  // single roundings, the same on every compiler.
  EXPECT_EQ(hash, 0xc5b4e7d04e89120dull);
}

TEST(TrackSet, SameSeedSameTracksOtherSeedOthers) {
  const TrackSet a = TrackSet::sample(50, 5.0, 1);
  const TrackSet b = TrackSet::sample(50, 5.0, 1);
  const TrackSet c = TrackSet::sample(50, 5.0, 2);
  for (size_t j = 0; j < 50; ++j) {
    EXPECT_EQ(a[j].startTangent, b[j].startTangent);
    EXPECT_EQ(a[j].endTangent, b[j].endTangent);
  }
  EXPECT_NE(a[0].startTangent, c[0].startTangent);
  // A prefix of a larger set is the smaller set: tracks are drawn in order.
  const TrackSet longer = TrackSet::sample(100, 5.0, 1);
  EXPECT_EQ(longer[49].endTangent, a[49].endTangent);
}

TEST(TrackSet, TangentsAreUniformInTheBall) {
  const double r = 5.0;
  const TrackSet set = TrackSet::sample(20000, r, 3);
  Vec3 mean = Vec3::Zero();
  double meanSquare = 0;
  for (const CanonicalTrack& t : set.tracks()) {
    ASSERT_LE(t.startTangent.norm(), r);
    ASSERT_LE(t.endTangent.norm(), r);
    mean += t.startTangent + t.endTangent;
    meanSquare += t.startTangent.squaredNorm() + t.endTangent.squaredNorm();
  }
  const double n = 2.0 * set.size();
  mean /= n;
  meanSquare /= n;
  // Uniform in a ball of radius r: mean 0, E|m|^2 = 3 r^2 / 5 = 15 (standard error of
  // the mean square about 0.07 here, of each mean component about 0.016).
  EXPECT_LT(mean.norm(), 0.1);
  EXPECT_NEAR(meanSquare, 15.0, 0.4);
}

TEST(CanonicalTrack, HermiteEndPointsAndTangents) {
  const TrackSet set = TrackSet::sample(20, 5.0, 1);
  for (const CanonicalTrack& t : set.tracks()) {
    EXPECT_LT(t.position(0.0).norm(), 1e-15);
    EXPECT_LT((t.position(1.0) - Vec3(0, 0, 1)).norm(), 1e-15);
    EXPECT_LT((t.tangent(0.0) - t.startTangent).norm(), 1e-15);
    EXPECT_LT((t.tangent(1.0) - t.endTangent).norm(), 1e-15);
    // The tangent is the derivative of the position.
    const double u = 0.37, h = 1e-6;
    const Vec3 numeric = (t.position(u + h) - t.position(u - h)) / (2 * h);
    EXPECT_LT((numeric - t.tangent(u)).norm(), 1e-7);
  }
}

TEST(CanonicalTrack, HermiteBasisByHand) {
  // At u = 1/2: h00 = h01 = 1/2, h10 = 1/8, h11 = -1/8; d00 = -3/2, d01 = 3/2,
  // d10 = -1/4, d11 = -1/4.
  const HermiteBasis b = HermiteBasis::at(0.5);
  EXPECT_DOUBLE_EQ(b.h00, 0.5);
  EXPECT_DOUBLE_EQ(b.h01, 0.5);
  EXPECT_DOUBLE_EQ(b.h10, 0.125);
  EXPECT_DOUBLE_EQ(b.h11, -0.125);
  EXPECT_DOUBLE_EQ(b.d00, -1.5);
  EXPECT_DOUBLE_EQ(b.d01, 1.5);
  EXPECT_DOUBLE_EQ(b.d10, -0.25);
  EXPECT_DOUBLE_EQ(b.d11, -0.25);
}

TEST(TrackSet, HalfAxisExtentsBoundEverySampledStep) {
  const int steps = 100;
  const TrackSet set = TrackSet::sample(300, 5.0, 1);
  const TrackSet::HalfAxisExtents e = set.halfAxisExtents(steps);
  double seen[4] = {0, 0, 0, 0};
  for (const CanonicalTrack& t : set.tracks())
    for (int k = 1; k <= steps; ++k) {
      const Vec3 p = t.position(static_cast<double>(k) / steps);
      seen[0] = std::max(seen[0], p.x());
      seen[1] = std::max(seen[1], -p.x());
      seen[2] = std::max(seen[2], p.y());
      seen[3] = std::max(seen[3], -p.y());
    }
  EXPECT_EQ(e.plusX, seen[0]);
  EXPECT_EQ(e.minusX, seen[1]);
  EXPECT_EQ(e.plusY, seen[2]);
  EXPECT_EQ(e.minusY, seen[3]);
  // |x| <= r * (h10 + |h11|) = r * u (1 - u) <= r / 4.
  for (double v : seen) {
    EXPECT_GT(v, 0.5);
    EXPECT_LE(v, 5.0 / 4.0);
  }
}

TEST(TrackSet, SeedOneExtentsAreFrozen) {
  const TrackSet::HalfAxisExtents e = TrackSet::sample(2400, 5.0, 1).halfAxisExtents(100);
  EXPECT_NEAR(e.plusX, 1.02692673726323, 1e-12);
  EXPECT_NEAR(e.minusX, 1.1073029692281995, 1e-12);
  EXPECT_NEAR(e.plusY, 1.0904249201153706, 1e-12);
  EXPECT_NEAR(e.minusY, 1.1335035384551484, 1e-12);
}

}  // namespace
}  // namespace cinetrack
