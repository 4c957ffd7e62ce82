// SPDX-License-Identifier: MIT
// The pruned CPU evaluation against the exhaustive one on the same requests: the same
// chosen track, the same five cheapest totals, bit-identical costs wherever a track was
// traced in full, lower bounds that are lower bounds, and fewer rays. The requests use
// the default swept collision, so the sweep rays are part of every comparison; one plan
// set runs without them too. Also the rules
// where pruning must stand aside: ties, the visibility texture, thread counts.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/planner/Planner.h"
#include "sdk/scene/Scene.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "sdk/tracks/Pcg32.h"
#include "tests/benchmark/ExhaustiveRays.h"
#include "tests/support/RandomScenes.h"

#if CINETRACK_HAS_EMBREE
#include "backends/embree_cpu/EmbreeRayBackend.h"
#endif

namespace cinetrack {
namespace {

constexpr int kSteps = 40;

// A plan's request through a 10 x 10 maze of 4 m cells: the target walks along +x from
// `walkStart`, the tracks run from a camera behind it to a point above and beside its
// end position.
EvaluationRequest mazeRequest(const TrackSet& set, const Vec3& walkStart, double side,
                              bool firstPlan, EvaluationMode mode, int stride) {
  PlannerConfig config;
  config.tracks.steps = kSteps;
  EvaluationRequest r = EvaluationRequest::fromConfig(config);
  r.tracks = &set;
  r.halfAxisExtents = set.halfAxisExtents(kSteps);
  const Vec3 velocity(1.4, 0, 0);
  for (int k = 0; k <= kSteps; ++k)
    r.sphereCentres.push_back(walkStart + Vec3(0, 1.2, 0) + k * r.dt * velocity);
  const Vec3 qStart = walkStart + Vec3(-4, 2, 0.3);
  const Vec3 qGoal = r.sphereCentres.back() + Vec3(-3, 1.5, side);
  HalfAxisScales scales;
  scales.value = {0.7, 1.0, 0.5, 0.9};
  r.transform = AnimationTransform::build(qStart, qGoal, Vec3(1, 0, 0), 1.0, scales);
  r.startTime = 3.0;
  r.firstPlan = firstPlan;
  r.playedVelocity = Vec3(1.0, 0.2, -0.3);
  r.mode = mode;
  r.histogramStride = stride;
  return r;
}

EvaluationResult evaluateOk(TrackEvaluator& evaluator, const RaySnapshot& scene,
                            const EvaluationRequest& request) {
  Result<EvaluationResult> r = evaluator.evaluate(scene, request);
  EXPECT_TRUE(r.isOk()) << r.status().message();
  return r.isOk() ? std::move(r).value() : EvaluationResult{};
}

// Every promise of a pruned result against the exhaustive one on the same request.
void expectSameAnswer(const EvaluationResult& exhaustive, const EvaluationResult& pruned) {
  ASSERT_EQ(pruned.costs.size(), exhaustive.costs.size());
  ASSERT_EQ(pruned.exactCost.size(), exhaustive.costs.size());
  EXPECT_TRUE(exhaustive.exactCost.empty());
  EXPECT_EQ(pruned.bestTrack, exhaustive.bestTrack);
  EXPECT_TRUE(pruned.costIsExact(pruned.bestTrack));
  EXPECT_EQ(meanOfFiveCheapest(pruned), meanOfFiveCheapest(exhaustive));
  for (size_t j = 0; j < exhaustive.costs.size(); ++j) {
    const CostBreakdown& e = exhaustive.costs[j];
    const CostBreakdown& p = pruned.costs[j];
    if (pruned.costIsExact(j)) {
      // Bit for bit: the same sums in the same order.
      EXPECT_EQ(p.total, e.total) << j;
      EXPECT_EQ(p.occlusion, e.occlusion) << j;
      EXPECT_EQ(p.collision, e.collision) << j;
      EXPECT_EQ(p.distanceRange, e.distanceRange) << j;
      EXPECT_EQ(p.viewAngle, e.viewAngle) << j;
      EXPECT_EQ(p.distanceChange, e.distanceChange) << j;
      EXPECT_EQ(p.transition, e.transition) << j;
    } else {
      EXPECT_LE(p.total, e.total) << j;
      EXPECT_EQ(p.distanceRange, e.distanceRange) << j;
      EXPECT_EQ(p.transition, e.transition) << j;
    }
  }
}

#if CINETRACK_HAS_EMBREE
class PrunedEvaluation : public ::testing::Test {
 protected:
  void SetUp() override {
    scene_ = std::make_unique<Scene>(EmbreeRayBackend::create(2).value());
    test::addBoxMaze(*scene_, 10, 4.0, 11);
    ASSERT_TRUE(scene_->commit().isOk());
  }
  const RaySnapshot& rays() const { return *scene_->snapshot()->rays; }
  std::unique_ptr<Scene> scene_;
};

TEST_F(PrunedEvaluation, ChoosesTheExhaustiveTrackWithFewerRaysOnManyPlans) {
  const TrackSet set = TrackSet::sample(500, 5.0, 3);
  CpuTrackEvaluator exhaustiveEvaluator, prunedEvaluator;
  Pcg32 rng(17);
  uint64_t exhaustiveRays = 0, prunedRays = 0, inexact = 0;
  const int plans = 12;
  for (int plan = 0; plan < plans; ++plan) {
    const Vec3 walkStart(2 + 36 * rng.nextDouble(), 0, 2 + 36 * rng.nextDouble());
    const double side = -4 + 8 * rng.nextDouble();
    const bool firstPlan = plan % 3 == 0;
    const auto e =
        evaluateOk(exhaustiveEvaluator, rays(),
                   mazeRequest(set, walkStart, side, firstPlan, EvaluationMode::Exhaustive, 4));
    const auto p =
        evaluateOk(prunedEvaluator, rays(),
                   mazeRequest(set, walkStart, side, firstPlan, EvaluationMode::Pruned, 4));
    SCOPED_TRACE("plan " + std::to_string(plan));
    expectSameAnswer(e, p);
    EXPECT_EQ(p.histogramStride, 4u);
    exhaustiveRays += e.rayCount;
    prunedRays += p.rayCount;
    inexact += std::count(p.exactCost.begin(), p.exactCost.end(), 0);
  }
  std::printf(
      "rays (sweeps included): exhaustive %llu, pruned %llu (%.2fx fewer); %llu of %d tracks "
      "not traced in full\n",
      static_cast<unsigned long long>(exhaustiveRays), static_cast<unsigned long long>(prunedRays),
      static_cast<double>(exhaustiveRays) / static_cast<double>(prunedRays),
      static_cast<unsigned long long>(inexact), plans * 500);
  EXPECT_LT(prunedRays, exhaustiveRays / 2);
}

// evaluation.swept_collision off: no sweep rays, pruned and exhaustive still agreeing, with no
// sweep ray cast or counted; the inside probes still are, and still mark the camera points that
// stand inside the maze's walls.
TEST_F(PrunedEvaluation, WithoutSweptCollisionTheAnswerStillMatches) {
  const TrackSet set = TrackSet::sample(300, 5.0, 6);
  CpuTrackEvaluator evaluator;
  Pcg32 rng(5);
  for (int plan = 0; plan < 3; ++plan) {
    const Vec3 walkStart(2 + 36 * rng.nextDouble(), 0, 2 + 36 * rng.nextDouble());
    EvaluationRequest exhaustive =
        mazeRequest(set, walkStart, 1.5, plan == 0, EvaluationMode::Exhaustive, 4);
    EvaluationRequest pruned =
        mazeRequest(set, walkStart, 1.5, plan == 0, EvaluationMode::Pruned, 4);
    exhaustive.sweptCollision = pruned.sweptCollision = false;
    const auto e = evaluateOk(evaluator, rays(), exhaustive);
    const auto p = evaluateOk(evaluator, rays(), pruned);
    SCOPED_TRACE("plan " + std::to_string(plan));
    expectSameAnswer(e, p);
    EXPECT_EQ(e.rayCount, 300u * kSteps * (exhaustive.targetSamples() + 1 + kClearanceRays));
    EXPECT_GT(e.crossedSteps, 0u);
    EXPECT_LE(p.crossedSteps, e.crossedSteps);
  }
}

// Steps near the target (CostParameters::nearTarget, here 2.5 m so that many tracks have
// some) raise the occlusion cost before their rays are traced: the pruned bound must hold
// and the answer match the exhaustive one. Against the same plans with the rule off
// (nearTarget 0): no track's occlusion falls, some rise, and the histograms and ray counts,
// which keep what the rays saw, are equal.
TEST_F(PrunedEvaluation, StepsNearTheTargetCountTheSameInBothEvaluations) {
  const TrackSet set = TrackSet::sample(400, 5.0, 8);
  CpuTrackEvaluator evaluator;
  Pcg32 rng(23);
  size_t raised = 0;
  for (int plan = 0; plan < 4; ++plan) {
    const Vec3 walkStart(2 + 36 * rng.nextDouble(), 0, 2 + 36 * rng.nextDouble());
    auto request = [&](EvaluationMode mode, double nearTarget) {
      EvaluationRequest r = mazeRequest(set, walkStart, 1.0, plan == 0, mode, 4);
      r.costs.nearTarget = nearTarget;
      return r;
    };
    const auto e = evaluateOk(evaluator, rays(), request(EvaluationMode::Exhaustive, 2.5));
    const auto p = evaluateOk(evaluator, rays(), request(EvaluationMode::Pruned, 2.5));
    const auto off = evaluateOk(evaluator, rays(), request(EvaluationMode::Exhaustive, 0));
    SCOPED_TRACE("plan " + std::to_string(plan));
    expectSameAnswer(e, p);
    ASSERT_EQ(off.costs.size(), e.costs.size());
    for (size_t j = 0; j < e.costs.size(); ++j) {
      EXPECT_GE(e.costs[j].occlusion, off.costs[j].occlusion) << j;
      EXPECT_EQ(e.costs[j].collision, off.costs[j].collision) << j;
      raised += e.costs[j].occlusion > off.costs[j].occlusion;
    }
    EXPECT_EQ(e.histograms.fail, off.histograms.fail);
    EXPECT_EQ(e.histograms.success, off.histograms.success);
    EXPECT_EQ(e.occludedRays, off.occludedRays);
  }
  EXPECT_GT(raised, 100u) << "the plans must bring many tracks near the target";
}

// Stride 1 traces every target ray of every track in phase one, so the histograms and the
// target rays' counts are the exhaustive ones. Only the crossing rays (sweep, probe,
// clearance) of tracks that cannot win are left untraced, and the answer is the same.
TEST_F(PrunedEvaluation, StrideOneCountsEveryTargetRayAndSavesOnlyCrossingRays) {
  const TrackSet set = TrackSet::sample(200, 5.0, 5);
  CpuTrackEvaluator evaluator;
  const Vec3 walkStart(14, 0, 18);
  const EvaluationRequest exhaustive =
      mazeRequest(set, walkStart, 2, false, EvaluationMode::Exhaustive, 1);
  const auto e = evaluateOk(evaluator, rays(), exhaustive);
  const auto p = evaluateOk(evaluator, rays(),
                            mazeRequest(set, walkStart, 2, false, EvaluationMode::Pruned, 1));
  expectSameAnswer(e, p);
  EXPECT_EQ(p.occludedRays, e.occludedRays);
  EXPECT_EQ(p.collidedRays, e.collidedRays);
  EXPECT_EQ(p.histograms.fail, e.histograms.fail);
  EXPECT_EQ(p.histograms.success, e.histograms.success);
  // Every target ray, and the crossing rays of the exact tracks' steps at least.
  const uint64_t samples = static_cast<uint64_t>(exhaustive.targetSamples());
  const uint64_t crossingRays = static_cast<uint64_t>(exhaustive.raysPerStep()) - samples;
  const auto exact = static_cast<uint64_t>(std::count(p.exactCost.begin(), p.exactCost.end(), 1));
  EXPECT_GE(p.rayCount, 200u * kSteps * samples + exact * kSteps * crossingRays);
  EXPECT_LT(p.rayCount, e.rayCount);
  // The maze's walls cut some tracks between samples; the pruned plan finds the crossings
  // of the steps it traced, never more.
  EXPECT_GT(e.crossedSteps, 0u);
  EXPECT_LE(p.crossedSteps, e.crossedSteps);
}

// The documented subsample: the pruned histograms are exactly the exhaustive counts of
// the steps k with k % stride == 0 of every track, read off the visibility texture.
// The reference classifies every ray of the request itself, one call on the exhaustive
// evaluation's rays, and counts the histogram rays (k + s) % stride == 0 of each step.
TEST_F(PrunedEvaluation, HistogramsCountEveryStrideThTargetRayOfEveryStep) {
  const TrackSet set = TrackSet::sample(300, 5.0, 6);
  CpuTrackEvaluator evaluator;
  const Vec3 walkStart(10, 0, 14);
  for (const int stride : {3, 8, 25}) {
    const EvaluationRequest request =
        mazeRequest(set, walkStart, 1.5, false, EvaluationMode::Pruned, stride);
    const auto p = evaluateOk(evaluator, rays(), request);
    std::vector<RayQuery> all = bench::exhaustiveRays(request, rays());
    std::vector<RayClass> classes(all.size());
    rays().classify(all.data(), all.size(), request.rayEpsilon, classes.data());
    const int samples = request.targetSamples();
    const size_t perTrack = static_cast<size_t>(kSteps) * request.raysPerStep();
    HalfAxisHistograms expected = HalfAxisHistograms::zeros(request.histogramResolution);
    uint64_t fails = 0, counted = 0;
    for (size_t j = 0; j < set.size(); ++j)
      for (int k = 1; k <= kSteps; ++k)
        for (int s = 0; s < samples; ++s) {
          if ((k + s) % stride != 0) continue;
          const RayClass c = classes[j * perTrack + static_cast<size_t>(k - 1) * samples + s];
          const bool fail = c != RayClass::Visible;
          fails += fail;
          ++counted;
          const Vec3 canonical = set[j].position(static_cast<double>(k) / kSteps);
          for (int bin : {HalfAxisHistograms::xBinIndex(canonical, request.halfAxisExtents,
                                                        request.histogramResolution),
                          HalfAxisHistograms::yBinIndex(canonical, request.halfAxisExtents,
                                                        request.histogramResolution)}) {
            if (bin < 0) continue;
            (fail ? expected.fail : expected.success)[bin] += 1;
          }
        }
    ASSERT_GT(fails, 0u) << "the maze must block some of the histogram rays";
    EXPECT_LT(fails, counted) << "and leave some of them clear";
    EXPECT_EQ(p.histograms.fail, expected.fail) << "stride " << stride;
    EXPECT_EQ(p.histograms.success, expected.success) << "stride " << stride;
    EXPECT_EQ(p.histogramStride, static_cast<uint32_t>(stride));
  }
}

// The answer does not depend on how many workers raced for the bound.
TEST_F(PrunedEvaluation, OneAndTwoWorkersChooseTheSameTrack) {
  const TrackSet set = TrackSet::sample(400, 5.0, 8);
  CpuTrackEvaluator one(std::make_shared<TbbWorkerPool>(1)),
      two(std::make_shared<TbbWorkerPool>(2));
  const Vec3 walkStart(6, 0, 22);
  const EvaluationRequest request =
      mazeRequest(set, walkStart, -2, false, EvaluationMode::Pruned, 8);
  const auto a = evaluateOk(one, rays(), request);
  const auto b = evaluateOk(two, rays(), request);
  EXPECT_EQ(a.bestTrack, b.bestTrack);
  EXPECT_EQ(meanOfFiveCheapest(a), meanOfFiveCheapest(b));
  // Histograms come from the fixed subsample, traced in full either way.
  EXPECT_EQ(a.histograms.fail, b.histograms.fail);
  EXPECT_EQ(a.histograms.success, b.histograms.success);
  for (size_t j = 0; j < set.size(); ++j)
    if (a.costIsExact(j) && b.costIsExact(j)) {
      EXPECT_EQ(a.costs[j].total, b.costs[j].total) << j;
    }
}

TEST_F(PrunedEvaluation, AVisibilityTextureRequestIsAnsweredExhaustively) {
  const TrackSet set = TrackSet::sample(100, 5.0, 2);
  CpuTrackEvaluator evaluator;
  EvaluationRequest request = mazeRequest(set, Vec3(10, 0, 10), 1, true, EvaluationMode::Pruned, 4);
  request.wantVisibilityTexture = true;
  const auto r = evaluateOk(evaluator, rays(), request);
  EXPECT_TRUE(r.exactCost.empty());
  EXPECT_EQ(r.histogramStride, 1u);
  // Every target ray and, with the default swept collision and camera radius, one sweep
  // ray, one inside probe and six clearance rays per step.
  ASSERT_TRUE(request.sweptCollision);
  ASSERT_GT(request.cameraRadius, 0.0f);
  EXPECT_EQ(r.rayCount, 100u * kSteps * (request.targetSamples() + 2 + kClearanceRays));
  EXPECT_EQ(r.visibilityTexture.tracks, 100);
}
#else
TEST(PrunedEvaluation, NeedsEmbree) {
  GTEST_SKIP() << "needs the Embree backend (CINETRACK_WITH_EMBREE)";
}
#endif

// The rule's own values, by hand: 20 samples, stride 8. Step 1 takes samples 7 and 15,
// step 8 takes 0, 8 and 16, step 5 takes 3, 11 and 19.
TEST(HistogramRays, TurnWithTheStep) {
  EXPECT_EQ(EvaluationRequest::firstHistogramRay(1, 8), 7);
  EXPECT_EQ(EvaluationRequest::firstHistogramRay(8, 8), 0);
  EXPECT_EQ(EvaluationRequest::firstHistogramRay(5, 8), 3);
  EXPECT_EQ(EvaluationRequest::firstHistogramRay(13, 8), 3);
  EXPECT_EQ(EvaluationRequest::firstHistogramRay(4, 1), 0);
  for (int s : {7, 15}) EXPECT_TRUE(EvaluationRequest::isHistogramRay(1, s, 8)) << s;
  for (int s : {0, 6, 8, 14, 16, 19}) EXPECT_FALSE(EvaluationRequest::isHistogramRay(1, s, 8)) << s;
  for (int s : {0, 8, 16}) EXPECT_TRUE(EvaluationRequest::isHistogramRay(8, s, 8)) << s;
  for (int s : {3, 11, 19}) EXPECT_TRUE(EvaluationRequest::isHistogramRay(5, s, 8)) << s;
  // 100 steps of 20 samples at stride 8: each turn of 8 steps takes 4 x 3 + 4 x 2 = 20
  // rays, 12 turns make 240, and steps 97 to 100 (first rays 7, 6, 5, 4) take 2 each.
  int taken = 0;
  for (int k = 1; k <= 100; ++k)
    for (int s = 0; s < 20; ++s) taken += EvaluationRequest::isHistogramRay(k, s, 8);
  EXPECT_EQ(taken, 248);
}

// Every ray left of x = 0 is visible, every other occluded; with only the ray weights
// non-zero, every track that stays left of the wall costs exactly 0, and those tie. The
// lowest index among them must win, as exhaustively, and none of them may be pruned.
class HalfSpaceSnapshot final : public RaySnapshot {
 public:
  void classify(const RayQuery* rays, size_t count, float, RayClass* classes) const override {
    for (size_t i = 0; i < count; ++i)
      classes[i] = rays[i].origin[0] < 0.0f ? RayClass::Visible : RayClass::Occluded;
  }
};

TEST(PrunedEvaluationTies, ExactTiesGoToTheLowestIndex) {
  const TrackSet set = TrackSet::sample(300, 5.0, 4);
  PlannerConfig config;
  config.tracks.steps = 20;
  config.costs.weights = {0.4, 0.2, 0.0, 0.0, 0.0, 0.0};
  EvaluationRequest request = EvaluationRequest::fromConfig(config);
  request.tracks = &set;
  request.halfAxisExtents = set.halfAxisExtents(config.tracks.steps);
  request.transform = AnimationTransform::build(Vec3(-1e-3, 0, 0), Vec3(-1e-3, 0, 1),
                                                Vec3(0, 0, -1), 1.0, HalfAxisScales{});
  for (int k = 0; k <= config.tracks.steps; ++k) request.sphereCentres.push_back(Vec3(-20, 0, 0.5));
  const HalfSpaceSnapshot snapshot;
  CpuTrackEvaluator evaluator;
  const auto e = evaluateOk(evaluator, snapshot, request);
  request.mode = EvaluationMode::Pruned;
  request.histogramStride = 16;
  const auto p = evaluateOk(evaluator, snapshot, request);

  size_t zeroCost = 0;
  for (const CostBreakdown& c : e.costs) zeroCost += c.total == 0.0;
  ASSERT_GE(zeroCost, 6u) << "the scene must make several tracks tie at 0";
  ASSERT_LT(zeroCost, set.size() / 2) << "and leave others to prune";
  expectSameAnswer(e, p);
  for (size_t j = 0; j < set.size(); ++j)
    if (e.costs[j].total == 0.0) {
      EXPECT_TRUE(p.costIsExact(j)) << j;
    }
  EXPECT_LT(p.rayCount, e.rayCount);
}

TEST(MeanOfFiveCheapest, SkipsBoundsAndHandlesFewTracks) {
  EvaluationResult r;
  for (double t : {5.0, 1.0, 4.0, 0.5, 3.0, 2.0, 0.1}) {
    CostBreakdown c;
    c.total = t;
    r.costs.push_back(c);
  }
  EXPECT_DOUBLE_EQ(meanOfFiveCheapest(r), (0.1 + 0.5 + 1.0 + 2.0 + 3.0) / 5);
  r.exactCost = {1, 1, 1, 1, 1, 1, 0};  // 0.1 is only a bound
  EXPECT_DOUBLE_EQ(meanOfFiveCheapest(r), (0.5 + 1.0 + 2.0 + 3.0 + 4.0) / 5);
  r.costs.resize(2);
  r.exactCost.resize(2);
  EXPECT_DOUBLE_EQ(meanOfFiveCheapest(r), 3.0);
  r.costs.clear();
  r.exactCost.clear();
  EXPECT_EQ(meanOfFiveCheapest(r), 0.0);
}

}  // namespace
}  // namespace cinetrack
