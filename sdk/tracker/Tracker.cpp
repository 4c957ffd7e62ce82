// SPDX-License-Identifier: MIT
#include "sdk/tracker/Tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "sdk/config/ConfigKeys.h"
#include "sdk/prediction/BulletPredictor.h"
#include "sdk/prediction/PathHeading.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "sdk/tracker/StageSettings.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

namespace {

// A host whose clock runs more than this many times as fast as the wall clock is not a
// real-time one: its due async plans are waited for (waitForDuePlan).
constexpr double kFasterThanRealTime = 2.0;

Status checkVector(const Vec3& v, const char* name, const char* unit) {
  if (!v.allFinite()) return invalidArgument(std::string(name) + ": NaN or infinite");
  if (!withinWorldBounds(v))
    return invalidArgument(std::string(name) + ": beyond the bound of 1e7 " + unit);
  return Status::ok();
}

Status checkTarget(const TargetState& t) {
  if (Status s = checkVector(t.position, "target_state.position", "m"); !s) return s;
  if (Status s = checkVector(t.velocity, "target_state.velocity", "m/s"); !s) return s;
  if (Status s = checkVector(t.desiredVelocity, "target_state.desired_velocity", "m/s"); !s)
    return s;
  if (!(std::abs(t.yawRate) <= kMaxYawRate))
    return invalidArgument(
        "target_state.yaw_rate: must be finite and at most 100 rad/s in magnitude");
  return Status::ok();
}

// The heading a target shows now: where it moves, else where the player pushes it.
Vec3 currentHeading(const TargetState& t, const Vec3& previous) {
  if (auto d = horizontalDirection(t.velocity, 1e-3)) return *d;
  if (auto d = horizontalDirection(t.desiredVelocity, 1e-3)) return *d;
  return previous;
}

// Beyond this many times costs.distance_range_m's max from the target, a camera is lost rather
// than lagging: in normal tracking it stays within about 1.1 times (the soak's farthest,
// docs/RELIABILITY.md), so plans there keep their continuity.
constexpr double kLostCameraDistanceRatio = 1.5;

// Where no viewpoint qualifies at a reset or a cut (a corridor narrower, or a wall nearer,
// than the viewpoints' distances), each viewpoint is tried again closer to the target
// along its own line, as a spring arm pulls in, in this many equal steps down to
// costs.distance_range_m's min: the first viewpoint in priority order that qualifies at
// some step wins, at the first step it qualifies. A camera started at the least blocked
// viewpoint as it is stands behind the wall it failed on, and sees nothing until a plan
// brings it through.
constexpr int kPullInSteps = 8;

std::vector<Viewpoint> pulledInViewpoints(const std::vector<Viewpoint>& viewpoints,
                                          double minDistance) {
  std::vector<Viewpoint> closer;
  closer.reserve(viewpoints.size() * kPullInSteps);
  for (const Viewpoint& v : viewpoints) {
    if (v.distance <= minDistance) continue;
    for (int step = 1; step <= kPullInSteps; ++step) {
      Viewpoint pulled = v;
      pulled.distance = v.distance - (v.distance - minDistance) * step / kPullInSteps;
      closer.push_back(pulled);
    }
  }
  return closer;
}

// How fast the latency estimate follows: up at once, down slowly, so that a plan is
// rarely launched too late to be used.
double nextLatencyEstimate(double estimate, double measured) {
  return std::max(measured, 0.8 * estimate + 0.2 * measured);
}

}  // namespace

Result<std::unique_ptr<Tracker>> Tracker::create(const Scene& scene, const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator,
                                                 WorkerPoolPtr pool) {
  auto planner = Planner::create(config, std::move(evaluator));
  if (!planner) return planner.status();
  auto selector = GoalSelector::fromConfig(config);
  if (!selector) return selector.status();
  return std::unique_ptr<Tracker>(new Tracker(scene, config, std::move(planner).value(),
                                              std::move(selector).value(),
                                              pool ? std::move(pool) : sharedTbbWorkerPool()));
}

std::shared_ptr<Predictor> Tracker::predictorFor(PredictorKind kind) const {
  switch (kind) {
    case PredictorKind::Bullet:
      return bullet_;
    case PredictorKind::Host:
      return hostPath_;
    case PredictorKind::ConstantVelocity:
      return constantVelocity_;
  }
  return constantVelocity_;
}

Status Tracker::setPredictor(PredictorKind kind) {
  predictorKind_ = kind;
  return Status::ok();
}

Status Tracker::setHostPrediction(const Vec3* positions, size_t count, double stepS) {
  return hostPath_->setPath(positions, count, stepS, time_);
}

Status Tracker::setViewpoints(std::vector<Viewpoint> viewpoints) {
  if (viewpoints.empty()) return invalidArgument("viewpoints: count is 0");
  if (viewpoints.size() > kMaxViewpoints)
    return invalidArgument("viewpoints: count is above the maximum " +
                           std::to_string(kMaxViewpoints));
  for (size_t i = 0; i < viewpoints.size(); ++i) {
    const Viewpoint& v = viewpoints[i];
    const std::string name = "viewpoints[" + std::to_string(i) + "]";
    if (!(v.distance > 0 && v.distance <= kMaxCameraDistance))
      return invalidArgument(name + ".distance: must be in (0, 1000] metres");
    if (!std::isfinite(v.elevationDeg) || v.elevationDeg <= -90 || v.elevationDeg >= 90)
      return invalidArgument(name + ".elevation_deg: must be in (-90, 90)");
    if (!std::isfinite(v.azimuthDeg))
      return invalidArgument(name + ".azimuth_deg: NaN or infinite");
  }
  viewpoints_ = std::move(viewpoints);
  return Status::ok();
}

Tracker::Tracker(const Scene& scene, const PlannerConfig& config, std::unique_ptr<Planner> planner,
                 GoalSelector resetGoalSelector, WorkerPoolPtr pool)
    : scene_(scene),
      config_(config),
      resetGoalSelector_(std::move(resetGoalSelector)),
      adaptive_(config.adaptiveScale),
      viewpoints_(config.goal.viewpoints),
      constantVelocity_(std::make_shared<ConstantVelocityPredictor>()),
      hostPath_(std::make_shared<HostPathPredictor>()),
      bullet_(std::make_shared<BulletPredictor>()),
      predictorKind_(config.prediction.predictor),
      schedule_(replanSettingsOf(config)),
      sightProbe_(sightProbeSettingsOf(config)),
      viewGuard_(viewGuardSettingsOf(config)),
      editorCut_(editorCutSettingsOf(config)),
      aim_(config.playback.lookDampingS),
      framing_(framingSettingsOf(config)),
      orbit_(orbitSettingsOf(config)),
      runner_(std::move(planner),
              PlanRunnerSettings{config.threads.async, config.threads.planPriority, std::move(pool)}) {
  // A first guess of the plan latency, replaced by the measured one after the first plan.
  expectedLatencyS_ = 0.05;
  stats_.scales = adaptive_.scales();
  // Resets and cuts run on the host's thread, which must not wait for the plans' pool.
  resetGoalSelector_.setTraceOnCallingThread(true);
}

Tracker::~Tracker() = default;

Status Tracker::reset(const TargetState& target, const Vec3* cameraPosition) {
  const SceneSnapshotPtr snapshot = scene_.snapshot();
  return resetAgainst(target, cameraPosition, *snapshot);
}

Status Tracker::resetAgainst(const TargetState& target, const Vec3* cameraPosition,
                             const SceneSnapshot& snapshot) {
  if (Status s = checkTarget(target); !s) return s;
  if (cameraPosition && (!cameraPosition->allFinite() || !withinWorldBounds(*cameraPosition)))
    return invalidArgument("camera_position: NaN, infinite or beyond the bound of 1e7 m");

  const Vec3 heading = currentHeading(target, lastHeading_);
  Vec3 camera;
  if (cameraPosition) {
    camera = *cameraPosition;
  } else if (Status s = bestViewpoint(target, heading, snapshot, camera); !s) {
    return s;
  }

  restartAt(target, heading, camera);
  editorCut_.forgetCuts();
  inFlightLaunchTime_ -= time_;  // the clock restarts: keep a plan in flight's age on it
  time_ = 0;
  previousTime_ = 0;
  restartedAt_ = 0;
  const double latency = expectedLatencyS_;
  stats_ = TrackerStats{};
  stats_.scales = adaptive_.scales();
  expectedLatencyS_ = latency;  // the machine did not get faster
  return Status::ok();
}

Status Tracker::bestViewpoint(const TargetState& target, const Vec3& heading,
                              const SceneSnapshot& snapshot, Vec3& camera) {
  // Chosen by rays rather than placed at a fixed offset, so the camera does not start
  // inside a wall.
  GoalSelection goal;
  const TargetFrame frame(target.position + config_.target.offsetM, heading);
  if (Status s = resetGoalSelector_.select(viewpoints_, *snapshot.rays, frame, goal); !s) return s;
  camera = goal.position;
  if (goal.qualified) return Status::ok();
  const std::vector<Viewpoint> closer = pulledInViewpoints(viewpoints_, config_.costs.distanceMinM);
  if (closer.empty()) return Status::ok();
  GoalSelection pulled;
  if (Status s = resetGoalSelector_.select(closer, *snapshot.rays, frame, pulled); !s) return s;
  if (pulled.qualified) camera = pulled.position;
  return Status::ok();
}

void Tracker::restartAt(const TargetState& target, const Vec3& heading, const Vec3& camera) {
  ++generation_;
  curve_.restart(camera);
  lastAccepted_.reset();
  viewGuard_.reset();
  editorCut_.restart();
  target_ = target;
  haveTarget_ = true;
  adaptive_.reset();
  schedule_.restart(target.behavior);
  sightProbe_.restart();
  sightSinceLaunch_ = SightVerdict{};
  leftBehind_.restart();
  // A plan still in flight is an older generation's and will be dropped; the next plan
  // waits for it to finish, so it is due at once.
  inFlightStart_ = -1e300;
  restartedAt_ = time_;
  aim_.restart();
  framing_.restart();
  orbit_.restart();
  lastHeading_ = heading;
}

Status Tracker::cutTo(const TargetState& target, CutReason reason, const SceneSnapshot& snapshot) {
  // What a host's reset would have done, but the clock goes on (a host path set before
  // is timed by it) and so do the statistics (the cut is one of them).
  const Vec3 heading = currentHeading(target, lastHeading_);
  Vec3 camera;
  if (Status s = bestViewpoint(target, heading, snapshot, camera); !s) return s;
  restartAt(target, heading, camera);
  countCut(reason);
  return Status::ok();
}

void Tracker::countCut(CutReason reason) {
  cutThisUpdate_ = reason;
  switch (reason) {
    case CutReason::TargetJumped:
      ++stats_.teleportCuts;
      break;
    case CutReason::LongFrame:
      ++stats_.longFrameCuts;
      break;
    case CutReason::CameraLost:
      ++stats_.lostCameraCuts;
      break;
    case CutReason::Editor:
      ++stats_.editorCuts;
      break;
    case CutReason::None:
      break;
  }
  stats_.scales = adaptive_.scales();
}

double Tracker::reach() const {
  double farthest = config_.costs.distanceMaxM;
  for (const Viewpoint& v : viewpoints_) farthest = std::max(farthest, v.distance);
  return farthest;
}

void Tracker::fillJob(PlanJob& job, double startTime, const SceneSnapshotPtr& snapshot) {
  job.scene = snapshot;
  // Built here, on the host thread, at most once per commit: the plan may run on the
  // worker. Slices that cannot be built (no memory) leave the plan to the committed scene.
  job.plan.motionSlices.clear();
  if (runner_.tracesMotionSlices())
    if (auto slices = scene_.motionSlices(*job.scene, config_.prediction.movingMarginM))
      job.plan.motionSlices = std::move(slices).value();
  job.predictor = predictorFor(predictorKind_);
  job.prediction.t0 = time_;
  job.prediction.position = target_.position;
  job.prediction.velocity = target_.velocity;
  job.prediction.desiredVelocity = target_.desiredVelocity;
  job.prediction.yawRate = target_.yawRate;
  job.prediction.behavior = target_.behavior;
  job.prediction.dt = config_.dt();
  job.prediction.steps = config_.tracks.steps;

  PlanRequest& plan = job.plan;
  plan.startTime = startTime;
  plan.startPosition = curve_.positionAt(startTime);
  const PlanResult* played = curve_.current().get();
  // A camera left far behind (a jump under schedule.teleport_distance_m, a target faster than
  // the sampled tracks can follow) plans as if nothing played: holding on to its course
  // through the transition cost, or its velocity under c1, is what carried it further
  // away plan after plan.
  const bool lost = (plan.startPosition - (target_.position + config_.target.offsetM)).norm() >
                    kLostCameraDistanceRatio * config_.costs.distanceMaxM;
  plan.firstPlan = played == nullptr || lost;
  if (played && !lost) {
    plan.playedVelocity = curve_.velocityAt(startTime);
    plan.playedAcceleration = curve_.accelerationAt(startTime);
  }
  plan.fallbackHeading = lastHeading_;
  plan.scales = adaptive_.scales();
  plan.viewpoints = viewpoints_;
  // The player's request comes first, ahead of the configured viewpoints.
  if (auto requested = orbit_.goalViewpoint(lastHeading_))
    plan.viewpoints.insert(plan.viewpoints.begin(), *requested);
}

void Tracker::launchPlan(double startTime, const SceneSnapshotPtr& snapshot) {
  if (plannerConfigPending_) {
    runner_.applyRuntimeConfig(config_);  // no plan runs: launches wait for an idle runner
    plannerConfigPending_ = false;
  }
  fillJob(runner_.jobToFill(), startTime, snapshot);
  schedule_.launched(startTime, target_.behavior);
  sightSinceLaunch_ = SightVerdict{};
  if (runner_.async()) {
    inFlightStart_ = startTime;
    inFlightLaunchTime_ = time_;
    inFlightLaunchWall_ = std::chrono::steady_clock::now();
  }
  auto result = runner_.launch(generation_);
  if (!result) return;  // on the worker: collected by a later update
  if (!*result) return planFailed(result->status());
  acceptPlan(std::move(*result).value(), *snapshot);
}

void Tracker::planFailed(const Status& status) {
  ++stats_.failedPlans;
  schedule_.requestRetry();
  lastError_ = status;
}

void Tracker::recordPlanStats(const PlanResult& plan) {
  ++stats_.plans;
  stats_.lastPlanMs = plan.elapsedMs;
  stats_.bestCost = plan.evaluation.costs[plan.trackIndex];
  stats_.meanCostOfFiveBest = plan.meanCostOfFiveBest;
  stats_.scales = adaptive_.scales();
  stats_.lastPlanRays = plan.evaluation.rayCount;
  stats_.predictorFallback = plan.predictorFallback;
  stats_.goalViewpoint = plan.goal.index;
  const HalfAxisHistograms& h = plan.evaluation.histograms;
  for (int a = 0; a < 4; ++a) {
    double fails = 0, total = 0;
    for (int b = 0; b < h.resolution; ++b) {
      fails += h.fail[a * h.resolution + b];
      total += h.fail[a * h.resolution + b] + h.success[a * h.resolution + b];
    }
    stats_.failRatio[a] = total > 0 ? fails / total : 0.0;
  }
}

void Tracker::acceptPlan(std::shared_ptr<PlanResult> plan, const SceneSnapshot& snapshot) {
  adaptive_.update(plan->evaluation.histograms);
  recordPlanStats(*plan);
  lastAccepted_ = plan;
  if (!curve_.accept(std::move(plan), time_, *snapshot.rays, switchSettings()))
    ++stats_.unsmoothedSwitches;
}

void Tracker::collectAsyncResult(const SceneSnapshot& snapshot) {
  auto finished = runner_.poll();
  if (!finished) return;
  if (finished->tag != generation_) {
    ++stats_.droppedPlans;  // made before a reset
    return;
  }
  if (!finished->result) return planFailed(finished->result.status());
  // Made shared on the worker thread, so accepting it allocates nothing here.
  std::shared_ptr<PlanResult> plan = std::move(finished->result).value();
  expectedLatencyS_ = nextLatencyEstimate(expectedLatencyS_, plan->elapsedMs / 1000.0);
  if (plan->startTime < time_) {
    if (curve_.playing()) {
      // A start after the last frame shown is still ahead of everything played: the plan
      // continues the played curve there, and this frame shows it. A start at or before
      // that frame is too late: playing it now would jump.
      if (plan->startTime <= previousTime_) {
        ++stats_.droppedPlans;
        schedule_.requestRetry();
        return;
      }
    } else {
      // Nothing plays yet and the camera has waited at q_start: the first plan may start
      // late without a jump; only its timing against the prediction shifts by the delay.
      plan->startTime = time_;
    }
  }
  acceptPlan(std::move(plan), snapshot);
}

void Tracker::waitForDuePlan() {
  if (time_ < inFlightStart_) return;
  const double wallS =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - inFlightLaunchWall_).count();
  if (time_ - inFlightLaunchTime_ <= kFasterThanRealTime * wallS) return;
  if (runner_.waitUntilFinished()) ++stats_.asyncWaits;
}

Status Tracker::update(double dt, const TargetState& target, CameraPose& pose) {
  if (!std::isfinite(dt) || dt < 0 || dt > 60)
    return invalidArgument("dt: must be finite and in [0, 60] seconds");
  if (Status s = checkTarget(target); !s) return s;
  // Every step of this update traces this one snapshot.
  const SceneSnapshotPtr snapshot = scene_.snapshot();
  cutThisUpdate_ = CutReason::None;
  if (Status s = cutIfDiscontinuous(dt, target, *snapshot); !s) return s;
  advanceClock(dt, target);
  receivePlans(*snapshot);
  cutIfLeftBehind(target, *snapshot);
  cutIfUnseen(target, *snapshot);
  launchPlanIfDue(snapshot);
  showPose(dt, target, *snapshot, pose);
  pose.cut = cutThisUpdate_;
  stats_.time = time_;
  stats_.planInFlight = runner_.busy();
  stats_.expectedLatencyMs = expectedLatencyS_ * 1000.0;
  return Status::ok();
}

// Before anything of this frame has changed the tracker, so a cut that cannot find its
// viewpoint fails the update and leaves the tracker as it was.
Status Tracker::cutIfDiscontinuous(double dt, const TargetState& target,
                                   const SceneSnapshot& snapshot) {
  if (!haveTarget_) return resetAgainst(target, nullptr, snapshot);
  const CutReason reason = cutBeforeAdvance(dt, target_, target, cutSettings());
  if (reason == CutReason::None) return Status::ok();
  return cutTo(target, reason, snapshot);
}

void Tracker::advanceClock(double dt, const TargetState& target) {
  previousTime_ = time_;
  time_ += dt;
  if (dt > 0) lastDt_ = dt;
  target_ = target;
  lastHeading_ = currentHeading(target, lastHeading_);
}

void Tracker::receivePlans(const SceneSnapshot& snapshot) {
  if (runner_.async()) {
    waitForDuePlan();
    collectAsyncResult(snapshot);
  }
  if (!curve_.startNextIfDue(time_, *snapshot.rays, switchSettings())) ++stats_.unsmoothedSwitches;
}

// After the clock moved, so that a long frame compares the camera and the target at the
// same time. The update has changed things by now, so a cut that cannot find its
// viewpoint (the scene's rays failed) is left for the next update instead of failing it.
void Tracker::cutIfLeftBehind(const TargetState& target, const SceneSnapshot& snapshot) {
  const double distance =
      (curve_.positionAt(time_) - (target_.position + config_.target.offsetM)).norm();
  if (leftBehind_.observe(distance, cutSettings()))
    static_cast<void>(cutTo(target, CutReason::TargetJumped, snapshot));
}

// On the sight recorded from the last pose shown (showPose): a cut there restarts the
// played curve before this update plans, so the first plan starts from the new viewpoint.
void Tracker::cutIfUnseen(const TargetState& target, const SceneSnapshot& snapshot) {
  if (!editorCut_.due(*snapshot.rays, time_, curve_.current().get(), curve_.next().get())) return;
  std::vector<Viewpoint> candidates = viewpoints_;
  const std::vector<Viewpoint> closer = pulledInViewpoints(viewpoints_, config_.costs.distanceMinM);
  candidates.insert(candidates.end(), closer.begin(), closer.end());
  const Vec3 centre = target.position + config_.target.offsetM;
  Vec3 camera;
  if (!editorCut_.choose(*snapshot.rays, time_, shownPosition_, centre, lastHeading_, candidates,
                         camera))
    return;
  restartAt(target, lastHeading_, camera);
  countCut(CutReason::Editor);
}

void Tracker::launchPlanIfDue(const SceneSnapshotPtr& snapshot) {
  // A plan launched while an accepted one waits for its start would continue from the
  // waiting plan's track; the waiting plan must be played first, so the next launch waits
  // until it has started.
  if (runner_.busy() || curve_.next()) return;
  // Async plans start ahead by the expected latency, so they are ready when due.
  const double lead = runner_.async() ? std::clamp(1.5 * expectedLatencyS_ + 1.5 * lastDt_,
                                                   lastDt_, 0.5 * config_.tracks.horizonS)
                                      : 0.0;
  ScheduleInputs in;
  in.startTime = time_ + lead;
  in.now = time_;
  in.targetPosition = target_.position;
  in.targetBehavior = target_.behavior;
  in.played = curve_.current().get();
  in.sight = sightSinceLaunch_;
  if (schedule_.due(in)) launchPlan(in.startTime, snapshot);
}

void Tracker::showPose(double dt, const TargetState& target, const SceneSnapshot& snapshot,
                       CameraPose& pose) {
  pose.position = curve_.positionAt(time_);
  const Vec3 centre = target.position + config_.target.offsetM;
  aim_.follow(centre, dt);
  // The sight probe judges the played curve, which the plans continue; the guard only
  // moves what is shown. Its verdict reaches the schedule in the next update.
  const bool sceneChanged = sceneChangedSincePlan(snapshot);
  const SightVerdict sight = sightProbe_.look(*snapshot.rays, pose.position, centre, sceneChanged);
  if (sight.occlusionOnset) ++stats_.occlusionTriggers;
  if (sight.cameraInside) ++stats_.insideTriggers;
  sightSinceLaunch_.merge(sight);
  pose.position = steerByPlayer(pose.position, centre, dt, snapshot);
  const uint64_t movesBefore = viewGuard_.moves();
  const uint64_t jumpsBefore = viewGuard_.jumps();
  pose.position = viewGuard_.apply(*snapshot.rays, pose.position, centre, dt, sceneChanged);
  stats_.viewGuardMoves += viewGuard_.moves() - movesBefore;
  stats_.viewGuardJumps += viewGuard_.jumps() - jumpsBefore;
  stats_.viewGuardState = static_cast<uint32_t>(viewGuard_.state());
  // Last, on what is shown, so that no pose leaves the bound; a cut that cannot find its
  // viewpoint is left for the next update, as a left-behind one is.
  const double shownDistance = (pose.position - (target_.position + config_.target.offsetM)).norm();
  if (cameraIsLost(time_ - restartedAt_, shownDistance, reach(), cutSettings()) &&
      cutTo(target, CutReason::CameraLost, snapshot))
    pose.position = curve_.positionAt(time_);
  const Quat& lookingAt = aim_.orient(pose.position);
  pose.orientation = framing_.settings().isPlainLookAt()
                         ? lookingAt
                         : framing_.orient(pose.position, aim_.lookAt(), lookingAt);
  pose.lookAt = aim_.lookAt();
  const PlanResult* played = curve_.current().get();
  pose.visibility = played ? played->expectedVisibility(time_) : 1.0;
  shownPosition_ = pose.position;
  editorCut_.observe(*snapshot.rays, pose.position, centre, dt);
}

Vec3 Tracker::steerByPlayer(const Vec3& played, const Vec3& centre, double dt,
                            const SceneSnapshot& snapshot) {
  const Vec3 shown = orbit_.apply(*snapshot.rays, played, centre, dt);
  // The goal changed: the plans should turn towards it (or back) without waiting.
  if (orbit_.takeGoalChange()) schedule_.requestRetry();
  stats_.lookState = static_cast<int>(orbit_.state());
  stats_.lookBlocked = orbit_.blocked();
  stats_.lookOffsetDeg = orbit_.offsetDeg();
  return shown;
}

Status Tracker::setLookInput(const LookInput& input) {
  const std::pair<const char*, double> values[] = {
      {"yaw", input.yaw}, {"pitch", input.pitch}, {"zoom", input.zoom}};
  for (const auto& [name, value] : values)
    if (!(std::abs(value) <= kMaxLookInput))
      return invalidArgument(std::string("look_input.") + name +
                             ": must be finite and at most 100 in magnitude");
  orbit_.setInput(input);
  return Status::ok();
}

bool Tracker::sceneChangedSincePlan(const SceneSnapshot& snapshot) const {
  const PlanResult* played = curve_.current().get();
  return !played || snapshot.version != played->sceneVersion;
}

Status Tracker::setConfig(const char* json) {
  const PlannerConfig current = effectiveConfig();
  auto parsed = parsePlannerConfigOnto(json, current);
  if (!parsed) return parsed.status();
  if (const char* key = changedCreationKey(current, parsed.value()))
    return Status(StatusCode::InvalidState,
                  std::string("config: ") + key +
                      ": fixed when the tracker is created; create another tracker to change it");
  config_ = std::move(parsed).value();
  viewpoints_ = config_.goal.viewpoints;
  predictorKind_ = config_.prediction.predictor;
  applyStageSettings();
  plannerConfigPending_ = true;
  return Status::ok();
}

void Tracker::applyStageSettings() {
  schedule_.setSettings(replanSettingsOf(config_));
  sightProbe_.setSettings(sightProbeSettingsOf(config_));
  viewGuard_.setSettings(viewGuardSettingsOf(config_));
  aim_.setDamping(config_.playback.lookDampingS);
  framing_.setSettings(framingSettingsOf(config_));
  editorCut_.setSettings(editorCutSettingsOf(config_));
  orbit_.setSettings(orbitSettingsOf(config_));
}

TrackerDebug Tracker::debug() const {
  TrackerDebug d;
  d.plan = lastAccepted_;
  d.targetCentre = target_.position + config_.target.offsetM;
  d.targetRadius = sightProbe_.settings().targetRadius;
  d.distanceMin = config_.costs.distanceMinM;
  d.distanceMax = config_.costs.distanceMaxM;
  d.sightRays = sightProbe_.lastRays();
  d.sightRayCount = sightProbe_.lastRayCount();
  d.viewGuardOffset = viewGuard_.offset();
  d.viewGuardActive = viewGuard_.active();
  return d;
}

PlannerConfig Tracker::effectiveConfig() const {
  PlannerConfig effective = config_;
  effective.goal.viewpoints = viewpoints_;
  effective.prediction.predictor = predictorKind_;
  return effective;
}

}  // namespace cinetrack
