// SPDX-License-Identifier: MIT
// The fade between played tracks (sdk/tracker/SwitchBlend.h) against values worked out
// by hand from the quintic's basis.
#include <gtest/gtest.h>

#include "sdk/tracker/SwitchBlend.h"

namespace cinetrack {
namespace {

SwitchBlend blendOf(const Vec3& p, const Vec3& v, const Vec3& a) {
  SwitchBlend b;
  b.start = 2.0;
  b.duration = 0.5;
  b.position = p;
  b.velocity = v;
  b.acceleration = a;
  return b;
}

TEST(SwitchBlend, StartsAtTheGivenOffsetAndItsDerivatives) {
  const SwitchBlend b = blendOf(Vec3(1, -2, 0.5), Vec3(3, 0, -1), Vec3(0, 4, 2));
  const SwitchBlend::State s = b.at(2.0);
  EXPECT_NEAR((s.position - Vec3(1, -2, 0.5)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.velocity - Vec3(3, 0, -1)).norm(), 0, 1e-12);
  EXPECT_NEAR((s.acceleration - Vec3(0, 4, 2)).norm(), 0, 1e-12);
}

TEST(SwitchBlend, EndsAtZeroWithZeroDerivatives) {
  const SwitchBlend b = blendOf(Vec3(1, -2, 0.5), Vec3(3, 0, -1), Vec3(0, 4, 2));
  const SwitchBlend::State s = b.at(2.5 - 1e-9);
  EXPECT_NEAR(s.position.norm(), 0, 1e-6);
  EXPECT_NEAR(s.velocity.norm(), 0, 1e-6);
  EXPECT_NEAR(s.acceleration.norm(), 0, 1e-5);
  EXPECT_EQ(b.at(2.5).position, Vec3::Zero());  // from the end on, exactly the track
  EXPECT_EQ(b.at(1.9).position, Vec3::Zero());  // before the start too
}

TEST(SwitchBlend, MidwayValuesMatchTheBasis) {
  // At s = 1/2 the basis is h0 = 0.5, h1 = 0.15625, h2 = 0.015625 and its slopes per unit
  // s are d0 = -1.875, d1 = -0.4375, d2 = -0.03125; T = 0.5.
  const SwitchBlend b = blendOf(Vec3(1, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 8));
  const SwitchBlend::State s = b.at(2.25);
  EXPECT_NEAR(s.position.x(), 0.5, 1e-12);
  EXPECT_NEAR(s.position.y(), 0.15625 * 0.5 * 2, 1e-12);
  EXPECT_NEAR(s.position.z(), 0.015625 * 0.25 * 8, 1e-12);
  EXPECT_NEAR(s.velocity.x(), -1.875 / 0.5, 1e-12);
  EXPECT_NEAR(s.velocity.y(), -0.4375 * 2, 1e-12);
  EXPECT_NEAR(s.velocity.z(), -0.03125 * 0.5 * 8, 1e-12);
}

TEST(SwitchBlend, VelocityIsTheDerivativeOfPosition) {
  const SwitchBlend b = blendOf(Vec3(0.3, -0.2, 0.1), Vec3(1.5, -0.5, 0.25), Vec3(-3, 2, 1));
  for (double t = 2.01; t < 2.49; t += 0.04) {
    const double h = 1e-6;
    const Vec3 dp = (b.at(t + h).position - b.at(t - h).position) / (2 * h);
    const Vec3 dv = (b.at(t + h).velocity - b.at(t - h).velocity) / (2 * h);
    EXPECT_NEAR((dp - b.at(t).velocity).norm(), 0, 1e-6) << t;
    EXPECT_NEAR((dv - b.at(t).acceleration).norm(), 0, 1e-4) << t;
  }
}

TEST(SwitchBlend, ZeroDurationIsNoBlend) {
  SwitchBlend b = blendOf(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1));
  b.duration = 0;
  EXPECT_EQ(b.at(2.0).position, Vec3::Zero());
}

}  // namespace
}  // namespace cinetrack
