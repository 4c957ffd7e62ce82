// SPDX-License-Identifier: MIT
// Whole tracker runs through small scenes built in the test: visibility kept behind a
// wall, the adaptive scale in a corridor, continuity across re-plans, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <utility>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/RecordingTrackEvaluator.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

double meanVisibilityFrom(const std::vector<FrameRecord>& frames, double fromTime) {
  double sum = 0;
  int n = 0;
  for (const FrameRecord& f : frames)
    if (f.time >= fromTime) {
      sum += f.visibility;
      ++n;
    }
  return n ? sum / n : 0.0;
}

// The target walks along -Z past a long wall on its right. The first viewpoint (30
// degrees to the right, behind) lies beyond the wall, so the camera must take another.
TEST(TrackerRuns, WallBlockingTheFirstViewpointKeepsTheTargetInView) {
  BoxWorld world;
  world.addBox(Vec3(1.5, 0, -30), Vec3(1.7, 3, 6));
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  world.commit();
  const ScriptedTarget target({Vec3(0, 0, 0), Vec3(0, 0, -15)}, 1.5);
  PlannerConfig config = fastTestConfig();
  config.prediction.predictor = PredictorKind::Bullet;  // the product's default, on a real floor
  const auto frames = runTracker(world, config, target);
  ASSERT_FALSE(frames.empty());
  const double visibility = meanVisibilityFrom(frames, 2.0);
  RecordProperty("mean_visibility", std::to_string(visibility));
  std::printf("mean visibility from 2 s on: %.3f, plans: %llu, last goal viewpoint: %d\n",
              visibility, static_cast<unsigned long long>(frames.back().stats.plans),
              frames.back().stats.goalViewpoint);
  EXPECT_GE(visibility, 0.9);
  for (const FrameRecord& f : frames) EXPECT_LT(f.pose.position.x(), 1.5) << "t = " << f.time;
}

// A straight corridor 3 m wide: the side scales shrink; out in the open they grow back.
TEST(TrackerRuns, AdaptiveScaleShrinksInACorridorAndRecoversInTheOpen) {
  BoxWorld world;
  world.addBox(Vec3(1.5, 0, -14), Vec3(2.0, 4, 4));
  world.addBox(Vec3(-2.0, 0, -14), Vec3(-1.5, 4, 4));
  world.addBox(Vec3(-60, -1, -80), Vec3(60, 0, 10));
  world.commit();
  const ScriptedTarget target({Vec3(0, 0, 0), Vec3(0, 0, -50)}, 2.0);
  const auto frames = runTracker(world, fastTestConfig(), target);

  // Within the first 10 plans, both side scales fall below 0.5.
  bool shrunk = false;
  double smallestPlusX = 1, smallestMinusX = 1;
  for (const FrameRecord& f : frames) {
    if (f.stats.plans > 10) break;
    smallestPlusX = std::min(smallestPlusX, f.stats.scales.value[kPlusX]);
    smallestMinusX = std::min(smallestMinusX, f.stats.scales.value[kMinusX]);
    if (f.stats.scales.value[kPlusX] < 0.5 && f.stats.scales.value[kMinusX] < 0.5) shrunk = true;
  }
  std::printf(
      "smallest side scales in the first 10 plans: +x %.3f, -x %.3f; at the end: +x %.3f, -x "
      "%.3f\n",
      smallestPlusX, smallestMinusX, frames.back().stats.scales.value[kPlusX],
      frames.back().stats.scales.value[kMinusX]);
  EXPECT_TRUE(shrunk);
  // At the end, far from the corridor, they are back above 0.9.
  const TrackerStats& last = frames.back().stats;
  EXPECT_GT(last.scales.value[kPlusX], 0.9);
  EXPECT_GT(last.scales.value[kMinusX], 0.9);
}

// The scene shared by the continuity and determinism runs: a few pillars on a floor.
void buildPillars(BoxWorld& world) {
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
  for (int i = 0; i < 6; ++i) {
    const double z = -3.0 - 4.0 * i;
    const double x = (i % 2 ? 2.5 : -2.5);
    world.addBox(Vec3(x - 0.5, 0, z - 0.5), Vec3(x + 0.5, 3, z + 0.5));
  }
  world.commit();
}

const ScriptedTarget kZigZag({Vec3(0, 0, 0), Vec3(0, 0, -8), Vec3(4, 0, -14), Vec3(-2, 0, -24)},
                             1.8);

// minSwitches: how many re-plans the run must have played for the check to mean something.
// A tolerance of 0 skips that derivative.
void expectContinuousAcrossReplans(const std::vector<FrameRecord>& frames, double velocityTolerance,
                                   double accelerationTolerance = 0, int minSwitches = 21) {
  int switches = 0;
  for (size_t i = 1; i < frames.size(); ++i) {
    const auto& previous = frames[i - 1].plan;
    const auto& now = frames[i].plan;
    if (!previous || now == previous) continue;
    ++switches;
    const double t0 = now->startTime;
    const double uOld = (t0 - previous->startTime) / previous->horizon;
    const Vec3 oldPosition = previous->track.position(uOld);
    const Vec3 newPosition = now->track.position(0.0);
    EXPECT_LT((newPosition - oldPosition).norm(), 1e-6 * (1.0 + oldPosition.norm()))
        << "t0 = " << t0;
    if (velocityTolerance > 0) {
      const Vec3 oldVelocity = previous->track.velocity(uOld);
      const Vec3 newVelocity = now->track.velocity(0.0);
      EXPECT_LT((newVelocity - oldVelocity).norm(), velocityTolerance) << "t0 = " << t0;
    }
    if (accelerationTolerance > 0) {
      const Vec3 oldAcceleration = previous->track.acceleration(uOld);
      const Vec3 newAcceleration = now->track.acceleration(0.0);
      EXPECT_LT((newAcceleration - oldAcceleration).norm(), accelerationTolerance) << "t0 = " << t0;
    }
  }
  EXPECT_GE(switches, minSwitches);
}

// The zig-zag walk through the pillars under one continuity rule, played as planned
// (no switch smoothing).
std::vector<FrameRecord> zigZagUnder(Continuity continuity) {
  BoxWorld world;
  buildPillars(world);
  PlannerConfig config = fastTestConfig();
  config.evaluation.continuity = continuity;
  config.playback.switchSmoothingS = 0.0;
  // The guard off: the pose is the played curve, whose joins these tests measure. Where a
  // pillar crosses the view the guard's way in is a pop of its own (measured in
  // docs/RESULTS.md, "The view guard: a held spot and a damped way back"), which would
  // hide them.
  config.viewGuard.releaseS = 0.0;
  return runTracker(world, config, kZigZag);
}

TEST(TrackerRuns, PlaybackIsContinuousAcrossReplans) {
  // Even the paper's rule, whose tracks start with their own velocity, joins up in
  // position; what smoothing adds on top is tested below.
  const auto frames = zigZagUnder(Continuity::Penalty);
  expectContinuousAcrossReplans(frames, 0.0);
  // The pose itself never jumps: per frame it moves no further than the track's speed
  // allows.
  for (size_t i = 1; i < frames.size(); ++i)
    EXPECT_LT((frames[i].pose.position - frames[i - 1].pose.position).norm(), 1.0)
        << frames[i].time;
}

TEST(TrackerRuns, BlendContinuityKeepsVelocityAndAccelerationAcrossReplans) {
  expectContinuousAcrossReplans(zigZagUnder(Continuity::Blend), 1e-6, 1e-5);
}

TEST(TrackerRuns, C1ContinuityKeepsTheVelocityAcrossReplans) {
  expectContinuousAcrossReplans(zigZagUnder(Continuity::C1), 1e-6);
}

// The played pose's jerk by third differences at the frame rate: its largest value and
// 95th percentile. An instant switch of tracks is a velocity kink, which third
// differences show as a burst of jerk.
std::pair<double, double> poseJerk(const std::vector<FrameRecord>& frames, double dt) {
  std::vector<double> jerk;
  for (size_t i = 3; i < frames.size(); ++i) {
    const Vec3 d3 = frames[i].pose.position - 3.0 * frames[i - 1].pose.position +
                    3.0 * frames[i - 2].pose.position - frames[i - 3].pose.position;
    jerk.push_back(d3.norm() / (dt * dt * dt));
  }
  std::sort(jerk.begin(), jerk.end());
  return {jerk.back(), jerk[jerk.size() * 95 / 100]};
}

TEST(TrackerRuns, SwitchSmoothingRemovesTheJerkOfReplans) {
  BoxWorld world;
  buildPillars(world);
  // Under the paper's penalty rule, whose switches are kinks; blend candidates have none.
  PlannerConfig sharp = fastTestConfig();
  sharp.evaluation.continuity = Continuity::Penalty;
  sharp.playback.switchSmoothingS = 0.0;
  PlannerConfig smooth = sharp;
  smooth.playback.switchSmoothingS = 0.5;
  const double dt = 1.0 / 60.0;
  const auto sharpFrames = runTracker(world, sharp, kZigZag);
  const auto smoothFrames = runTracker(world, smooth, kZigZag);
  const auto [sharpMax, sharpP95] = poseJerk(sharpFrames, dt);
  const auto [smoothMax, smoothP95] = poseJerk(smoothFrames, dt);
  std::printf("pose jerk, m/s^3: instant switch max %.1f p95 %.1f, smoothed max %.1f p95 %.1f\n",
              sharpMax, sharpP95, smoothMax, smoothP95);
  EXPECT_LT(smoothMax, 0.25 * sharpMax);
  EXPECT_LT(smoothP95, 0.5 * sharpP95);
  // Smoothing keeps the camera near what was planned. Re-plans (every 0.25 s) come
  // before a 0.5 s fade ends, so the offset is always there; it is bounded by the
  // switches' velocity differences times a fraction of the fade (0.3 m with the paper's
  // costs, 0.75 m with swept collision, which picks other tracks here). A fade that
  // accumulated instead of fading would exceed it.
  for (size_t i = 0; i < smoothFrames.size(); ++i) {
    const auto& plan = smoothFrames[i].plan;
    if (!plan) continue;
    const Vec3 planned =
        plan->track.position((smoothFrames[i].time - plan->startTime) / plan->horizon);
    EXPECT_LT((smoothFrames[i].pose.position - planned).norm(), 1.0) << smoothFrames[i].time;
  }
}

// A wall moved onto the camera: the camera finds itself inside geometry and the next
// update plans at once, long before the regular re-plan would, and the new plan takes it
// out. Regular re-plans are pushed far away so that only the trigger can launch one.
// The blend candidates are C2 across re-plans where the paper's penalty rule is only C0:
// the played pose's jerk drops by far more than the noise between two runs.
TEST(TrackerRuns, BlendContinuityRemovesTheJerkOfReplans) {
  const double dt = 1.0 / 60.0;
  const auto [penaltyMax, penaltyP95] = poseJerk(zigZagUnder(Continuity::Penalty), dt);
  const auto [blendMax, blendP95] = poseJerk(zigZagUnder(Continuity::Blend), dt);
  std::printf("pose jerk, m/s^3: penalty max %.1f p95 %.1f, blend max %.1f p95 %.1f\n", penaltyMax,
              penaltyP95, blendMax, blendP95);
  EXPECT_LT(blendMax, 0.5 * penaltyMax);
  EXPECT_LT(blendP95, 0.5 * penaltyP95);
}

// A tracker over a floor whose regular re-plans are pushed far away, so that only a
// trigger can launch a plan, after a second of standing still at the origin.
struct TriggerOnlyRun {
  BoxWorld world;
  std::unique_ptr<Tracker> tracker;
  PlannerConfig config = fastTestConfig();
  TargetState target;  // stands still at the origin
  CameraPose pose;
  static constexpr double kDt = 1.0 / 60.0;

  explicit TriggerOnlyRun(int replanOccludedRays,
                          double viewGuardReleaseS = PlannerConfig{}.viewGuard.releaseS) {
    world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
    world.commit();
    config.viewGuard.releaseS = viewGuardReleaseS;
    config.schedule.intervalS = 100;
    config.schedule.progress = 1.0;
    config.schedule.deviationM = 100;
    config.schedule.occludedRays = replanOccludedRays;
    auto created = Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                                   sharedTbbWorkerPool(2));
    EXPECT_TRUE(created.isOk()) << created.status().message();
    if (!created.isOk()) return;
    tracker = std::move(created).value();
    frames(60);
  }
  void frames(int n) {
    for (int frame = 0; frame < n; ++frame) EXPECT_TRUE(tracker->update(kDt, target, pose).isOk());
  }
};

TEST(TrackerRuns, CameraInsideGeometryTriggersAnImmediatePlan) {
  TriggerOnlyRun run(PlannerConfig{}.schedule.occludedRays);  // the default trigger
  ASSERT_TRUE(run.tracker);
  BoxWorld& world = run.world;
  Tracker& tracker = *run.tracker;
  const TargetState& target = run.target;
  CameraPose& pose = run.pose;
  const double dt = TriggerOnlyRun::kDt;
  const uint64_t plansBefore = tracker.stats().plans;
  EXPECT_EQ(tracker.stats().insideTriggers, 0u);

  // A 2 m box closes around the camera.
  world.addBox(pose.position - Vec3::Constant(1.0), pose.position + Vec3::Constant(1.0), true);
  world.commit();
  ASSERT_TRUE(tracker.update(dt, target, pose).isOk());  // finds the camera inside
  EXPECT_EQ(tracker.stats().insideTriggers, 1u);
  ASSERT_TRUE(tracker.update(dt, target, pose).isOk());  // plans at once
  EXPECT_EQ(tracker.stats().plans, plansBefore + 1);

  // One trigger per time inside: staying inside does not plan every frame.
  for (int frame = 0; frame < 5; ++frame) ASSERT_TRUE(tracker.update(dt, target, pose).isOk());
  EXPECT_EQ(tracker.stats().insideTriggers, 1u);
}

// A box closes around the camera and the target alike: every ray from the camera to the
// target sphere stays inside it and reads Visible, so only the inside probe tells the
// tracker that its camera is inside geometry; it plans at once all the same.
TEST(TrackerRuns, ACameraInTheMeshTheTargetStandsInTriggersAnImmediatePlan) {
  TriggerOnlyRun run(PlannerConfig{}.schedule.occludedRays);
  ASSERT_TRUE(run.tracker);
  Tracker& tracker = *run.tracker;
  const Vec3 centre = run.target.position + run.config.target.offsetM;
  const uint64_t plansBefore = tracker.stats().plans;
  EXPECT_EQ(tracker.stats().insideTriggers, 0u);

  const Vec3 low = run.pose.position.cwiseMin(centre) - Vec3::Constant(1.0);
  const Vec3 high = run.pose.position.cwiseMax(centre) + Vec3::Constant(1.0);
  run.world.addBox(low, high, true);
  run.world.commit();
  ASSERT_EQ(probeVisibility(*run.world.scene().snapshot()->rays, run.pose.position, centre,
                            run.config.target.radiusM),
            1.0)
      << "the sight rays must not see the box";
  ASSERT_TRUE(tracker.update(TriggerOnlyRun::kDt, run.target, run.pose).isOk());
  EXPECT_EQ(tracker.stats().insideTriggers, 1u);
  ASSERT_TRUE(tracker.update(TriggerOnlyRun::kDt, run.target, run.pose).isOk());
  EXPECT_EQ(tracker.stats().plans, plansBefore + 1);
}

// A wall slides into the line of sight: the tracker sees its own rays to the target
// blocked and plans as soon as schedule.min_interval_s allows, not at the next regular
// re-plan (pushed far away here); with the trigger off, nothing plans.
uint64_t plansAfterAWallCutsTheView(int replanOccludedRays, uint64_t& triggers) {
  TriggerOnlyRun run(replanOccludedRays);
  if (!run.tracker) return 0;
  const uint64_t plansBefore = run.tracker->stats().plans;
  EXPECT_EQ(run.tracker->stats().occlusionTriggers, 0u);

  // A 2 m box half way between the camera and the sphere centre, across the sight line.
  const Vec3 centre = run.target.position + run.config.target.offsetM;
  const Vec3 middle = 0.5 * (run.pose.position + centre);
  run.world.addBox(middle - Vec3::Constant(1.0), middle + Vec3::Constant(1.0), true);
  run.world.commit();
  run.frames(12);
  triggers = run.tracker->stats().occlusionTriggers;
  return run.tracker->stats().plans - plansBefore;
}

TEST(TrackerRuns, AnOcclusionOnsetTriggersAPlan) {
  uint64_t triggers = 0;
  EXPECT_GE(plansAfterAWallCutsTheView(2, triggers), 1u);
  // One request per onset: a view that stays blocked does not plan every frame.
  EXPECT_EQ(triggers, 1u);
  EXPECT_EQ(plansAfterAWallCutsTheView(0, triggers), 0u);
  EXPECT_EQ(triggers, 0u);
}

// A box committed across the line of sight, close to the camera: in the very frame it
// appears the view guard shows the camera where the whole target sphere is in view (the
// played curve, which the trigger re-plans from, is still behind the box); without the
// guard the camera stays behind the box until a plan takes it round.
double visibilityAfterABoxCutsTheView(double viewGuardReleaseS, uint64_t& moves) {
  TriggerOnlyRun run(PlannerConfig{}.schedule.occludedRays, viewGuardReleaseS);
  if (!run.tracker) return -1;
  const Vec3 centre = run.target.position + run.config.target.offsetM;
  const Vec3 nearCamera = run.pose.position + 0.3 * (centre - run.pose.position);
  run.world.addBox(nearCamera - Vec3::Constant(0.3), nearCamera + Vec3::Constant(0.3), true);
  run.world.commit();
  run.frames(1);
  moves = run.tracker->stats().viewGuardMoves;
  return probeVisibility(*run.world.scene().snapshot()->rays, run.pose.position, centre,
                         run.config.target.radiusM);
}

TEST(TrackerRuns, TheViewGuardClearsTheViewInTheFrameABoxAppears) {
  uint64_t moves = 0;
  EXPECT_EQ(visibilityAfterABoxCutsTheView(PlannerConfig{}.viewGuard.releaseS, moves), 1.0);
  EXPECT_EQ(moves, 1u);
  EXPECT_LT(visibilityAfterABoxCutsTheView(0.0, moves), 0.9);
  EXPECT_EQ(moves, 0u);
}

// The trigger is for what the played plan never saw. A box is committed beside the line
// of sight, a plan is made that traces it (a behaviour change asks for one), and then the
// target steps sideways so that the box blocks the view: the plan knew of the box, so no
// trigger, also when the host commits again without edits; only an edit committed after
// that plan (a box added far away) makes the scene one the plan did not trace.
enum class AfterThePlan { Nothing, CommitWithoutEdits, CommitAnEdit };

uint64_t triggersWhenTheTargetStepsBehindAKnownBox(AfterThePlan after) {
  TriggerOnlyRun run(PlannerConfig{}.schedule.occludedRays);
  if (!run.tracker) return 0;
  const Vec3 step(3, 0, 0);
  const Vec3 hiddenCentre = run.target.position + step + run.config.target.offsetM;
  const Vec3 middle = 0.5 * (run.pose.position + hiddenCentre);
  run.world.addBox(middle - Vec3::Constant(0.5), middle + Vec3::Constant(0.5), true);
  run.world.commit();
  run.target.behavior = 1;
  const uint64_t plansBefore = run.tracker->stats().plans;
  run.frames(2);
  EXPECT_EQ(run.tracker->stats().plans, plansBefore + 1) << "the behaviour change plans";
  EXPECT_EQ(run.tracker->stats().occlusionTriggers, 0u) << "the box is beside the view";
  if (after == AfterThePlan::CommitAnEdit) run.world.addBox(Vec3(30, 0, 30), Vec3(31, 1, 31), true);
  if (after != AfterThePlan::Nothing) run.world.commit();
  run.target.position += step;
  for (int frame = 0; frame < 3; ++frame) {
    if (after == AfterThePlan::CommitWithoutEdits) run.world.commit();  // every frame
    run.frames(1);
  }
  return run.tracker->stats().occlusionTriggers;
}

TEST(TrackerRuns, AnOcclusionThePlanTracedDoesNotTrigger) {
  EXPECT_EQ(triggersWhenTheTargetStepsBehindAKnownBox(AfterThePlan::Nothing), 0u);
  EXPECT_EQ(triggersWhenTheTargetStepsBehindAKnownBox(AfterThePlan::CommitWithoutEdits), 0u);
  EXPECT_EQ(triggersWhenTheTargetStepsBehindAKnownBox(AfterThePlan::CommitAnEdit), 1u);
}

// An evaluator like the CPU one that does not trace motion slices, as a third-party
// TrackEvaluator need not.
class FrozenOnlyEvaluator final : public TrackEvaluator {
 public:
  const char* name() const override { return "frozen-only"; }
  Result<EvaluationResult> evaluate(const RaySnapshot& scene,
                                    const EvaluationRequest& request) override {
    if (!request.motionSlices.empty()) return invalidArgument("motionSlices: not traced here");
    return cpu_.evaluate(scene, request);
  }

 private:
  CpuTrackEvaluator cpu_;
};

// The slices a run's plans were given: a box with a velocity makes every commit carry
// kMotionSlices of them to the plans, unless the config turns prediction off or the
// evaluator cannot trace them (it then gets none rather than an error).
std::vector<size_t> slicesGivenToPlans(bool predict, std::shared_ptr<TrackEvaluator> inner) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  const InstanceId box = world.addBox(Vec3(6, 0, -4), Vec3(7, 1, -3), true);
  EXPECT_TRUE(world.scene().setVelocity(box, Vec3(0, 0, 2), Vec3(0, 1, 0)).isOk());
  world.commit();
  PlannerConfig config = fastTestConfig();
  config.prediction.instanceMotion = predict;
  auto recorder = std::make_shared<RecordingTrackEvaluator>(std::move(inner));
  const ScriptedTarget walk({Vec3(0, 0, 0), Vec3(0, 0, -2)}, 1.5);
  runTracker(world.scene(), config, walk, 1.0 / 60.0, false, recorder);
  std::vector<size_t> slices;
  for (const RecordedPlan& plan : recorder->plans())
    slices.push_back(plan.request.motionSlices.size());
  return slices;
}

TEST(TrackerRuns, PlansTraceMovingInstancesOnlyWhereTheyCan) {
  const auto predicted = slicesGivenToPlans(true, std::make_shared<CpuTrackEvaluator>());
  ASSERT_GE(predicted.size(), 3u);
  for (size_t n : predicted) EXPECT_EQ(n, static_cast<size_t>(kMotionSlices));
  for (size_t n : slicesGivenToPlans(false, std::make_shared<CpuTrackEvaluator>()))
    EXPECT_EQ(n, 0u);
  const auto frozen = slicesGivenToPlans(true, std::make_shared<FrozenOnlyEvaluator>());
  ASSERT_EQ(frozen.size(), predicted.size()) << "a plan failed";
  for (size_t n : frozen) EXPECT_EQ(n, 0u);
}

TEST(TrackerRuns, SyncModeIsBitIdenticalAcrossRuns) {
  BoxWorld first;
  buildPillars(first);
  BoxWorld second;
  buildPillars(second);
  const auto a = runTracker(first, fastTestConfig(), kZigZag);
  const auto b = runTracker(second, fastTestConfig(), kZigZag);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(0,
              std::memcmp(a[i].pose.position.data(), b[i].pose.position.data(), 3 * sizeof(double)))
        << "frame " << i;
    ASSERT_EQ(0, std::memcmp(a[i].pose.orientation.coeffs().data(),
                             b[i].pose.orientation.coeffs().data(), 4 * sizeof(double)))
        << "frame " << i;
  }
}

// Async: plans run on the worker while frames go on in real time; they are played, and
// switching to them stays continuous (a plan too late to start is dropped, not played).
TEST(TrackerRuns, AsyncPlansArePlayedWithoutBlockingTheFrames) {
  BoxWorld world;
  buildPillars(world);
  PlannerConfig config = fastTestConfig();
  config.threads.async = true;
  config.playback.switchSmoothingS = 0.0;
  const ScriptedTarget shortWalk({Vec3(0, 0, 0), Vec3(0, 0, -6)}, 1.8);
  const auto frames = runTracker(world, config, shortWalk, 1.0 / 60.0, /*realTime=*/true);
  const TrackerStats& last = frames.back().stats;
  EXPECT_GE(last.plans, 4u);
  for (const FrameRecord& f : frames) ASSERT_TRUE(f.pose.position.allFinite());
  // Dropped plans are never played, so fewer switches than plans are expected.
  expectContinuousAcrossReplans(frames, 0.0, 0.0, /*minSwitches=*/3);
}

}  // namespace
}  // namespace cinetrack::test
