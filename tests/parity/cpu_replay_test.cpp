// SPDX-License-Identifier: MIT
// The plan recorder and its replay on the CPU alone: a recorded tracker run (async off)
// replays plan by plan through a fresh CPU evaluator to the same results, and the
// comparison helper applies docs/DESIGN.md#parity's choice bounds (and catches a bad choice).

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "tests/support/RecordingTrackEvaluator.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

PlannerConfig smallExhaustiveConfig() {
  return exhaustiveReplayConfig(200, 20);
}

std::vector<RecordedPlan> recordPillarRun(const PlannerConfig& config) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
  for (int i = 0; i < 4; ++i) {
    const double x = i % 2 ? 2.0 : -2.0;
    world.addBox(Vec3(x - 0.4, 0, -3.0 - 4.0 * i), Vec3(x + 0.4, 3, -2.2 - 4.0 * i));
  }
  world.commit();
  auto recorder = std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
  const ScriptedTarget target({Vec3(0, 0, 0), Vec3(0, 0, -12)}, 1.5);
  runTracker(world.scene(), config, target, 1.0 / 30.0, false, recorder);
  return recorder->plans();
}

TEST(PlanRecorder, ReplayThroughAFreshCpuEvaluatorReproducesEveryPlan) {
  const std::vector<RecordedPlan> plans = recordPillarRun(smallExhaustiveConfig());
  ASSERT_GE(plans.size(), 20u);
  // One shared copy of the track set for the whole run, and every snapshot kept.
  for (const RecordedPlan& p : plans) {
    EXPECT_EQ(p.tracks.get(), plans.front().tracks.get());
    EXPECT_EQ(p.request.tracks, p.tracks.get());
    ASSERT_TRUE(p.snapshot);
  }

  CpuTrackEvaluator fresh;
  auto replayed = replay(plans, fresh);
  ASSERT_TRUE(replayed.isOk()) << replayed.status().message();
  ASSERT_EQ(replayed.value().size(), plans.size());
  for (size_t i = 0; i < plans.size(); ++i) {
    const EvaluationResult& a = plans[i].result;
    const EvaluationResult& b = replayed.value()[i];
    EXPECT_EQ(a.bestTrack, b.bestTrack) << "plan " << i;
    ASSERT_EQ(a.costs.size(), b.costs.size());
    for (size_t j = 0; j < a.costs.size(); ++j) ASSERT_EQ(a.costs[j].total, b.costs[j].total);
    EXPECT_EQ(a.histograms.fail, b.histograms.fail);
    EXPECT_EQ(a.histograms.success, b.histograms.success);
  }
  EXPECT_EQ(fresh.preparationCount(), 1u);

  const ChoiceComparison c = compareChoices(plans, replayed.value());
  EXPECT_EQ(c.plans, plans.size());
  EXPECT_EQ(c.identicalChoices, plans.size());
  EXPECT_EQ(c.worstExcess, 0.0);
  EXPECT_TRUE(c.withinSpecBounds());
}

TEST(PlanRecorder, ComparisonFailsAChoiceThatCostsTooMuch) {
  EvaluationResult reference;
  reference.costs.resize(3);
  reference.costs[0].total = 0.5;
  reference.costs[1].total = 0.1;
  reference.costs[2].total = 0.1 + 1.5e-3;
  reference.bestTrack = 1;
  EvaluationResult near = reference, far = reference;
  near.bestTrack = 2;  // within 2e-3: allowed, but not identical
  far.bestTrack = 0;

  const ChoiceComparison withNear = compareChoices({reference, reference}, {reference, near});
  EXPECT_EQ(withNear.identicalChoices, 1u);
  EXPECT_NEAR(withNear.worstExcess, 1.5e-3, 1e-12);
  EXPECT_EQ(withNear.worstPlan, 1u);
  EXPECT_FALSE(withNear.withinSpecBounds()) << "50 % identical choices is below 99 %";

  std::vector<EvaluationResult> many(200, reference), candidate(200, reference);
  candidate[7] = near;
  EXPECT_TRUE(compareChoices(many, candidate).withinSpecBounds());
  candidate[9] = far;
  const ChoiceComparison withFar = compareChoices(many, candidate);
  EXPECT_FALSE(withFar.withinSpecBounds());
  EXPECT_EQ(withFar.worstPlan, 9u);

  candidate.pop_back();
  EXPECT_FALSE(compareChoices(many, candidate).sizesMatch);
}

// A snapshot on the stack cannot be kept for a replay: the recorder says so instead of
// recording a plan that could not be replayed.
TEST(PlanRecorder, RefusesASnapshotNotOwnedBySharedPtr) {
  class NothingInTheWay final : public RaySnapshot {
   public:
    void classify(const RayQuery*, size_t count, float, RayClass* classes) const override {
      std::fill(classes, classes + count, RayClass::Visible);
    }
  };
  const PlannerConfig config = smallExhaustiveConfig();
  const TrackSet tracks = TrackSet::sample(16, config.tracks.tangentRadius, config.tracks.seed);
  EvaluationRequest request = EvaluationRequest::fromConfig(config);
  request.tracks = &tracks;
  request.halfAxisExtents = tracks.halfAxisExtents(config.tracks.steps);
  request.transform =
      AnimationTransform::build(Vec3(0, 1, 4), Vec3(0, 1, 0), Vec3(0, 0, -1), 1.0, {});
  request.sphereCentres.assign(config.tracks.steps + 1, Vec3(0, 1.2, -2));

  RecordingTrackEvaluator recorder(std::make_shared<CpuTrackEvaluator>());
  NothingInTheWay onStack;
  auto refused = recorder.evaluate(onStack, request);
  EXPECT_EQ(refused.status().code(), StatusCode::InvalidState);
  EXPECT_EQ(recorder.planCount(), 0u);

  auto shared = std::make_shared<NothingInTheWay>();
  auto recorded = recorder.evaluate(*shared, request);
  ASSERT_TRUE(recorded.isOk()) << recorded.status().message();
  ASSERT_EQ(recorder.planCount(), 1u);
  EXPECT_EQ(recorder.plans().front().snapshot.get(), shared.get());
  recorder.clear();
  EXPECT_EQ(recorder.planCount(), 0u);
}

}  // namespace
}  // namespace cinetrack::test
