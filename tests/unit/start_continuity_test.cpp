// SPDX-License-Identifier: MIT
// The continuity rules of sdk/evaluator/StartContinuity.h: their weights against values
// worked out by hand, and the blend candidate's start and end against the played curve
// and the sampled track.
#include <gtest/gtest.h>

#include "sdk/evaluator/StartContinuity.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {
namespace {

StartContinuity blend(double horizon, double blendS) {
  return StartContinuity{Continuity::Blend, horizon, blendS};
}

TEST(StartContinuity, BlendWeightsStartWithUnitSlopeAndCurvature) {
  const StartContinuityWeights w = blend(5.0, 0.6).weights(0.0);
  EXPECT_EQ(w.velocity, 0.0);
  EXPECT_EQ(w.acceleration, 0.0);
  EXPECT_EQ(w.velocityRate, 1.0);
  EXPECT_EQ(w.accelerationRate, 0.0);
  EXPECT_EQ(w.velocityCurvature, 0.0);
  EXPECT_EQ(w.accelerationCurvature, 1.0);
}

TEST(StartContinuity, BlendWeightsMidwayMatchTheFadesByHand) {
  // h = 5, T_b = 0.6, u = 0.06: t = 0.3 s, s = t / T_b = 1/2, t / h = 0.06.
  // Velocity: 1 - smootherstep(1/2) = 0.5; its integral over [0, 0.3 s] is
  // 0.6 * (1/2 - (1/16) * (2.5 - 1.5 + 0.25)) = 0.253125 s, less the held 0.3 s times the
  // return ramp smootherstep(0.06) = 0.06^3 * (10 - 0.9 + 0.0216) = 0.0019702656; its
  // slope 30 * 0.06^2 * 0.94^2 = 0.0954288 and curvature 60 * 0.06 * 0.94 * 0.88 =
  // 2.97792 per unit t / h; the fade's own curvature -30 / 16 / 0.6 = -3.125 per second.
  const StartContinuityWeights w = blend(5.0, 0.6).weights(0.06);
  EXPECT_NEAR(w.velocity, (0.253125 - 0.3 * 0.0019702656) / 5.0, 1e-15);
  EXPECT_NEAR(w.velocityRate, 0.5 - 0.3 * 0.0954288 / 5.0, 1e-14);
  EXPECT_NEAR(w.velocityCurvature, 5.0 * -3.125 - 0.3 * 2.97792 / 5.0, 1e-12);
  // Acceleration: the quintic's curvature function at s = 1/2 is 1/8 - 3/16 + 3/32 - 1/64
  // = 0.015625, its slope -0.03125 and curvature -0.25, per unit s; ds/du = 25/3.
  const double ratio = 25.0 / 3.0;
  EXPECT_NEAR(w.acceleration, 0.015625 / (ratio * ratio), 1e-15);
  EXPECT_NEAR(w.accelerationRate, -0.03125 / ratio, 1e-15);
  EXPECT_NEAR(w.accelerationCurvature, -0.25, 1e-13);
}

TEST(StartContinuity, BlendVelocityNeverOvershootsBeforeTheNextReplan) {
  // The velocity weight's rate is the share of the velocity difference still played:
  // it falls from 1 towards 0 within T_b without going below the slow return's few
  // per cent, so a re-plan 0.25 s later does not inherit an overshoot to undo.
  const StartContinuity rule = blend(5.0, 0.6);
  double previous = 1.0;
  for (int i = 1; i <= 120; ++i) {
    const double u = 0.6 / 5.0 * i / 100.0;
    const double rate = rule.weights(u).velocityRate;
    EXPECT_LE(rate, previous + 1e-12) << u;
    EXPECT_GT(rate, -0.03) << u;
    previous = rate;
  }
}

TEST(StartContinuity, BlendWeightsEndWithTheHorizon) {
  // The acceleration fade is over at T_b; the velocity's held offset returns by u = 1,
  // so the candidate ends at the goal with its own end tangent.
  const StartContinuity rule = blend(5.0, 0.6);
  const StartContinuityWeights after = rule.weights(0.12 + 1e-12);
  EXPECT_EQ(after.acceleration, 0.0);
  EXPECT_EQ(after.accelerationRate, 0.0);
  EXPECT_EQ(after.accelerationCurvature, 0.0);
  EXPECT_NEAR(after.velocity, 0.3 / 5.0, 1e-3);  // held T_b / 2, barely returned yet
  const StartContinuityWeights end = rule.weights(1.0);
  EXPECT_NEAR(end.velocity, 0.0, 1e-16);
  EXPECT_NEAR(end.velocityRate, 0.0, 1e-16);
  // Across s = 1 the weights are C2: the pieces meet with equal value, slope and curvature.
  const StartContinuityWeights before = rule.weights(0.12 - 1e-9);
  EXPECT_NEAR(before.velocity, after.velocity, 1e-9);
  EXPECT_NEAR(before.velocityRate, after.velocityRate, 1e-8);
  EXPECT_NEAR(before.velocityCurvature, after.velocityCurvature, 1e-5);
  EXPECT_NEAR(before.accelerationCurvature, 0.0, 1e-6);
}

TEST(StartContinuity, BlendRatesAreTheWeightsDerivatives) {
  const StartContinuity rule = blend(4.0, 0.8);
  const double du = 1e-6;
  for (double u : {0.01, 0.05, 0.1, 0.17, 0.35, 0.8}) {
    const StartContinuityWeights w = rule.weights(u);
    const StartContinuityWeights a = rule.weights(u - du), b = rule.weights(u + du);
    EXPECT_NEAR(w.velocityRate, (b.velocity - a.velocity) / (2 * du), 1e-6) << u;
    EXPECT_NEAR(w.accelerationRate, (b.acceleration - a.acceleration) / (2 * du), 1e-6) << u;
    EXPECT_NEAR(w.velocityCurvature, (b.velocityRate - a.velocityRate) / (2 * du), 1e-4) << u;
    EXPECT_NEAR(w.accelerationCurvature, (b.accelerationRate - a.accelerationRate) / (2 * du), 1e-4)
        << u;
  }
}

TEST(StartContinuity, C1IsTheStartTangentsHermiteWeightAndPenaltyIsNothing) {
  const StartContinuity c1{Continuity::C1, 5.0, 0.6};
  for (double u : {0.0, 0.3, 0.9}) {
    const HermiteBasis b = HermiteBasis::at(u);
    const StartContinuityWeights w = c1.weights(u);
    EXPECT_EQ(w.velocity, b.h10);
    EXPECT_EQ(w.velocityRate, b.d10);
    EXPECT_EQ(w.acceleration, 0.0);
    const StartContinuityWeights none = StartContinuity{Continuity::Penalty, 5.0, 0.6}.weights(u);
    EXPECT_EQ(none.velocity, 0.0);
    EXPECT_EQ(none.acceleration, 0.0);
  }
  EXPECT_FALSE(StartContinuity{}.corrects());
  EXPECT_FALSE(c1.matchesAcceleration());
  EXPECT_TRUE(blend(5, 0.6).matchesAcceleration());
}

TEST(CanonicalTrack, CurvatureIsTheTangentsDerivative) {
  const TrackSet set = TrackSet::sample(20, 5.0, 3);
  const double du = 1e-6;
  for (size_t j = 0; j < set.size(); ++j)
    for (double u : {0.0, 0.4, 1.0}) {
      const Vec3 numeric = (set[j].tangent(u + du) - set[j].tangent(u - du)) / (2 * du);
      EXPECT_LT((set[j].curvature(u) - numeric).norm(), 1e-6) << j << " " << u;
    }
}

TEST(AnimationTransform, CurvatureOnTheAxisTakesTheTangentsQuadrant) {
  HalfAxisScales scales;
  scales.value = {0.5, 1.0, 0.25, 1.0};
  const AnimationTransform m =
      AnimationTransform::build(Vec3(0, 0, 0), Vec3(0, 0, -4), Vec3(0, 0, -1), 1.0, scales);
  // The curve leaves the origin towards +x and +y, so it bends with those halves' scales
  // even where the curvature itself points to -x and -y.
  const Vec3 curvature(-2, -3, 1);
  const Vec3 expected = 1.0 * m.axisZ() + (-2 * 4 * 0.5) * m.unitX() + (-3 * 4 * 0.25) * m.unitY();
  EXPECT_LT((m.curvatureToWorld(Vec3::Zero(), Vec3(1, 1, 0), curvature) - expected).norm(), 1e-12);
  // A tangent on the axis too: the curvature's own side.
  const Vec3 ownSide = 1.0 * m.axisZ() + (-2 * 4 * 1.0) * m.unitX() + (-3 * 4 * 1.0) * m.unitY();
  EXPECT_LT((m.curvatureToWorld(Vec3::Zero(), Vec3(0, 0, 1), curvature) - ownSide).norm(), 1e-12);
}

TEST(WorldTrack, BlendStartsWithThePlayedMotionAndEndsAsTheSampledTrack) {
  const TrackSet set = TrackSet::sample(40, 5.0, 7);
  HalfAxisScales scales;
  scales.value = {0.7, 0.3, 1.0, 0.45};
  const AnimationTransform m =
      AnimationTransform::build(Vec3(1, 2, 3), Vec3(4, 2.5, -3), Vec3(0, 0, -1), 1.0, scales);
  const double h = 5.0, blendS = 0.6, uEnd = blendS / h;
  const Vec3 playedVelocity(1.5, -0.3, 0.8), playedAcceleration(-2.0, 0.5, 1.0);
  for (size_t j = 0; j < set.size(); ++j) {
    const WorldTrack sampled(set[j], m, h);
    const WorldTrack blended(set[j], m, blend(h, blendS), playedVelocity, playedAcceleration);
    EXPECT_LT((blended.position(0.0) - Vec3(1, 2, 3)).norm(), 1e-12) << j;
    EXPECT_LT((blended.velocity(0.0) - playedVelocity).norm(), 1e-12) << j;
    EXPECT_LT((blended.acceleration(0.0) - playedAcceleration).norm(), 1e-10) << j;
    // The analytic acceleration inside the fade agrees with differences of positions.
    const double dt = 1e-4, u = 0.5 * uEnd, du = dt / h;
    const Vec3 numeric =
        (blended.position(u + du) - 2 * blended.position(u) + blended.position(u - du)) / (dt * dt);
    EXPECT_LT((blended.acceleration(u) - numeric).norm(), 1e-3 * (1 + numeric.norm())) << j;
    // It ends as the sampled track: at the goal with the sampled end tangent.
    EXPECT_LT((blended.position(1.0) - sampled.position(1.0)).norm(), 1e-12) << j;
    EXPECT_LT((blended.velocity(1.0) - sampled.velocity(1.0)).norm(), 1e-12) << j;
    // After the fade it runs parallel to the sampled track, the held offset T_b / 2 times
    // the start's velocity difference returning slowly.
    const Vec3 held = 0.5 * blendS * (playedVelocity - sampled.velocity(0.0));
    EXPECT_LT((blended.position(uEnd) - sampled.position(uEnd) - held).norm(),
              0.02 * held.norm() + 1e-12)
        << j;
  }
}

}  // namespace
}  // namespace cinetrack
