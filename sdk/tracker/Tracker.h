#pragma once
// The camera tracker: what a host calls every frame. It plays the chosen track, decides
// when to re-plan (docs/DESIGN.md#scheduling), runs the plans inline or on a worker thread, keeps
// the adaptive scales between plans and turns the played position into a look-at pose.

#include <tbb/task_arena.h>

#include <atomic>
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
#include "sdk/tracker/AsyncPlanWorker.h"
#include "sdk/tracker/SwitchBlend.h"
#include "sdk/tracker/ViewGuard.h"
#include "sdk/viewpoints/GoalSelector.h"

namespace cinetrack {

struct TargetState {
  Vec3 position = Vec3::Zero();         // the target's base (feet), metres
  Vec3 velocity = Vec3::Zero();         // m/s
  Vec3 desiredVelocity = Vec3::Zero();  // the player's input, m/s
  double yawRate = 0;                   // rad/s about +Y, positive turns left
  int32_t behavior = 0;                 // host-defined; a change triggers a plan
};

struct CameraPose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();  // looks along local -Z, +Y up, zero roll
  Vec3 lookAt = Vec3::Zero();           // the point looked at (smoothed sphere centre)
  double visibility = 1.0;              // the planner's expectation, 0..1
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
  // (replan_occluded_rays).
  uint64_t occlusionTriggers = 0;
  // Frames in which the view guard (view_guard_release_s) found the view from where it
  // showed the camera blocked and moved it to another spot.
  uint64_t viewGuardMoves = 0;
  // Jumps of the target that the host did not announce with a reset, answered with a cut
  // (teleport_distance_m).
  uint64_t teleportCuts = 0;
  // Frames whose dt was at least horizon_s, answered with a cut: no played track reaches
  // that far.
  uint64_t longFrameCuts = 0;
  // Cuts made because the camera was more than twice its reach (kLostCameraReachRatio)
  // from the target sphere's centre, one horizon or more after the last reset or cut.
  uint64_t lostCameraCuts = 0;
  // Updates that waited for the async plan in flight because the host's clock had reached
  // that plan's start time (a host running faster than the wall clock).
  uint64_t asyncWaits = 0;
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
};

class Tracker {
 public:
  // scene must outlive the tracker (the C ABI guarantees it by reference counting).
  // workerThreads: threads a plan may use (0 = every core).
  static Result<std::unique_ptr<Tracker>> create(const Scene& scene, const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator,
                                                 uint32_t workerThreads = 0);
  ~Tracker();

  // Starts over at the target's state: clock 0, no track, adaptive scales back to their
  // start. cameraPosition may be null: the camera then starts at the best of the
  // viewpoints around the target now. The next update plans at once.
  Status reset(const TargetState& target, const Vec3* cameraPosition);

  // Advances the clock by dt (seconds, >= 0) and returns the camera pose for the new
  // time. With async on this never waits for a plan. A target that jumped, or that left
  // the camera far behind (teleport_distance_m: targetJumped, cameraLeftBehind), is
  // answered as reset() would answer it, with the camera cut to the best viewpoint, but
  // the clock and the statistics go on.
  Status update(double dt, const TargetState& target, CameraPose& pose);

  Status setViewpoints(std::vector<Viewpoint> viewpoints);
  // The host's prediction B(t): positions at step_s, starting now.
  Status setHostPrediction(const Vec3* positions, size_t count, double stepS);
  Status setPredictor(PredictorKind kind);
  PredictorKind predictorKind() const { return predictorKind_; }

  TrackerStats stats() const;
  // Why the last plan failed (Ok when none did).
  const Status& lastPlanError() const { return lastError_; }
  // The played plan, or null before the first. Shared: stays valid while held.
  std::shared_ptr<const PlanResult> currentPlan() const { return current_; }
  const PlannerConfig& config() const { return config_; }
  // The configuration in force: the creation's, with the viewpoints and predictor set
  // since.
  PlannerConfig effectiveConfig() const;
  const std::vector<Viewpoint>& viewpoints() const { return viewpoints_; }

 private:
  Tracker(const Scene& scene, const PlannerConfig& config, std::unique_ptr<Planner> planner,
          GoalSelector resetGoalSelector, uint32_t workerThreads);

  struct PlanJob;
  // Forgets every plan and starts again from camera, planning at once; the clock and
  // the statistics are the callers' business.
  void restartAt(const TargetState& target, const Vec3& heading, const Vec3& camera);
  // The best viewpoint around the target as it stands, against the last committed scene.
  Status bestViewpoint(const TargetState& target, const Vec3& heading, Vec3& camera);
  // Whether the target moved further than teleport_distance_m since the last update,
  // beyond what its reported speed covers in dt.
  bool targetJumped(double dt, const TargetState& target) const;
  // Whether the camera is further than teleport_distance_m from the target now, once it
  // has been within that distance since the last reset (so a host may start the camera
  // further out and let it fly in).
  bool cameraLeftBehind();
  // Why the tracker cut on its own, each counted apart in the statistics.
  enum class CutReason { TargetJumped, LongFrame, CameraLost };
  // A reset that the host did not ask for: to the best viewpoint, planning at once,
  // counted in the statistics.
  Status cutTo(const TargetState& target, CutReason reason);
  // Whether the shown camera is further than kLostCameraReachRatio times its reach from
  // the target sphere's centre, one horizon or more after the last reset or cut: the
  // bound every pose keeps, whatever the host feeds.
  bool cameraLost(const Vec3& shown) const;
  // The farthest the planner aims to put the camera: distance_range's max or the farthest
  // viewpoint.
  double reach() const;
  // With async on, waits for the plan in flight once the clock has reached its start time
  // (the host runs faster than the wall clock), so that it is played rather than dropped.
  void waitForDuePlan();
  // The played track's parameter at time t, held at the track's end past its horizon.
  static double trackParameter(const PlanResult& plan, double t);
  Result<PlanResult> runJob(const PlanJob& job);
  void launchPlan(double startTime);
  void acceptPlan(std::shared_ptr<PlanResult> plan);
  void collectAsyncResult();
  bool replanDue(double startTime) const;
  Vec3 cameraPositionAt(double t) const;
  Vec3 cameraVelocityAt(double t) const;
  Vec3 cameraAccelerationAt(double t) const;
  // Makes plan the played one from its start time on, fading in from the curve played
  // until then (switch_smoothing_s).
  void makeCurrent(std::shared_ptr<const PlanResult> plan);
  // Looks from the camera at the target sphere with kTrackerSphereRays rays, and casts the
  // inside probe (sdk/ray/InsideProbe.h). When the probe reads Collided or most sphere
  // rays leave through a back face, the camera is inside a closed mesh (a wall moved onto
  // it, a thin wall crossed between the planner's samples, a mesh the target stands in
  // too) and the next update plans at once.
  // When replan_occluded_rays of them start to hit front faces and the scene has been
  // committed since the played plan traced it, something has come into the view that the
  // plan never saw (a moving object), and the next update plans as soon as
  // replan_min_interval_s allows.
  void checkSphereRays(const SceneSnapshot& snapshot, const Vec3& camera, const Vec3& sphereCentre);
  // Whether the scene was committed since the played plan traced it.
  bool sceneChangedSincePlan(const SceneSnapshot& snapshot) const;
  std::shared_ptr<Predictor> predictorFor(PredictorKind kind) const;

  const Scene& scene_;
  PlannerConfig config_;
  std::unique_ptr<Planner> planner_;
  GoalSelector resetGoalSelector_;
  AdaptiveScale adaptive_;
  std::vector<Viewpoint> viewpoints_;

  std::shared_ptr<ConstantVelocityPredictor> constantVelocity_;
  std::shared_ptr<HostPathPredictor> hostPath_;
  std::shared_ptr<Predictor> bullet_;
  PredictorKind predictorKind_;

  double time_ = 0;
  TargetState target_;
  bool haveTarget_ = false;
  Vec3 initialCamera_ = Vec3::Zero();
  bool needsPlan_ = true;           // after reset: plan at once, no rate limit
  bool replanRequested_ = false;    // a dropped or failed plan, or an occlusion, asks for another
  bool cameraInside_ = false;       // found inside geometry: plan at once, no rate limit
  bool insideTriggerArmed_ = true;  // one immediate plan per time the camera gets inside
  bool occlusionTriggerArmed_ = true;  // one plan request per onset of an occlusion
  bool cameraDistanceArmed_ = false;   // the camera came within teleport_distance_m
  int32_t behaviorAtLastLaunch_ = 0;
  double lastLaunchStart_ = -1e300;
  double inFlightStart_ = 1e300;   // the start time of the async plan in flight
  double previousTime_ = 0;        // the clock before this update advanced it
  double restartedAt_ = 0;         // the clock at the last reset or cut

  std::shared_ptr<const PlanResult> current_;
  std::shared_ptr<const PlanResult> next_;  // accepted, starts later (async)
  SwitchBlend blend_;  // the offset fading from the previous curve into current_
  ViewGuard viewGuard_;  // where the shown camera leaves the played curve for a clear view
  Vec3 lookAt_ = Vec3::Zero();
  Quat orientation_ = Quat::Identity();
  bool havePose_ = false;
  Vec3 lastHeading_{0, 0, -1};
  Status lastError_;  // of the last failed plan, for stats and logs

  uint64_t generation_ = 0;  // bumped by reset: results of older plans are dropped
  double expectedLatencyS_ = 0.0;
  double lastDt_ = 1.0 / 60.0;
  TrackerStats stats_;
  std::unique_ptr<tbb::task_arena> arena_;   // plans run inside it when threads are limited
  std::unique_ptr<PlanJob> asyncJob_;        // the job slot the worker runs (async only)
  std::unique_ptr<AsyncPlanWorker> worker_;  // last: stopped before the slot goes
};

}  // namespace cinetrack
