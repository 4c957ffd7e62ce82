// SPDX-License-Identifier: MIT
// The cost terms of docs/DESIGN.md#costs against values worked out by hand: the time weight,
// each criterion, the transition penalty and the accumulated integral on constructed
// camera paths (radial and circular motion about a fixed target).

#include <gtest/gtest.h>

#include <cmath>

#include "sdk/config/PlannerConfig.h"
#include "sdk/costs/CostParameters.h"
#include "sdk/costs/CostTerms.h"
#include "sdk/costs/TimeWeight.h"
#include "sdk/costs/TrackCostAccumulator.h"

namespace cinetrack {
namespace {

TEST(TimeWeight, OneAtTheStartFloorFarAwayGaussianBetween) {
  const TimeWeight w(10.0, 1.25, 0.25);
  EXPECT_DOUBLE_EQ(w(10.0), 1.0);
  EXPECT_NEAR(w(10.0 + 1.25), 0.25 + 0.75 * std::exp(-0.5), 1e-15);  // one sigma
  EXPECT_NEAR(w(10.0 - 1.25), w(10.0 + 1.25), 1e-15);                // symmetric
  EXPECT_NEAR(w(10.0 + 50.0), 0.25, 1e-15);
  EXPECT_GT(w(10.0 + 5.0), 0.25);
  EXPECT_LT(w(10.0 + 5.0), 0.25 + 1e-3);  // 0.25 + 0.75 e^-8 at the horizon's end
}

TEST(TimeWeight, TotalOverTheDefaultHorizon) {
  const PlannerConfig config;
  const TimeWeight w(0.0, config.decaySigma(), config.costs.decayFloor);
  double total = 0;
  for (int k = 1; k <= config.tracks.steps; ++k) total += w(k * config.dt()) * config.dt();
  // The integral of the weight over [0, h]: floor * h + (1 - floor) * sigma *
  // sqrt(pi / 2) * erf(h / (sigma sqrt 2)) = 1.25 + 0.75 * 1.25 * 1.2533 * 0.99994 =
  // 2.4249. The sum over k = 1..steps is its right Riemann sum, below it by about
  // (w(0) - w(h)) * dt / 2 = 0.0187: 2.4062. (The often quoted "about 2.44" is the left sum,
  // k = 0..steps-1, which the cost does not use.)
  const double integral = 1.25 + 0.75 * 1.25 * std::sqrt(M_PI / 2) * std::erf(5.0 / (1.25 * std::sqrt(2.0)));
  EXPECT_NEAR(integral, 2.4249, 1e-4);
  EXPECT_LT(total, integral);
  EXPECT_GT(total, integral - 0.75 * config.dt());
  EXPECT_NEAR(total, 2.40616, 1e-5);
}

TEST(CostTerms, AngleBetweenIsAccurateAndTotal) {
  EXPECT_DOUBLE_EQ(angleBetween(Vec3(1, 0, 0), Vec3(0, 3, 0)), M_PI / 2);
  EXPECT_DOUBLE_EQ(angleBetween(Vec3(2, 0, 0), Vec3(5, 0, 0)), 0.0);
  EXPECT_DOUBLE_EQ(angleBetween(Vec3(1, 0, 0), Vec3(-1, 0, 0)), M_PI);
  EXPECT_NEAR(angleBetween(Vec3(1, 0, 0), Vec3(1, 1, 0)), M_PI / 4, 1e-15);
  // acos of the normalised dot product returns 0 here; atan2 keeps the tiny angle.
  EXPECT_NEAR(angleBetween(Vec3(1, 0, 0), Vec3(1, 1e-9, 0)), 1e-9, 1e-24);
  EXPECT_EQ(angleBetween(Vec3::Zero(), Vec3(1, 0, 0)), 0.0);  // defined, not NaN
}

TEST(CostTerms, ViewAngleIsTheTurnOverPi) {
  EXPECT_DOUBLE_EQ(viewAngleCost(Vec3(0, 0, -4), Vec3(4, 0, 0)), 0.5);
  EXPECT_DOUBLE_EQ(viewAngleCost(Vec3(0, 0, -4), Vec3(0, 0, -9)), 0.0);
  EXPECT_DOUBLE_EQ(viewAngleCost(Vec3(0, 0, -4), Vec3(0, 0, 1)), 1.0);
}

TEST(CostTerms, DistanceChangeDecaysExponentially) {
  EXPECT_DOUBLE_EQ(distanceChangeCost(4.0, 4.0, 4e-3), 0.0);
  // change^2 = lambda: 1 - 1/e.
  EXPECT_NEAR(distanceChangeCost(4.0, 4.0 + std::sqrt(4e-3), 4e-3), 1.0 - std::exp(-1.0), 1e-12);
  // 1 m/s radially over dt = 0.05 s: change^2 = 0.0025, 1 - exp(-0.625) = 0.46474.
  EXPECT_NEAR(distanceChangeCost(4.0, 3.95, 4e-3), 0.464739, 1e-6);
  EXPECT_NEAR(distanceChangeCost(3.95, 4.0, 4e-3), 0.464739, 1e-6);  // either direction
  EXPECT_NEAR(distanceChangeCost(0.0, 10.0, 4e-3), 1.0, 1e-12);      // saturates
}

TEST(CostTerms, DistanceRangeWithoutARampIsOneOutsideInclusiveBounds) {
  EXPECT_EQ(distanceRangeCost(1.99, 2.0, 8.0, 0.0), 1.0);
  EXPECT_EQ(distanceRangeCost(2.0, 2.0, 8.0, 0.0), 0.0);
  EXPECT_EQ(distanceRangeCost(5.0, 2.0, 8.0, 0.0), 0.0);
  EXPECT_EQ(distanceRangeCost(8.0, 2.0, 8.0, 0.0), 0.0);
  EXPECT_EQ(distanceRangeCost(8.01, 2.0, 8.0, 0.0), 1.0);
}

TEST(CostTerms, DistanceRangeRampsFromEachBoundToItsFullCost) {
  // Ramp 1 m: the distance beyond the nearer bound, in metres, up to 1.
  EXPECT_EQ(distanceRangeCost(2.0, 2.0, 8.0, 1.0), 0.0);
  EXPECT_EQ(distanceRangeCost(8.0, 2.0, 8.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(distanceRangeCost(1.75, 2.0, 8.0, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(distanceRangeCost(8.5, 2.0, 8.0, 1.0), 0.5);
  EXPECT_EQ(distanceRangeCost(9.0, 2.0, 8.0, 1.0), 1.0);
  EXPECT_EQ(distanceRangeCost(16.0, 2.0, 8.0, 1.0), 1.0);  // never more than the step's 1
  EXPECT_EQ(distanceRangeCost(0.0, 2.0, 8.0, 1.0), 1.0);
  // Ramp 0.5 m: twice as steep.
  EXPECT_DOUBLE_EQ(distanceRangeCost(8.25, 2.0, 8.0, 0.5), 0.5);
  EXPECT_NEAR(distanceRangeCost(1.9, 2.0, 8.0, 0.5), 0.2, 1e-15);
}

TEST(CostTerms, TransitionIsWeightedAngleAboveMinimumSpeeds) {
  EXPECT_DOUBLE_EQ(transitionCost(Vec3(1, 0, 0), Vec3(0, 0, 2), 0.2), 0.1);
  EXPECT_DOUBLE_EQ(transitionCost(Vec3(1, 0, 0), Vec3(-3, 0, 0), 0.2), 0.2);
  EXPECT_DOUBLE_EQ(transitionCost(Vec3(1, 0, 0), Vec3(1, 0, 0), 0.2), 0.0);
  // Either speed below 0.05 m/s: no direction to compare.
  EXPECT_EQ(transitionCost(Vec3(0.049, 0, 0), Vec3(0, 0, 2), 0.2), 0.0);
  EXPECT_EQ(transitionCost(Vec3(1, 0, 0), Vec3(0, 0, -0.049), 0.2), 0.0);
  EXPECT_DOUBLE_EQ(transitionCost(Vec3(0.05, 0, 0), Vec3(0, 0, 0.05), 0.2), 0.1);
}

TEST(CostTerms, VelocityChangeIsLinearInTheChangeUpToFourMetresASecond) {
  EXPECT_DOUBLE_EQ(velocityChangeCost(Vec3(1, 0, 0), Vec3(1, 0, 0), 0.3), 0.0);
  // |(1, 0, 2) - (1, 0, 0)| = 2 m/s: half of the full 4 m/s.
  EXPECT_DOUBLE_EQ(velocityChangeCost(Vec3(1, 0, 0), Vec3(1, 0, 2), 0.3), 0.15);
  // A reversal at the same speed, 3 - (-3) = 6 m/s: past 4 m/s, the whole weight.
  EXPECT_DOUBLE_EQ(velocityChangeCost(Vec3(3, 0, 0), Vec3(-3, 0, 0), 0.3), 0.3);
  // Speed alone counts too, with no turn: 1 m/s slower is a quarter.
  EXPECT_DOUBLE_EQ(velocityChangeCost(Vec3(0, 0, 2), Vec3(0, 0, 1), 0.4), 0.1);
  EXPECT_EQ(velocityChangeCost(Vec3(3, 0, 0), Vec3(-3, 0, 0), 0.0), 0.0);
}

TEST(CostTerms, StartCostAddsTheTurnAndTheVelocityChange) {
  // A quarter turn at 2 m/s: the turn 0.2 / 2, the change |(0, 0, 2) - (2, 0, 0)| = 2.83 m/s.
  const double change = std::sqrt(8.0) / 4.0;
  EXPECT_DOUBLE_EQ(startCost(Vec3(2, 0, 0), Vec3(0, 0, 2), 0.2, 0.5), 0.1 + 0.5 * change);
  EXPECT_DOUBLE_EQ(startCost(Vec3(2, 0, 0), Vec3(0, 0, 2), 0.2, 0.0),
                   transitionCost(Vec3(2, 0, 0), Vec3(0, 0, 2), 0.2));
}

CostParameters unitWeights() {
  CostParameters p;
  p.weights = {1, 1, 1, 1, 1, 1};
  p.distanceChangeLambda = 4e-3;
  p.distanceMin = 2.0;
  p.distanceMax = 8.0;
  p.distanceRangeRamp = 0;  // the paper's step: the sums below count whole steps
  return p;
}

TEST(TrackCostAccumulator, RadialMotionCostsDistanceChangeOnly) {
  // The target sphere's centre stays at the origin; the camera recedes along +x at
  // 1 m/s from 3 m, steps of dt = 0.05 s, constant weight * dt = 0.05 per step.
  const CostParameters p = unitWeights();
  const int steps = 20, samples = 20;
  const double dt = 0.05, weightDt = 0.05;
  TrackCostAccumulator acc(p, samples);
  acc.start(Vec3(0, 0, 0) - Vec3(3, 0, 0));
  for (int k = 1; k <= steps; ++k) acc.addStep(-Vec3(3 + k * dt, 0, 0), 0, 0, weightDt);
  const CostBreakdown c = acc.finish(0.0);
  EXPECT_NEAR(c.viewAngle, 0.0, 1e-15);
  EXPECT_EQ(c.distanceRange, 0.0);  // 3..4 m is inside [2, 8]
  EXPECT_EQ(c.occlusion, 0.0);
  EXPECT_EQ(c.collision, 0.0);
  // Every pair changes distance by 0.05 m: 20 * 0.05 * (1 - exp(-0.0025 / 0.004)).
  EXPECT_NEAR(c.distanceChange, 20 * 0.05 * (1 - std::exp(-0.625)), 1e-9);
  EXPECT_NEAR(c.total, c.distanceChange, 1e-15);
}

TEST(TrackCostAccumulator, CircularMotionCostsViewAngleOnly) {
  // The camera circles the target at 4 m, 3 degrees per step: the view vector turns by
  // 3 degrees each pair and its length never changes.
  const CostParameters p = unitWeights();
  const int steps = 30;
  const double step = 3.0 * M_PI / 180.0;
  auto view = [](double angle) -> Vec3 { return -Vec3(4 * std::cos(angle), 0, 4 * std::sin(angle)); };
  TrackCostAccumulator acc(p, 20);
  acc.start(view(0));
  for (int k = 1; k <= steps; ++k) acc.addStep(view(k * step), 0, 0, 0.1);
  const CostBreakdown c = acc.finish(0.0);
  EXPECT_NEAR(c.viewAngle, 30 * 0.1 * (3.0 / 180.0), 1e-12);  // angle / pi = 1/60
  EXPECT_NEAR(c.distanceChange, 0.0, 1e-12);
  EXPECT_EQ(c.distanceRange, 0.0);
}

TEST(TrackCostAccumulator, FractionsRangeAndWeightsPerStep) {
  // Weights other than 1 scale each criterion; occlusion/collision are fractions of N;
  // the distance range counts steps at t_k only (k >= 1), not the start.
  CostParameters p = unitWeights();
  p.weights = {0.4, 0.2, 0.12, 0.04, 0.04, 0.2};
  TrackCostAccumulator acc(p, 20);
  acc.start(Vec3(1.0, 0, 0));                  // 1 m at k = 0: not counted
  acc.addStep(Vec3(1.0, 0, 0), 5, 0, 0.05);    // 1 m: out of range; 5/20 occluded
  acc.addStep(Vec3(1.0, 0, 0), 0, 20, 0.04);   // out of range; all collided
  acc.addStep(Vec3(3.0, 0, 0), 10, 10, 0.03);  // in range; half and half
  const CostBreakdown c = acc.finish(0.07);
  EXPECT_NEAR(c.occlusion, 0.4 * (0.25 * 0.05 + 0.5 * 0.03), 1e-15);
  EXPECT_NEAR(c.collision, 0.2 * (1.0 * 0.04 + 0.5 * 0.03), 1e-15);
  EXPECT_NEAR(c.distanceRange, 0.12 * (0.05 + 0.04), 1e-15);
  EXPECT_NEAR(c.viewAngle, 0.0, 1e-15);
  // Only the last pair changes distance, by 2 m: saturated, weighted by its later end.
  EXPECT_NEAR(c.distanceChange, 0.04 * 0.03, 1e-12);
  EXPECT_DOUBLE_EQ(c.transition, 0.07);
  EXPECT_NEAR(c.total,
              c.occlusion + c.collision + c.distanceRange + c.viewAngle + c.distanceChange + 0.07,
              1e-15);
  // start() resets the sums.
  acc.start(Vec3(3, 0, 0));
  EXPECT_EQ(acc.finish(0).total, 0.0);
}

TEST(CostParameters, ComeFromTheConfig) {
  PlannerConfig config;
  config.tracks.horizonS = 4.0;
  config.costs.decaySigmaRatio = 0.5;
  config.costs.weights.viewAngle = 0.3;
  const CostParameters p = CostParameters::fromConfig(config);
  EXPECT_DOUBLE_EQ(p.decaySigma, 2.0);
  EXPECT_DOUBLE_EQ(p.decayFloor, 0.25);
  EXPECT_DOUBLE_EQ(p.weights.viewAngle, 0.3);
  EXPECT_DOUBLE_EQ(p.distanceChangeLambda, 4e-3);
  EXPECT_DOUBLE_EQ(p.distanceMin, 2.0);
  EXPECT_DOUBLE_EQ(p.distanceMax, 8.0);
  EXPECT_DOUBLE_EQ(p.distanceRangeRamp, 0.0);
  config.costs.distanceRangeRampM = 0.25;
  EXPECT_DOUBLE_EQ(CostParameters::fromConfig(config).distanceRangeRamp, 0.25);
  // target.radius_m 0.4 + costs.near_target_margin_m 0.6.
  EXPECT_DOUBLE_EQ(p.nearTarget, 1.0);
  config.target.radiusM = 0.5;
  config.costs.nearTargetMarginM = 0.25;
  EXPECT_DOUBLE_EQ(CostParameters::fromConfig(config).nearTarget, 0.75);
}

TEST(TrackCostAccumulator, AStepNearTheTargetCountsEveryRayNotCollidedAsOccluded) {
  // nearTarget 1 m: at 0.9 m the 20 - 5 rays that are not collided count as occluded
  // whatever the rays saw; at exactly 1 m and beyond, the occluded rays as traced.
  CostParameters p = unitWeights();
  p.weights = {0.8, 1.0, 0, 0, 0, 0};
  p.nearTarget = 1.0;
  TrackCostAccumulator acc(p, 20);
  acc.start(Vec3(0.5, 0, 0));
  acc.addStep(Vec3(0.9, 0, 0), 2, 5, 0.1);         // near: 15 of 20
  acc.addStep(Vec3(0, 0, 1.0), 2, 5, 0.1);         // at the limit: not near, 2 of 20
  acc.addStep(Vec3(0, 0.3, 0), 0, 0, true, 0.05);  // near and crossed: 20 of 20, and collided
  const CostBreakdown c = acc.finish(0);
  EXPECT_NEAR(c.occlusion, 0.8 * (0.75 * 0.1 + 0.1 * 0.1 + 1.0 * 0.05), 1e-15);
  EXPECT_NEAR(c.collision, 1.0 * (0.25 * 0.1 + 0.25 * 0.1 + 1.0 * 0.05), 1e-15);
  EXPECT_EQ(TrackCostAccumulator::occlusionCount(2, 5, true, 20), 15);
  EXPECT_EQ(TrackCostAccumulator::occlusionCount(2, 5, false, 20), 2);
  EXPECT_EQ(TrackCostAccumulator::occlusionCount(0, 20, true, 20), 0);
}

}  // namespace
}  // namespace cinetrack
