// SPDX-License-Identifier: MIT
// The values the tracker keeps for debug drawing (Tracker::debug, ct_tracker_get_debug):
// the cheapest tracks of a plan in cost order, the candidate viewpoints' positions, the
// sight probe's last rays and the view guard's state, each against values worked out by
// hand.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/planner/Planner.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "sdk/tracker/SightProbe.h"
#include "sdk/tracker/ViewGuard.h"
#include "sdk/viewpoints/GoalSelector.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

using test::BoxWorld;

EvaluationResult withTotals(const std::vector<double>& totals) {
  EvaluationResult e;
  for (double t : totals) {
    CostBreakdown c;
    c.total = t;
    e.costs.push_back(c);
  }
  return e;
}

TEST(CheapestTracks, FiveCheapestInCostOrderTiesToTheLowerIndex) {
  const EvaluationResult e = withTotals({5, 1, 3, 1, 9, 2, 7});
  EXPECT_EQ(cheapestTracks(e, 5), (std::vector<size_t>{1, 3, 5, 2, 0}));
  EXPECT_EQ(cheapestTracks(e, 2), (std::vector<size_t>{1, 3}));
  EXPECT_EQ(cheapestTracks(withTotals({4, 2}), 5), (std::vector<size_t>{1, 0}));
  EXPECT_TRUE(cheapestTracks(EvaluationResult{}, 5).empty());
}

TEST(CheapestTracks, APrunedEvaluationsLowerBoundsAreSkipped) {
  EvaluationResult e = withTotals({5, 0.5, 3, 1, 9, 2, 7});
  e.exactCost = {1, 0, 1, 1, 1, 0, 1};  // 0.5 and 2 are bounds, not costs
  EXPECT_EQ(cheapestTracks(e, 5), (std::vector<size_t>{3, 2, 0, 6, 4}));
}

class EmptyRays final : public RaySnapshot {
 public:
  void classify(const RayQuery*, size_t count, float, RayClass* classes) const override {
    for (size_t i = 0; i < count; ++i) classes[i] = RayClass::Visible;
  }
};

TEST(GoalSelectionPositions, EveryCandidateKeepsItsCameraPosition) {
  GoalSelector selector = GoalSelector::fromConfig(PlannerConfig{}).value();
  // Target sphere at (0, 1.2, 0) facing -Z: behind is +Z, right is +X.
  const TargetFrame frame(Vec3(0, 1.2, 0), Vec3(0, 0, -1));
  const std::vector<Viewpoint> viewpoints = {{5, 0, 0}, {5, 30, 90}, {2, 0, 180}};
  GoalSelection goal;
  ASSERT_TRUE(selector.select(viewpoints, EmptyRays{}, frame, goal));
  ASSERT_EQ(goal.viewpoints.size(), 3u);
  EXPECT_TRUE(goal.viewpoints[0].position.isApprox(Vec3(0, 1.2, 5), 1e-12));
  // 5 cos 30 = 4.3301 to the right, 5 sin 30 = 2.5 up.
  EXPECT_TRUE(goal.viewpoints[1].position.isApprox(Vec3(4.330127, 3.7, 0), 1e-6));
  EXPECT_TRUE(goal.viewpoints[2].position.isApprox(Vec3(0, 1.2, -2), 1e-12));
  EXPECT_EQ(goal.index, 0);
  EXPECT_TRUE(goal.position.isApprox(goal.viewpoints[0].position));
}

TEST(SightProbeRays, TheLastLookKeepsItsSixRaysAndTheirClasses) {
  BoxWorld world;
  world.addBox(Vec3(-2, 0, 2.5), Vec3(2, 3, 3));  // a wall across the whole view
  world.commit();
  SightProbeSettings settings;
  settings.targetRadius = 0.4;
  SightProbe probe(settings);
  EXPECT_EQ(probe.lastRayCount(), 0u);
  const Vec3 camera(0, 1.2, 6), centre(0, 1.2, 0);
  probe.look(*world.scene().snapshot()->rays, camera, centre, false);
  ASSERT_EQ(probe.lastRayCount(), 6u);
  const auto& rays = probe.lastRays();
  EXPECT_TRUE(rays[0].to.isApprox(Vec3(0.4, 1.2, 0)));
  EXPECT_TRUE(rays[3].to.isApprox(Vec3(0, 0.8, 0)));
  EXPECT_TRUE(rays[5].to.isApprox(Vec3(0, 1.2, -0.4)));
  for (const SightRay& r : rays) {
    EXPECT_EQ(r.from, camera);
    EXPECT_EQ(r.rayClass, RayClass::Occluded);
  }
  // From in front of the wall every ray is clear.
  probe.look(*world.scene().snapshot()->rays, Vec3(0, 1.2, 2), centre, false);
  for (const SightRay& r : probe.lastRays()) EXPECT_EQ(r.rayClass, RayClass::Visible);
  probe.restart();
  EXPECT_EQ(probe.lastRayCount(), 0u);
}

TEST(ViewGuardState, ActiveWhileItHoldsAnOffset) {
  BoxWorld world;
  world.addBox(Vec3(-20, -1, -20), Vec3(20, 0, 20));  // floor
  world.commit();
  ViewGuard guard{ViewGuardSettings{}};
  EXPECT_FALSE(guard.active());
  const Vec3 planned(0, 1.2, 6), centre(0, 1.2, 0);
  guard.apply(*world.scene().snapshot()->rays, planned, centre, 1.0 / 60, true);
  EXPECT_FALSE(guard.active());  // a clear view: nothing to move
  EXPECT_EQ(guard.offset(), Vec3::Zero());

  world.addBox(Vec3(-0.3, 0, 3.4), Vec3(0.3, 3, 3.6));  // a post in the way
  world.commit();
  guard.apply(*world.scene().snapshot()->rays, planned, centre, 1.0 / 60, true);
  EXPECT_TRUE(guard.active());
  EXPECT_EQ(guard.state(), ViewGuard::State::Holding);  // at the spot, the post in the way
  EXPECT_GT(guard.offset().norm(), 0.1);
  guard.reset();
  EXPECT_FALSE(guard.active());
}

class TrackerDebugTest : public ::testing::Test {
 protected:
  void SetUp() override {
    world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
    world.commit();
    config = test::fastTestConfig();
    config.target.radiusM = 0.5;
    config.target.offsetM = Vec3(0, 1.5, 0);
    config.costs.distanceMinM = 2.5;
    config.costs.distanceMaxM = 7.0;
    auto created = Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                                   sharedTbbWorkerPool(1));
    ASSERT_TRUE(created) << created.status().message();
    tracker = std::move(created).value();
    target.position = Vec3(1, 0, 2);
    target.velocity = Vec3(0, 0, -1);
  }
  BoxWorld world;
  PlannerConfig config;
  std::unique_ptr<Tracker> tracker;
  TargetState target;
};

TEST_F(TrackerDebugTest, EmptyBeforeTheFirstUpdate) {
  const TrackerDebug d = tracker->debug();
  EXPECT_EQ(d.plan, nullptr);
  EXPECT_EQ(d.sightRayCount, 0u);
  EXPECT_FALSE(d.viewGuardActive);
  EXPECT_EQ(d.targetRadius, 0.5);
  EXPECT_EQ(d.distanceMin, 2.5);
  EXPECT_EQ(d.distanceMax, 7.0);
}

TEST_F(TrackerDebugTest, AfterAPlanFiveTracksCheapestFirstAndTheSphereOfTheFrame) {
  CameraPose pose;
  ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  const TrackerDebug d = tracker->debug();
  ASSERT_NE(d.plan, nullptr);
  const PlanResult& plan = *d.plan;
  EXPECT_EQ(d.plan, tracker->currentPlan());  // sync: the plan made in this update plays
  ASSERT_EQ(plan.bestTracks.size(), 5u);
  EXPECT_EQ(plan.bestTracks[0].index, plan.trackIndex);
  for (size_t r = 0; r < 5; ++r) {
    const RankedTrack& t = plan.bestTracks[r];
    EXPECT_EQ(t.cost, plan.evaluation.costs[t.index].total);
    if (r > 0) {
      EXPECT_LE(plan.bestTracks[r - 1].cost, t.cost);
    }
    ASSERT_EQ(t.points.size(), static_cast<size_t>(config.tracks.steps) + 1);
  }
  // The first is the played curve itself, point for point.
  for (int k = 0; k <= config.tracks.steps; k += 10)
    EXPECT_TRUE(
        plan.bestTracks[0].points[k].isApprox(plan.track.position(double(k) / config.tracks.steps)));
  EXPECT_EQ(plan.goal.viewpoints.size(), config.goal.viewpoints.size());
  EXPECT_GE(plan.goal.index, 0);

  // The sphere of this frame: position (1, 0, 2) plus the offset (0, 1.5, 0).
  EXPECT_TRUE(d.targetCentre.isApprox(Vec3(1, 1.5, 2)));
  EXPECT_EQ(d.targetRadius, 0.5);
  ASSERT_EQ(d.sightRayCount, 6u);
  EXPECT_FALSE(d.viewGuardActive);  // nothing committed since the plan: the guard rests
  for (const SightRay& r : d.sightRays) {
    EXPECT_TRUE(r.from.isApprox(pose.position));  // the guard rests: shown is played
    EXPECT_NEAR((r.to - d.targetCentre).norm(), 0.5, 1e-12);
    EXPECT_EQ(r.rayClass, RayClass::Visible);  // nothing but a floor
  }
}

TEST_F(TrackerDebugTest, AResetForgetsThePlanAndTheRays) {
  CameraPose pose;
  ASSERT_TRUE(tracker->update(1.0 / 60, target, pose));
  ASSERT_NE(tracker->debug().plan, nullptr);
  ASSERT_TRUE(tracker->reset(target, nullptr));
  const TrackerDebug d = tracker->debug();
  EXPECT_EQ(d.plan, nullptr);
  EXPECT_EQ(d.sightRayCount, 0u);
}

}  // namespace
}  // namespace cinetrack
