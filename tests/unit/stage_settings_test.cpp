// SPDX-License-Identifier: MIT
// The stages' settings as read from the configuration (sdk/tracker/StageSettings.h): each
// key reaches its stage in the stage's units, against values worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "sdk/tracker/StageSettings.h"

namespace cinetrack {
namespace {

PlannerConfig configWithDistinctValues() {
  PlannerConfig c;
  c.costs.distanceMinM = 1.5;
  c.costs.distanceMaxM = 6.5;
  c.target.radiusM = 0.35;
  c.evaluation.rayEpsilonM = 2e-4;
  c.evaluation.cameraRadiusM = 0.25;
  c.orbit.pitchMinDeg = -30;
  c.orbit.pitchMaxDeg = 45;
  c.viewGuard.maxSpeedMS = 9;
  return c;
}

TEST(StageSettings, OrbitPitchLimitsArriveInRadiansWithTheDistanceRange) {
  const OrbitSettings s = orbitSettingsOf(configWithDistinctValues());
  EXPECT_NEAR(s.pitchMinRad, -M_PI / 6, 1e-12);
  EXPECT_NEAR(s.pitchMaxRad, M_PI / 4, 1e-12);
  EXPECT_EQ(s.distanceMinM, 1.5);
  EXPECT_EQ(s.distanceMaxM, 6.5);
  EXPECT_EQ(s.cameraRadius, 0.25f);
}

TEST(StageSettings, EditorCutSearchesAtTheNearDistanceAndTheRangesMiddle) {
  const EditorCutSettings s = editorCutSettingsOf(configWithDistinctValues());
  EXPECT_EQ(s.nearDistanceM, 1.5);
  EXPECT_EQ(s.farDistanceM, 4.0);  // (1.5 + 6.5) / 2
  EXPECT_EQ(s.targetRadius, 0.35);
  EXPECT_EQ(s.rayEpsilon, 2e-4f);
}

TEST(StageSettings, TheRaysOfEveryStageShareTheEvaluationsEpsilonAndRadius) {
  const PlannerConfig c = configWithDistinctValues();
  const SightProbeSettings probe = sightProbeSettingsOf(c);
  const ViewGuardSettings guard = viewGuardSettingsOf(c);
  EXPECT_EQ(probe.rayEpsilon, 2e-4f);
  EXPECT_EQ(guard.rayEpsilon, 2e-4f);
  EXPECT_EQ(probe.cameraRadius, 0.25f);
  EXPECT_EQ(guard.cameraRadius, 0.25f);
  EXPECT_EQ(probe.targetRadius, 0.35);
  EXPECT_EQ(guard.targetRadius, 0.35);
  EXPECT_EQ(guard.maxSpeedMS, 9);
}

}  // namespace
}  // namespace cinetrack
