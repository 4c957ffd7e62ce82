/* SPDX-License-Identifier: MIT */
#pragma once
// The camera tracker: what a host calls every frame. An update is a short sequence of
// stages, each in its own file: cut detection (CutDetection.h), the plan runner
// (PlanRunner.h), the played curve (PlayedCurve.h), the editor's cut (EditorCut.h), the
// re-plan schedule (ReplanSchedule.h), the sight probe (SightProbe.h), the view guard on
// the shown pose (ViewGuard.h) and the aim (Aim.h). The tracker owns the clock, the adaptive scales
// between plans and the statistics, and hands each stage's decision to the next as a
// value (docs/DESIGN.md#scheduling).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "sdk/adaptive/AdaptiveScale.h"
#include "sdk/config/PlannerConfig.h"
#include "sdk/core/Status.h"
#include "sdk/planner/Planner.h"
#include "sdk/prediction/ConstantVelocityPredictor.h"
#include "sdk/prediction/HostPathPredictor.h"
#include "sdk/prediction/Predictor.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracker/Aim.h"
#include "sdk/tracker/CutDetection.h"
#include "sdk/tracker/EditorCut.h"
#include "sdk/tracker/Framing.h"
#include "sdk/tracker/OrbitInput.h"
#include "sdk/tracker/PlanRunner.h"
#include "sdk/tracker/PlayedCurve.h"
#include "sdk/tracker/ReplanSchedule.h"
#include "sdk/tracker/SightProbe.h"
#include "sdk/tracker/TargetState.h"
#include "sdk/tracker/ViewGuard.h"
#include "sdk/viewpoints/GoalSelector.h"

namespace cinetrack {

struct CameraPose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();  // looks along local -Z, +Y up, zero roll
  Vec3 lookAt = Vec3::Zero();           // the point looked at (smoothed sphere centre)
  double visibility = 1.0;              // the planner's expectation, 0..1
  // Why this frame starts a new shot, None when it continues the last one: the tracker cut
  // on its own during this update (a host's reset is not reported, the host knows).
  CutReason cut = CutReason::None;
};

struct TrackerStats {
  uint64_t plans = 0;         // plans that were played
  uint64_t droppedPlans = 0;  // finished after their start time, or outdated by a reset
  uint64_t failedPlans = 0;
  // Switches made at once because every fade would have left the free space checked.
  uint64_t unsmoothedSwitches = 0;
  // Plans launched at once because the camera was found inside geometry.
  uint64_t insideTriggers = 0;
  // Plans asked for at once because the view of the target began to be blocked
  // (schedule.occluded_rays).
  uint64_t occlusionTriggers = 0;
  // Frames in which the view guard (view_guard.release_s) found the view from where it
  // showed the camera blocked and moved it to another spot.
  uint64_t viewGuardMoves = 0;
  // Of those moves, and of the frames on the way to a spot, the ones in which the guard
  // put the camera at its spot at once (the damped way would have crossed a surface or
  // left the camera's radius).
  uint64_t viewGuardJumps = 0;
  // ViewGuard::State after the last update: 0 idle, 1 on its way to a spot, 2 on its
  // way back.
  uint32_t viewGuardState = 0;
  // Jumps of the target that the host did not announce with a reset, answered with a cut
  // (schedule.teleport_distance_m).
  uint64_t teleportCuts = 0;
  // Frames whose dt was at least tracks.horizon_s, answered with a cut: no played track reaches
  // that far.
  uint64_t longFrameCuts = 0;
  // Cuts made because the camera was more than twice its reach (kLostCameraReachRatio)
  // from the target sphere's centre, one horizon or more after the last reset or cut.
  uint64_t lostCameraCuts = 0;
  // Updates that waited for the async plan in flight because the host's clock had reached
  // that plan's start time (a host running faster than the wall clock).
  uint64_t asyncWaits = 0;
  // Cuts to a viewpoint that sees the target, made because it had been out of sight for
  // cuts.unseen_s with no way back in the played plan (EditorCut.h).
  uint64_t editorCuts = 0;
  double lastPlanMs = 0;
  double expectedLatencyMs = 0;
  CostBreakdown bestCost;  // of the played track
  double meanCostOfFiveBest = 0;
  HalfAxisScales scales;                        // the scales the next plan will use
  std::array<double, 4> failRatio{0, 0, 0, 0};  // of the last plan, per half-axis
  uint64_t lastPlanRays = 0;
  double time = 0;                 // the tracker's clock, seconds since reset
  bool predictorFallback = false;  // the last plan's predictor fell back to constant velocity
  bool planInFlight = false;
  int goalViewpoint = -1;
  // The player's orbit input (OrbitInput.h) at the last update: its state (an
  // OrbitInput::State), whether the camera stopped short of the request at a surface,
  // and the angle between the shown and the played directions from the sphere's centre.
  int lookState = 0;
  bool lookBlocked = false;
  double lookOffsetDeg = 0;
};

// What a host draws to see the tracker's decisions (ct_tracker_get_debug): values and
// one shared plan, so that taking it copies no track.
struct TrackerDebug {
  // The last plan accepted since the last reset or cut (null before one): its goal
  // selection (the candidate viewpoints' positions, which one is the goal) and its
  // bestTracks.
  std::shared_ptr<const PlanResult> plan;
  Vec3 targetCentre = Vec3::Zero();  // the target sphere of the last update
  double targetRadius = 0;
  double distanceMin = 0;  // distance_range
  double distanceMax = 0;
  // The sight probe's rays of the last update, from the played camera to the sphere.
  std::array<SightRay, kTrackerSphereRays> sightRays{};
  size_t sightRayCount = 0;
  Vec3 viewGuardOffset = Vec3::Zero();  // shown camera minus played track's point
  bool viewGuardActive = false;
};

class Tracker {
 public:
  // scene must outlive the tracker (the C ABI guarantees it by reference counting).
  // pool: where async plans run (the context's, which the evaluator and the scene's
  // backend share); null: the process-wide pool of every core (sharedTbbWorkerPool).
  static Result<std::unique_ptr<Tracker>> create(const Scene& scene, const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator,
                                                 WorkerPoolPtr pool = nullptr);
  ~Tracker();

  // Starts over at the target's state: clock 0, no track, adaptive scales back to their
  // start. cameraPosition may be null: the camera then starts at the best of the
  // viewpoints around the target now. The next update plans at once.
  Status reset(const TargetState& target, const Vec3* cameraPosition);

  // Advances the clock by dt (seconds, >= 0) and returns the camera pose for the new
  // time. With async on this never waits for a plan. A target that jumped, or that left
  // the camera far behind (schedule.teleport_distance_m, CutDetection.h), is
  // answered as reset() would answer it, with the camera cut to the best viewpoint, but
  // the clock and the statistics go on.
  Status update(double dt, const TargetState& target, CameraPose& pose);

  // Applies the overrides in json onto the configuration in force (ct_tracker_set_config):
  // the whole text is validated first and nothing changes on an error. Run-time keys
  // apply from the next plan, and the per-frame stages' from the next update; a
  // creation-only key whose value differs from the one in force is InvalidState, naming
  // the key.
  Status setConfig(const char* json);

  Status setViewpoints(std::vector<Viewpoint> viewpoints);
  // The host's prediction B(t): positions at step_s, starting now.
  Status setHostPrediction(const Vec3* positions, size_t count, double stepS);
  Status setPredictor(PredictorKind kind);
  // The player's look request (ct_tracker_set_look_input), applied from the next update:
  // rates are held until the next call, deltas add up until an update spends them.
  // InvalidArgument for a value that is not finite or beyond kMaxLookInput.
  Status setLookInput(const LookInput& input);
  PredictorKind predictorKind() const { return predictorKind_; }

  const TrackerStats& stats() const { return stats_; }
  // Why the last plan failed (Ok when none did).
  const Status& lastPlanError() const { return lastError_; }
  // The played plan, or null before the first. Shared: stays valid while held.
  std::shared_ptr<const PlanResult> currentPlan() const { return curve_.current(); }
  TrackerDebug debug() const;
  const PlannerConfig& config() const { return config_; }
  // The configuration in force: the creation's, with the viewpoints and predictor set
  // since.
  PlannerConfig effectiveConfig() const;
  const std::vector<Viewpoint>& viewpoints() const { return viewpoints_; }

 private:
  Tracker(const Scene& scene, const PlannerConfig& config, std::unique_ptr<Planner> planner,
          GoalSelector resetGoalSelector, WorkerPoolPtr pool);

  // The steps of an update, in order.
  Status cutIfDiscontinuous(double dt, const TargetState& target, const SceneSnapshot& snapshot);
  void advanceClock(double dt, const TargetState& target);
  void receivePlans(const SceneSnapshot& snapshot);
  void cutIfLeftBehind(const TargetState& target, const SceneSnapshot& snapshot);
  void cutIfUnseen(const TargetState& target, const SceneSnapshot& snapshot);
  void launchPlanIfDue(const SceneSnapshotPtr& snapshot);
  void showPose(double dt, const TargetState& target, const SceneSnapshot& snapshot,
                CameraPose& pose);
  // The player's orbit offset on the played position (a step of showPose).
  Vec3 steerByPlayer(const Vec3& played, const Vec3& centre, double dt,
                     const SceneSnapshot& snapshot);

  // reset() against one snapshot.
  Status resetAgainst(const TargetState& target, const Vec3* cameraPosition,
                      const SceneSnapshot& snapshot);
  // Forgets every plan and starts again from camera, planning at once; the clock and
  // the statistics are the callers' business.
  void restartAt(const TargetState& target, const Vec3& heading, const Vec3& camera);
  // The best viewpoint around the target as it stands.
  Status bestViewpoint(const TargetState& target, const Vec3& heading,
                       const SceneSnapshot& snapshot, Vec3& camera);
  // A reset that the host did not ask for: to the best viewpoint, planning at once,
  // counted in the statistics.
  Status cutTo(const TargetState& target, CutReason reason, const SceneSnapshot& snapshot);
  // Counts a cut in the statistics and reports it on this update's pose.
  void countCut(CutReason reason);
  // The farthest the planner aims to put the camera: costs.distance_range_m's max or the farthest
  // viewpoint.
  double reach() const;
  void launchPlan(double startTime, const SceneSnapshotPtr& snapshot);
  void fillJob(PlanJob& job, double startTime, const SceneSnapshotPtr& snapshot);
  void acceptPlan(std::shared_ptr<PlanResult> plan, const SceneSnapshot& snapshot);
  void recordPlanStats(const PlanResult& plan);
  void collectAsyncResult(const SceneSnapshot& snapshot);
  // With async on, waits for the plan in flight once the clock has reached its start time
  // (or at once for an outdated plan, which the next launch waits for) and has run more
  // than kFasterThanRealTime times as fast as the wall clock since the launch (a replay, a
  // test, a headless server), so that the plan is played rather than dropped. A host at
  // real time whose plan is merely late is never stalled.
  void waitForDuePlan();
  void planFailed(const Status& status);
  // Whether the scene was committed since the played plan traced it.
  bool sceneChangedSincePlan(const SceneSnapshot& snapshot) const;
  std::shared_ptr<Predictor> predictorFor(PredictorKind kind) const;
  // The stages' settings from config_, after a change of the run-time keys.
  void applyStageSettings();
  CutSettings cutSettings() const { return CutSettings{config_.schedule.teleportDistanceM, config_.tracks.horizonS}; }
  SwitchSettings switchSettings() const {
    return SwitchSettings{config_.playback.switchSmoothingS,
                          static_cast<float>(config_.evaluation.rayEpsilonM)};
  }

  const Scene& scene_;
  PlannerConfig config_;
  GoalSelector resetGoalSelector_;
  AdaptiveScale adaptive_;
  std::vector<Viewpoint> viewpoints_;

  std::shared_ptr<ConstantVelocityPredictor> constantVelocity_;
  std::shared_ptr<HostPathPredictor> hostPath_;
  std::shared_ptr<Predictor> bullet_;
  PredictorKind predictorKind_;

  double time_ = 0;
  double previousTime_ = 0;  // the clock before this update advanced it
  double restartedAt_ = 0;   // the clock at the last reset or cut
  TargetState target_;
  bool haveTarget_ = false;
  Vec3 lastHeading_{0, 0, -1};

  // The stages.
  PlayedCurve curve_;
  ReplanSchedule schedule_;
  SightProbe sightProbe_;
  // The sight probe's verdicts since the last launch or restart, read by the schedule.
  SightVerdict sightSinceLaunch_;
  LeftBehindWatch leftBehind_;
  ViewGuard viewGuard_;  // where the shown camera leaves the played curve for a clear view
  EditorCut editorCut_;
  Vec3 shownPosition_ = Vec3::Zero();  // the camera of the last pose shown
  CutReason cutThisUpdate_ = CutReason::None;
  Aim aim_;
  Framing framing_;
  OrbitInput orbit_;  // the player's look request, shown before any plan follows it
  // The last plan accepted, for debug drawing; a plan waiting for its start is in it too.
  std::shared_ptr<const PlanResult> lastAccepted_;

  // The planner has yet to take the run-time keys set since the last launch.
  bool plannerConfigPending_ = false;
  Status lastError_;               // of the last failed plan, for stats and logs
  uint64_t generation_ = 0;        // bumped by every restart: results of older plans are dropped
  double inFlightStart_ = 1e300;   // the start time of the async plan in flight
  double inFlightLaunchTime_ = 0;  // the clock when it was launched
  std::chrono::steady_clock::time_point inFlightLaunchWall_;  // and the wall clock
  double expectedLatencyS_ = 0.0;
  double lastDt_ = 1.0 / 60.0;
  TrackerStats stats_;
  PlanRunner runner_;  // last: its worker stops before the state its jobs read goes
};

}  // namespace cinetrack
