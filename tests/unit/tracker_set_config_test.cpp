// SPDX-License-Identifier: MIT
// Tracker::setConfig (ct_tracker_set_config): run-time keys change what the next plans
// and frames use; bad text, a broken rule or a creation-only key changes nothing and the
// error names the key.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "sdk/config/ConfigKeys.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

PlannerConfig quickConfig() {
  PlannerConfig config = test::fastTestConfig();
  config.async = false;
  return config;
}

std::unique_ptr<Tracker> makeTracker(BoxWorld& world, const PlannerConfig& config) {
  auto created = Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                                 sharedTbbWorkerPool(1));
  if (!created) {
    ADD_FAILURE() << created.status().message();
    return nullptr;
  }
  return std::move(created).value();
}

std::string dumpOf(const Tracker& tracker) {
  return plannerConfigToJson(tracker.effectiveConfig());
}

class TrackerSetConfig : public ::testing::Test {
 protected:
  void SetUp() override {
    world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
    world.commit();
    tracker = makeTracker(world, quickConfig());
    ASSERT_NE(tracker, nullptr);
    before = dumpOf(*tracker);
  }
  BoxWorld world;
  std::unique_ptr<Tracker> tracker;
  std::string before;
};

TEST_F(TrackerSetConfig, RunTimeKeysApply) {
  const Status s = tracker->setConfig(
      R"({"replan_interval_s": 0.5, "weights": {"occlusion": 0.3}, "look_damping_s": 0.2,
          "predictor": "constant_velocity"})");
  ASSERT_TRUE(s) << s.message();
  const PlannerConfig now = tracker->effectiveConfig();
  EXPECT_EQ(now.replanIntervalS, 0.5);
  EXPECT_EQ(now.weights.occlusion, 0.3);
  EXPECT_EQ(now.lookDampingS, 0.2);
  EXPECT_EQ(tracker->predictorKind(), PredictorKind::ConstantVelocity);
  EXPECT_EQ(now.tracks, quickConfig().tracks);  // untouched keys keep their values
}

TEST_F(TrackerSetConfig, ACreationKeyIsInvalidStateAndNamed) {
  const Status s = tracker->setConfig(R"({"replan_interval_s": 0.5, "tracks": 12})");
  EXPECT_EQ(s.code(), StatusCode::InvalidState);
  EXPECT_NE(s.message().find("tracks"), std::string::npos) << s.message();
  EXPECT_EQ(dumpOf(*tracker), before);  // the run-time key before it did not apply either
}

TEST_F(TrackerSetConfig, ACreationKeyAtItsValueIsAccepted) {
  const Status s = tracker->setConfig(before.c_str());
  EXPECT_TRUE(s) << s.message();
  EXPECT_EQ(dumpOf(*tracker), before);
}

TEST_F(TrackerSetConfig, BadInputChangesNothingAndNamesTheKey) {
  const char* const bad[][2] = {
      {R"({"replan_interval_s": 0.5, "replan_progress": 2})", "replan_progress"},
      {R"({"look_damping_s": 0.2, "weights": {"occlusionn": 1}})", "weights.occlusionn"},
      {R"({"distance_range": [8, 2]})", "distance_range"},
      {R"({"viewpoints": [{"distance": 4, "elevation_deg": 20}]})", "viewpoints[0].azimuth_deg"},
      {R"({"replan_interval_s": 0.5,)", "malformed JSON"},
  };
  for (const auto& [text, named] : bad) {
    SCOPED_TRACE(text);
    const Status s = tracker->setConfig(text);
    EXPECT_EQ(s.code(), StatusCode::InvalidArgument);
    EXPECT_NE(s.message().find(named), std::string::npos) << s.message();
    EXPECT_EQ(dumpOf(*tracker), before);
  }
}

TEST_F(TrackerSetConfig, TheNextPlansUseTheNewSettings) {
  TargetState target;
  CameraPose pose;
  ASSERT_TRUE(tracker->reset(target, nullptr));
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  const uint64_t plansBefore = tracker->stats().plans;
  // A standing target plans every replan_interval_s: a long interval leaves 1 s without one.
  ASSERT_TRUE(tracker->setConfig(R"({"replan_interval_s": 10, "replan_progress": 1})"));
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  EXPECT_EQ(tracker->stats().plans, plansBefore);
  ASSERT_TRUE(tracker->setConfig(R"({"replan_interval_s": 0.1})"));
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  EXPECT_GE(tracker->stats().plans, plansBefore + 5);
}

}  // namespace
}  // namespace cinetrack
