// SPDX-License-Identifier: MIT
// The adaptive half-axis scales (paper 6.2, docs/DESIGN.md#adaptive-scale): the median rule, shrinking
// when fails lie further out than successes, passive inflation otherwise, clamping, and
// the shared binning rule of the histograms.

#include <gtest/gtest.h>

#include <vector>

#include "sdk/adaptive/AdaptiveScale.h"
#include "sdk/adaptive/HalfAxisHistograms.h"

namespace cinetrack {
namespace {

TEST(AdaptiveScale, MedianIsTheFirstBinReachingHalfTheTotal) {
  const uint32_t empty[4] = {0, 0, 0, 0};
  EXPECT_EQ(AdaptiveScale::medianBin(empty, 4), 0);
  const uint32_t single[4] = {0, 0, 7, 0};
  EXPECT_EQ(AdaptiveScale::medianBin(single, 4), 3);
  // Total 10: cumulative 2, 5 -> bin 2 reaches exactly half.
  const uint32_t even[4] = {2, 3, 4, 1};
  EXPECT_EQ(AdaptiveScale::medianBin(even, 4), 2);
  // Total 11: cumulative 2, 5, 9 -> 5 < 5.5, bin 3.
  const uint32_t odd[4] = {2, 3, 4, 2};
  EXPECT_EQ(AdaptiveScale::medianBin(odd, 4), 3);
  const uint32_t first[4] = {1, 0, 0, 0};
  EXPECT_EQ(AdaptiveScale::medianBin(first, 4), 1);
  const uint32_t last[4] = {0, 0, 0, 1};
  EXPECT_EQ(AdaptiveScale::medianBin(last, 4), 4);
  // Large counts do not overflow the doubled cumulative sum.
  const uint32_t big[2] = {0xFFFFFFFFu, 0xFFFFFFFFu};
  EXPECT_EQ(AdaptiveScale::medianBin(big, 2), 1);
}

TEST(AdaptiveScale, ShrinksToTheFailMedianWhenFailsLieOutsideSuccesses) {
  const int r = 8;
  std::vector<uint32_t> fail(r, 0), success(r, 0);
  fail[5] = 100;     // i_f = 6
  success[1] = 100;  // i_s = 2 < i_f
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(1.0, fail.data(), success.data(), r, 1.1), 0.75);
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(0.5, fail.data(), success.data(), r, 1.1), 0.375);
}

TEST(AdaptiveScale, ShrinksWhenThereAreOnlyFails) {
  const int r = 8;
  std::vector<uint32_t> fail(r, 0), success(r, 0);
  fail[1] = 3;  // i_f = 2, no successes
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(1.0, fail.data(), success.data(), r, 1.1), 0.25);
}

TEST(AdaptiveScale, InflatesWhenSuccessesReachAsFarOrNoFails) {
  const int r = 8;
  std::vector<uint32_t> fail(r, 0), success(r, 0);
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(0.5, fail.data(), success.data(), r, 1.1), 0.55);
  success[6] = 10;  // successes only
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(0.5, fail.data(), success.data(), r, 1.1), 0.55);
  fail[2] = 10;  // i_f = 3 < i_s = 7: fails close in, the far side is free
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(0.5, fail.data(), success.data(), r, 1.1), 0.55);
  fail[2] = 0;
  fail[6] = 10;  // i_f = i_s = 7: not i_s < i_f
  EXPECT_DOUBLE_EQ(AdaptiveScale::nextScale(0.5, fail.data(), success.data(), r, 1.1), 0.55);
}

HalfAxisHistograms histogramsWith(int r, HalfAxis axis, int failBin, int successBin) {
  HalfAxisHistograms h = HalfAxisHistograms::zeros(r);
  if (failBin >= 0) h.fail[axis * r + failBin] = 50;
  if (successBin >= 0) h.success[axis * r + successBin] = 50;
  return h;
}

TEST(AdaptiveScale, UpdatesEachHalfAxisOnItsOwnAndClamps) {
  AdaptiveScaleConfig config;  // R = 8, inflation 1.1
  config.min = 0.1;            // a floor below the default, so each step shows
  ASSERT_EQ(config.max, 1.0);
  AdaptiveScale adaptive(config);
  for (double s : adaptive.scales().value) EXPECT_DOUBLE_EQ(s, 1.0);

  // -x: fails at bin 4 (i_f = 4), successes at bin 1: -x *= 4/8. Others: no counts,
  // inflate, clamped at max 1.0.
  adaptive.update(histogramsWith(8, kMinusX, 3, 0));
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kPlusX], 1.0);
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kMinusX], 0.5);
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kPlusY], 1.0);
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kMinusY], 1.0);

  // Fails in the first bin only: *= 1/8, clamped to min 0.1.
  adaptive.update(histogramsWith(8, kMinusX, 0, -1));
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kMinusX], 0.1);
  adaptive.update(histogramsWith(8, kMinusX, 0, -1));
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kMinusX], 0.1);

  // Free again: passive inflation back towards max.
  adaptive.update(HalfAxisHistograms::zeros(8));
  EXPECT_NEAR(adaptive.scales().value[kMinusX], 0.11, 1e-15);
  for (int i = 0; i < 40; ++i) adaptive.update(HalfAxisHistograms::zeros(8));
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kMinusX], 1.0);

  adaptive.update(histogramsWith(8, kPlusY, 5, 1));
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kPlusY], 0.75);
  adaptive.reset();
  for (double s : adaptive.scales().value) EXPECT_DOUBLE_EQ(s, 1.0);
}

TEST(AdaptiveScale, StartsAtOneClampedIntoTheConfiguredRange) {
  AdaptiveScaleConfig config;
  config.min = 0.2;
  config.max = 0.6;
  EXPECT_DOUBLE_EQ(AdaptiveScale(config).scales().value[kPlusX], 0.6);
  config.min = 1.5;
  config.max = 2.0;
  EXPECT_DOUBLE_EQ(AdaptiveScale(config).scales().value[kMinusY], 1.5);
}

TEST(AdaptiveScale, DisabledKeepsTheNaiveScaleOfOne) {
  AdaptiveScaleConfig config;
  config.enabled = false;
  config.max = 0.5;
  AdaptiveScale adaptive(config);
  adaptive.update(histogramsWith(8, kPlusX, 7, 0));
  for (double s : adaptive.scales().value) EXPECT_DOUBLE_EQ(s, 1.0);
}

TEST(AdaptiveScale, IgnoresHistogramsOfAnotherResolution) {
  AdaptiveScale adaptive(AdaptiveScaleConfig{});
  adaptive.update(histogramsWith(4, kPlusX, 3, 0));
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kPlusX], 1.0);
  HalfAxisHistograms truncated = histogramsWith(8, kPlusX, 7, 0);
  truncated.fail.pop_back();
  adaptive.update(truncated);
  EXPECT_DOUBLE_EQ(adaptive.scales().value[kPlusX], 1.0);
}

TEST(HalfAxisHistograms, BinsByMagnitudeAndSignSkippingTheAxis) {
  const TrackSet::HalfAxisExtents e{1.0, 0.5, 2.0, 0.8};
  const int r = 4;
  // +x spans [0, 1]: |x| = 0.3 -> bin 1; -x spans [0, 0.5]: |x| = 0.3 -> bin 2.
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(0.3, 0, 0), e, r), kPlusX * r + 1);
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(-0.3, 0, 0), e, r), kMinusX * r + 2);
  // Bin edges belong to the bin above; the extreme point itself to the last bin.
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(0.25, 0, 0), e, r), kPlusX * r + 1);
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(1.0, 0, 0), e, r), kPlusX * r + 3);
  EXPECT_EQ(HalfAxisHistograms::yBinIndex(Vec3(0, 1.9, 0), e, r), kPlusY * r + 3);
  EXPECT_EQ(HalfAxisHistograms::yBinIndex(Vec3(0, -0.1, 0), e, r), kMinusY * r + 0);
  // Within 1e-6 of the axis: not counted on that axis (but maybe on the other).
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(9e-7, 0.5, 0), e, r), -1);
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(-9e-7, 0.5, 0), e, r), -1);
  EXPECT_EQ(HalfAxisHistograms::yBinIndex(Vec3(9e-7, 0.5, 0), e, r), kPlusY * r + 1);
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(2e-6, 0, 0), e, r), kPlusX * r + 0);
  // An extent that under-states the set (or is zero) still lands in the last bin.
  const TrackSet::HalfAxisExtents zero{};
  EXPECT_EQ(HalfAxisHistograms::xBinIndex(Vec3(0.3, 0, 0), zero, r), kPlusX * r + 3);
}

}  // namespace
}  // namespace cinetrack
