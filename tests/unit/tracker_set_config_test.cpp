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
  config.threads.async = false;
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
      R"({
          "schedule": {"interval_s": 0.5},
          "costs": {"weights": {"occlusion": 0.3}},
          "playback": {"look_damping_s": 0.2},
          "prediction": {"predictor": "constant_velocity"}})");
  ASSERT_TRUE(s) << s.message();
  const PlannerConfig now = tracker->effectiveConfig();
  EXPECT_EQ(now.schedule.intervalS, 0.5);
  EXPECT_EQ(now.costs.weights.occlusion, 0.3);
  EXPECT_EQ(now.playback.lookDampingS, 0.2);
  EXPECT_EQ(tracker->predictorKind(), PredictorKind::ConstantVelocity);
  EXPECT_EQ(now.tracks.count, quickConfig().tracks.count);  // untouched keys keep their values
}

TEST_F(TrackerSetConfig, ACreationKeyIsInvalidStateAndNamed) {
  const Status s =
      tracker->setConfig(R"({"schedule": {"interval_s": 0.5}, "tracks": {"count": 12}})");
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
      {R"({"schedule": {"interval_s": 0.5, "progress": 2}})", "schedule.progress"},
      {R"({"playback": {"look_damping_s": 0.2}, "costs": {"weights": {"occlusionn": 1}}})",
       "weights.occlusionn"},
      {R"({"costs": {"distance_range_m": [8, 2]}})", "costs.distance_range_m"},
      {R"({"goal": {"viewpoints": [{"distance": 4, "elevation_deg": 20}]}})",
       "viewpoints[0].azimuth_deg"},
      {R"({"schedule": {"interval_s": 0.5},)", "malformed JSON"},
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
  // A standing target plans every schedule.interval_s: a long interval leaves 1 s without one.
  ASSERT_TRUE(tracker->setConfig(R"({"schedule": {"interval_s": 10, "progress": 1}})"));
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  EXPECT_EQ(tracker->stats().plans, plansBefore);
  ASSERT_TRUE(tracker->setConfig(R"({"schedule": {"interval_s": 0.1}})"));
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  EXPECT_GE(tracker->stats().plans, plansBefore + 5);
}

}  // namespace
}  // namespace cinetrack
