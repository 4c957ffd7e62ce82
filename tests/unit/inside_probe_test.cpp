// SPDX-License-Identifier: MIT
// The inside probe's ray (sdk/ray/InsideProbe.h), by hand: straight up from the camera
// point, ending above the scene's surfaces or above the point, always finite.
#include <gtest/gtest.h>

#include <limits>

#include "sdk/ray/InsideProbe.h"

namespace cinetrack {
namespace {

TEST(InsideProbe, EndsClearAboveTheTopWithinTheWorldBound) {
  EXPECT_EQ(insideProbeTopY(2.5), 3.5f);
  EXPECT_EQ(insideProbeTopY(-3.0), -2.0f);
  EXPECT_EQ(insideProbeTopY(kMaxCoordinateMagnitude), 1e7f);
  EXPECT_EQ(insideProbeTopY(std::numeric_limits<double>::infinity()), 1e7f);
  // An empty scene has no top: the probe then ends above the camera point.
  EXPECT_EQ(insideProbeTopY(-std::numeric_limits<double>::infinity()), -1e7f);
  EXPECT_EQ(insideProbeTopY(std::numeric_limits<double>::quiet_NaN()), 1e7f);
}

// Up from the camera point, leaning kInsideProbeLean* per metre of rise: never in the
// plane of an upright wall.
TEST(InsideProbe, RunsUpFromTheCameraPointLeaningOffTheVertical) {
  const RayQuery below = insideProbe(Vec3(1.25, -0.5, 7.0), 3.5f);
  EXPECT_EQ(below.origin[0], 1.25f);
  EXPECT_EQ(below.origin[1], -0.5f);
  EXPECT_EQ(below.origin[2], 7.0f);
  EXPECT_FLOAT_EQ(below.target[0], 1.25f + 4.0f * 0.0137f);
  EXPECT_EQ(below.target[1], 3.5f);
  EXPECT_FLOAT_EQ(below.target[2], 7.0f + 4.0f * 0.0219f);
  // A camera point above the top still probes upwards, kInsideProbeClearanceM of it.
  const RayQuery above = insideProbe(Vec3(0, 10, 0), 3.5f);
  EXPECT_EQ(above.target[1], 10.0f + kInsideProbeClearanceM);
  EXPECT_EQ(insideProbe(Vec3(0, 2, 0), insideProbeTopY(-std::numeric_limits<double>::infinity()))
                .target[1],
            3.0f);
  EXPECT_TRUE(probeSaysInside(RayClass::Collided));
  EXPECT_FALSE(probeSaysInside(RayClass::Occluded));
  EXPECT_FALSE(probeSaysInside(RayClass::Visible));
}

}  // namespace
}  // namespace cinetrack
