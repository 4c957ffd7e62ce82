// SPDX-License-Identifier: MIT
// Predictors (docs/DESIGN.md#prediction): constant velocity and the host-supplied path, with
// hand-computed samples of B(t).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sdk/prediction/ConstantVelocityPredictor.h"
#include "sdk/prediction/HostPathPredictor.h"

namespace cinetrack {
namespace {

void expectNear(const Vec3& actual, const Vec3& expected, double tol = 1e-12) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

PredictionInput input(double t0, double dt, int steps) {
  PredictionInput in;
  in.t0 = t0;
  in.dt = dt;
  in.steps = steps;
  return in;
}

void expectInvalid(const Status& status, const std::string& argument) {
  EXPECT_EQ(status.code(), StatusCode::InvalidArgument);
  EXPECT_NE(status.message().find(argument), std::string::npos)
      << "message '" << status.message() << "' does not name " << argument;
}

TEST(ConstantVelocityPredictor, ExtrapolatesOverTheHorizon) {
  PredictionInput in = input(3.0, 0.05, 100);
  in.position = Vec3(1, 0, 2);
  in.velocity = Vec3(2, 0, -1);
  in.desiredVelocity = Vec3(0, 0, 5);  // ignored: the target already moves
  ConstantVelocityPredictor predictor;
  const auto prediction = predictor.predict(in, nullptr);
  ASSERT_TRUE(prediction.isOk()) << prediction.status().message();
  const Prediction& b = prediction.value();
  ASSERT_EQ(b.positions.size(), 101u);
  EXPECT_EQ(b.t0, 3.0);
  EXPECT_EQ(b.dt, 0.05);
  EXPECT_FALSE(b.usedFallback);
  expectNear(b.positions[0], Vec3(1, 0, 2));
  expectNear(b.positions[1], Vec3(1.1, 0, 1.95));
  expectNear(b.positions[40], Vec3(5, 0, 0));     // 2 s: (1 + 4, 0, 2 - 2)
  expectNear(b.positions[100], Vec3(11, 0, -3));  // 5 s
}

TEST(ConstantVelocityPredictor, TargetAtRestUsesThePlayersInput) {
  PredictionInput in = input(0.0, 0.5, 4);
  in.position = Vec3(0, 1, 0);
  in.velocity = Vec3(0, 0, 1e-4);  // below kRestSpeed: physics jitter
  in.desiredVelocity = Vec3(0, 0, -2);
  ConstantVelocityPredictor predictor;
  const Prediction b = predictor.predict(in, nullptr).value();
  expectNear(b.positions[4], Vec3(0, 1, -4));

  in.desiredVelocity = Vec3::Zero();
  const Prediction still = predictor.predict(in, nullptr).value();
  for (const Vec3& p : still.positions) expectNear(p, Vec3(0, 1, 0));
}

TEST(ConstantVelocityPredictor, RefusesBadInputNamingTheField) {
  ConstantVelocityPredictor predictor;
  PredictionInput in = input(0.0, 0.05, 100);
  Prediction out;
  out.positions = {Vec3(7, 7, 7)};

  in.dt = 0.0;
  expectInvalid(predictor.predictInto(in, nullptr, out), "dt");
  in.dt = -0.1;
  expectInvalid(predictor.predictInto(in, nullptr, out), "dt");
  in.dt = INFINITY;
  expectInvalid(predictor.predictInto(in, nullptr, out), "dt");
  in.dt = 0.05;
  in.steps = 0;
  expectInvalid(predictor.predictInto(in, nullptr, out), "steps");
  in.steps = 100;
  in.position.x() = NAN;
  expectInvalid(predictor.predictInto(in, nullptr, out), "position");
  in.position = Vec3::Zero();
  in.velocity.y() = INFINITY;
  expectInvalid(predictor.predictInto(in, nullptr, out), "velocity");
  in.velocity = Vec3::Zero();
  in.desiredVelocity.z() = NAN;
  expectInvalid(predictor.predictInto(in, nullptr, out), "desired_velocity");
  in.desiredVelocity = Vec3::Zero();
  in.t0 = NAN;
  expectInvalid(predictor.predictInto(in, nullptr, out), "t0");

  ASSERT_EQ(out.positions.size(), 1u);  // untouched by refused calls
  expectNear(out.positions[0], Vec3(7, 7, 7));
}

TEST(Prediction, AtInterpolatesAndHoldsTheEnds) {
  Prediction b;
  b.t0 = 10.0;
  b.dt = 0.5;
  b.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 2)};
  expectNear(b.at(9.0), Vec3(0, 0, 0));
  expectNear(b.at(10.25), Vec3(0.5, 0, 0));
  expectNear(b.at(10.75), Vec3(1, 0, 1));
  expectNear(b.at(12.0), Vec3(1, 0, 2));
}

// The host's path: (0,0,0), (1,0,0), (2,0,0), (2,0,2) at 0.1 s steps from t = 10.
class HostPath : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(predictor.setPath(path.data(), path.size(), 0.1, 10.0).isOk());
  }

  Prediction predict(const PredictionInput& in) {
    auto result = predictor.predict(in, nullptr);
    EXPECT_TRUE(result.isOk()) << result.status().message();
    return result.isOk() ? result.value() : Prediction{};
  }

  HostPathPredictor predictor;
  std::vector<Vec3> path{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 0, 2}};
};

TEST_F(HostPath, ResamplesAtAFinerStepAndHoldsTheEnd) {
  const Prediction b = predict(input(10.0, 0.05, 10));
  ASSERT_EQ(b.positions.size(), 11u);
  EXPECT_FALSE(b.usedFallback);
  const std::vector<Vec3> expected{{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}, {1.5, 0, 0},
                                   {2, 0, 0}, {2, 0, 1},   {2, 0, 2}, {2, 0, 2},
                                   {2, 0, 2}, {2, 0, 2},   {2, 0, 2}};
  for (size_t k = 0; k < expected.size(); ++k) expectNear(b.positions[k], expected[k], 1e-9);
}

TEST_F(HostPath, ResamplesAtACoarserStep) {
  // dt = 0.25 s = 2.5 host steps: u = 0, 2.5 (between (2,0,0) and (2,0,2)), 5 (past the end).
  const Prediction b = predict(input(10.0, 0.25, 2));
  expectNear(b.positions[0], Vec3(0, 0, 0), 1e-9);
  expectNear(b.positions[1], Vec3(2, 0, 1), 1e-9);
  expectNear(b.positions[2], Vec3(2, 0, 2), 1e-9);
}

TEST_F(HostPath, PlanStartingAfterThePathWasSetStartsPartWay) {
  // t0 = 10.12: u = 1.2, then 1.7, 2.2 (z = 0.4), 2.7 (z = 1.4).
  const Prediction b = predict(input(10.12, 0.05, 3));
  expectNear(b.positions[0], Vec3(1.2, 0, 0), 1e-9);
  expectNear(b.positions[1], Vec3(1.7, 0, 0), 1e-9);
  expectNear(b.positions[2], Vec3(2, 0, 0.4), 1e-9);
  expectNear(b.positions[3], Vec3(2, 0, 1.4), 1e-9);
}

TEST_F(HostPath, PlanStartingBeforeThePathHoldsItsFirstPoint) {
  const Prediction b = predict(input(9.9, 0.05, 4));
  expectNear(b.positions[0], Vec3(0, 0, 0), 1e-9);
  expectNear(b.positions[1], Vec3(0, 0, 0), 1e-9);
  expectNear(b.positions[2], Vec3(0, 0, 0), 1e-9);
  expectNear(b.positions[3], Vec3(0.5, 0, 0), 1e-9);
  expectNear(b.positions[4], Vec3(1, 0, 0), 1e-9);
}

TEST_F(HostPath, RelativePathStartsAtEveryPlansT0) {
  ASSERT_TRUE(predictor.setPath(path.data(), path.size(), 0.1, std::nullopt).isOk());
  const Prediction b = predict(input(123.4, 0.05, 2));
  expectNear(b.positions[0], Vec3(0, 0, 0), 1e-9);
  expectNear(b.positions[1], Vec3(0.5, 0, 0), 1e-9);
  expectNear(b.positions[2], Vec3(1, 0, 0), 1e-9);
}

TEST_F(HostPath, LargeAbsoluteTimesKeepPrecision) {
  ASSERT_TRUE(predictor.setPath(path.data(), path.size(), 0.1, 86400.0 * 30).isOk());
  const Prediction b = predict(input(86400.0 * 30 + 0.05, 0.05, 1));
  expectNear(b.positions[0], Vec3(0.5, 0, 0), 1e-6);
  expectNear(b.positions[1], Vec3(1, 0, 0), 1e-6);
}

TEST_F(HostPath, XyzTriplesAreTheSamePath) {
  const std::vector<double> xyz{0, 0, 0, 0, 0, 3};
  ASSERT_TRUE(predictor.setPath(xyz.data(), 2, 1.0, 0.0).isOk());
  const Prediction b = predict(input(0.0, 0.5, 2));
  expectNear(b.positions[1], Vec3(0, 0, 1.5));
  expectNear(b.positions[2], Vec3(0, 0, 3));
}

TEST_F(HostPath, SinglePointHoldsStill) {
  const Vec3 only(4, 0, 4);
  ASSERT_TRUE(predictor.setPath(&only, 1, 0.1, 0.0).isOk());
  const Prediction b = predict(input(5.0, 0.05, 3));
  for (const Vec3& p : b.positions) expectNear(p, only);
}

TEST_F(HostPath, RefusesBadPathsAndKeepsTheOldOne) {
  const std::vector<Vec3> bad{{0, 0, 0}, {NAN, 0, 0}};
  expectInvalid(predictor.setPath(static_cast<const Vec3*>(nullptr), 3, 0.1, 0.0), "positions");
  expectInvalid(predictor.setPath(static_cast<const double*>(nullptr), 3, 0.1, 0.0), "positions");
  expectInvalid(predictor.setPath(path.data(), 0, 0.1, 0.0), "count");
  expectInvalid(predictor.setPath(path.data(), HostPathPredictor::kMaxPoints + 1, 0.1, 0.0),
                "count");
  expectInvalid(predictor.setPath(path.data(), path.size(), 0.0, 0.0), "step_s");
  expectInvalid(predictor.setPath(path.data(), path.size(), -0.1, 0.0), "step_s");
  expectInvalid(predictor.setPath(path.data(), path.size(), INFINITY, 0.0), "step_s");
  expectInvalid(predictor.setPath(path.data(), path.size(), NAN, 0.0), "step_s");
  expectInvalid(predictor.setPath(path.data(), path.size(), 0.1, NAN), "start_time");
  const Status nan = predictor.setPath(bad.data(), bad.size(), 0.1, 0.0);
  expectInvalid(nan, "positions");
  EXPECT_NE(nan.message().find("point 1"), std::string::npos) << nan.message();
  const std::vector<double> infXyz{0, 0, 0, 0, INFINITY, 0};
  expectInvalid(predictor.setPath(infXyz.data(), 2, 0.1, 0.0), "positions");

  const Prediction b = predict(input(10.0, 0.05, 2));  // still the fixture's path
  EXPECT_FALSE(b.usedFallback);
  expectNear(b.positions[2], Vec3(1, 0, 0), 1e-9);
}

TEST(HostPathPredictor, WithoutAPathFallsBackToConstantVelocity) {
  HostPathPredictor predictor;
  EXPECT_FALSE(predictor.hasPath());
  PredictionInput in = input(1.0, 0.1, 10);
  in.position = Vec3(1, 0, 1);
  in.velocity = Vec3(0, 0, -3);
  const Prediction b = predictor.predict(in, nullptr).value();
  EXPECT_TRUE(b.usedFallback);
  expectNear(b.positions[10], Vec3(1, 0, -2));

  const Vec3 p(5, 0, 5);
  ASSERT_TRUE(predictor.setPath(&p, 1, 0.1, 0.0).isOk());
  EXPECT_TRUE(predictor.hasPath());
  EXPECT_FALSE(predictor.predict(in, nullptr).value().usedFallback);
  predictor.clearPath();
  EXPECT_FALSE(predictor.hasPath());
  EXPECT_TRUE(predictor.predict(in, nullptr).value().usedFallback);
}

TEST(HostPathPredictor, RefusesBadPredictionInputToo) {
  HostPathPredictor predictor;
  expectInvalid(predictor.predict(input(0.0, -1.0, 10), nullptr).status(), "dt");
}

TEST(HostPathPredictor, ReusesTheCallersBuffer) {
  HostPathPredictor predictor;
  Prediction out;
  ASSERT_TRUE(predictor.predictInto(input(0.0, 0.05, 100), nullptr, out).isOk());
  const Vec3* buffer = out.positions.data();
  ASSERT_TRUE(predictor.predictInto(input(0.25, 0.05, 100), nullptr, out).isOk());
  EXPECT_EQ(out.positions.data(), buffer);
  EXPECT_EQ(out.t0, 0.25);
}

}  // namespace
}  // namespace cinetrack
