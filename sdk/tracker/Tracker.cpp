#include "sdk/tracker/Tracker.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <string>

#include "sdk/prediction/BulletPredictor.h"
#include "sdk/prediction/PathHeading.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/tracker/CameraOrientation.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

struct Tracker::PlanJob {
  SceneSnapshotPtr scene;
  std::shared_ptr<Predictor> predictor;
  PredictionInput prediction;  // the target as it is now (t0 = now)
  PlanRequest plan;            // everything but the predicted path
};

namespace {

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
    return invalidArgument("target_state.yaw_rate: must be finite and at most 100 rad/s in magnitude");
  return Status::ok();
}

// The heading a target shows now: where it moves, else where the player pushes it.
Vec3 currentHeading(const TargetState& t, const Vec3& previous) {
  if (auto d = horizontalDirection(t.velocity, 1e-3)) return *d;
  if (auto d = horizontalDirection(t.desiredVelocity, 1e-3)) return *d;
  return previous;
}

// Beyond this many times distance_range's max from the target, a camera is lost rather
// than lagging: in normal tracking it stays within about 1.1 times (the soak's farthest,
// docs/RELIABILITY.md), so plans there keep their continuity.
constexpr double kLostCameraDistanceRatio = 1.5;

// Past this many times its reach from the target sphere's centre, one horizon after a
// reset or cut, the camera is cut back: the bound every pose keeps whatever a host feeds.
constexpr double kLostCameraReachRatio = 2.0;

// A host whose clock runs more than this many times as fast as the wall clock is not a
// real-time one: its due async plans are waited for (waitForDuePlan).
constexpr double kFasterThanRealTime = 2.0;

// How fast the latency estimate follows: up at once, down slowly, so that a plan is
// rarely launched too late to be used.
double nextLatencyEstimate(double estimate, double measured) {
  return std::max(measured, 0.8 * estimate + 0.2 * measured);
}

}  // namespace

Result<std::unique_ptr<Tracker>> Tracker::create(const Scene& scene, const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator,
                                                 uint32_t workerThreads) {
  auto planner = Planner::create(config, std::move(evaluator));
  if (!planner) return planner.status();
  auto selector = GoalSelector::fromConfig(config);
  if (!selector) return selector.status();
  return std::unique_ptr<Tracker>(new Tracker(scene, config, std::move(planner).value(),
                                              std::move(selector).value(), workerThreads));
}

Tracker::Tracker(const Scene& scene, const PlannerConfig& config, std::unique_ptr<Planner> planner,
                 GoalSelector resetGoalSelector, uint32_t workerThreads)
    : scene_(scene),
      config_(config),
      planner_(std::move(planner)),
      resetGoalSelector_(std::move(resetGoalSelector)),
      adaptive_(config.adaptiveScale),
      viewpoints_(config.viewpoints),
      constantVelocity_(std::make_shared<ConstantVelocityPredictor>()),
      hostPath_(std::make_shared<HostPathPredictor>()),
      bullet_(std::make_shared<BulletPredictor>()),
      predictorKind_(config.predictor),
      viewGuard_(ViewGuardSettings{config.viewGuardReleaseS, config.viewGuardMinDistanceM,
                                   config.targetRadius, static_cast<float>(config.rayEpsilon)}) {
  if (workerThreads > 0)
    arena_ = std::make_unique<tbb::task_arena>(static_cast<int>(workerThreads));
  if (config_.async) {
    asyncJob_ = std::make_unique<PlanJob>();
    worker_ = std::make_unique<AsyncPlanWorker>(config_.planThreadPriority);
  }
  // A first guess of the plan latency, replaced by the measured one after the first plan.
  expectedLatencyS_ = 0.05;
  stats_.scales = adaptive_.scales();
}

Tracker::~Tracker() {
  worker_.reset();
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
  if (viewpoints.size() > 64) return invalidArgument("viewpoints: count is above the maximum 64");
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

Status Tracker::reset(const TargetState& target, const Vec3* cameraPosition) {
  if (Status s = checkTarget(target); !s) return s;
  if (cameraPosition && (!cameraPosition->allFinite() || !withinWorldBounds(*cameraPosition)))
    return invalidArgument("camera_position: NaN, infinite or beyond the bound of 1e7 m");

  const Vec3 heading = currentHeading(target, lastHeading_);
  Vec3 camera;
  if (cameraPosition) {
    camera = *cameraPosition;
  } else if (Status s = bestViewpoint(target, heading, camera); !s) {
    return s;
  }

  restartAt(target, heading, camera);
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

Status Tracker::bestViewpoint(const TargetState& target, const Vec3& heading, Vec3& camera) {
  // Chosen by rays rather than placed at a fixed offset, so the camera does not start
  // inside a wall.
  const SceneSnapshotPtr snapshot = scene_.snapshot();
  GoalSelection goal;
  const TargetFrame frame(target.position + config_.targetOffset, heading);
  if (Status s = resetGoalSelector_.select(viewpoints_, *snapshot->rays, frame, goal); !s) return s;
  camera = goal.position;
  return Status::ok();
}

void Tracker::restartAt(const TargetState& target, const Vec3& heading, const Vec3& camera) {
  ++generation_;
  current_.reset();
  next_.reset();
  blend_ = SwitchBlend{};
  viewGuard_.reset();
  target_ = target;
  haveTarget_ = true;
  initialCamera_ = camera;
  adaptive_.reset();
  needsPlan_ = true;
  replanRequested_ = false;
  cameraInside_ = false;
  insideTriggerArmed_ = true;
  occlusionTriggerArmed_ = true;
  cameraDistanceArmed_ = false;
  behaviorAtLastLaunch_ = target.behavior;
  lastLaunchStart_ = -1e300;
  // A plan still in flight is an older generation's and will be dropped; the next plan
  // waits for it to finish, so it is due at once.
  inFlightStart_ = -1e300;
  restartedAt_ = time_;
  havePose_ = false;
  lastHeading_ = heading;
}

bool Tracker::targetJumped(double dt, const TargetState& target) const {
  const double limit = config_.teleportDistanceM;
  if (limit <= 0) return false;
  // The speeds the host reports excuse the distance they cover, so a long frame of a
  // fast vehicle is not taken for a jump.
  const double covered = std::max(target_.velocity.norm(), target.velocity.norm()) * dt;
  return (target.position - target_.position).norm() > limit + covered;
}

bool Tracker::cameraLeftBehind() {
  const double limit = config_.teleportDistanceM;
  if (limit <= 0) return false;
  const double distance =
      (cameraPositionAt(time_) - (target_.position + config_.targetOffset)).norm();
  if (distance <= limit) {
    cameraDistanceArmed_ = true;
    return false;
  }
  return cameraDistanceArmed_;
}

Status Tracker::cutTo(const TargetState& target, CutReason reason) {
  // What a host's reset would have done, but the clock goes on (a host path set before
  // is timed by it) and so do the statistics (the cut is one of them).
  const Vec3 heading = currentHeading(target, lastHeading_);
  Vec3 camera;
  if (Status s = bestViewpoint(target, heading, camera); !s) return s;
  restartAt(target, heading, camera);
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
  }
  stats_.scales = adaptive_.scales();
  return Status::ok();
}

double Tracker::reach() const {
  double farthest = config_.distanceMax;
  for (const Viewpoint& v : viewpoints_) farthest = std::max(farthest, v.distance);
  return farthest;
}

bool Tracker::cameraLost(const Vec3& shown) const {
  if (time_ - restartedAt_ < config_.horizonS) return false;
  const Vec3 centre = target_.position + config_.targetOffset;
  return (shown - centre).norm() > kLostCameraReachRatio * reach();
}

double Tracker::trackParameter(const PlanResult& plan, double t) {
  return std::min((t - plan.startTime) / plan.horizon, 1.0);
}

// Past its horizon a track holds its end point: a polynomial extrapolated beyond the
// samples the planner scored would leave every checked place.
Vec3 Tracker::cameraPositionAt(double t) const {
  const PlanResult* plan = current_.get();
  if (!plan) return initialCamera_;
  return plan->track.position(trackParameter(*plan, t)) + blend_.at(t).position;
}

Vec3 Tracker::cameraVelocityAt(double t) const {
  const PlanResult* plan = current_.get();
  if (!plan) return Vec3::Zero();
  const Vec3 track = trackParameter(*plan, t) < 1.0
                         ? plan->track.velocity((t - plan->startTime) / plan->horizon)
                         : Vec3::Zero();
  return track + blend_.at(t).velocity;
}

Vec3 Tracker::cameraAccelerationAt(double t) const {
  const PlanResult* plan = current_.get();
  if (!plan) return Vec3::Zero();
  const Vec3 track = trackParameter(*plan, t) < 1.0
                         ? plan->track.acceleration((t - plan->startTime) / plan->horizon)
                         : Vec3::Zero();
  return track + blend_.at(t).acceleration;
}

namespace {

// Below this a fade is no smoother than the instant switch it replaces.
constexpr double kShortestSwitchSmoothingS = 0.1;

// Whether the camera, played as plan's track plus blend, stays in the free space the
// planner checked: no segment from a planned point to its offset point crosses a surface.
// The planner scored the track alone, so an offset that reaches through a wall would put
// the camera where no ray ever looked.
bool blendStaysClear(const PlanResult& plan, const SwitchBlend& blend, const RaySnapshot& rays,
                     float epsilon) {
  constexpr int kChecks = 8;
  std::array<RayQuery, kChecks> queries;
  std::array<RayClass, kChecks> classes;
  int count = 0;
  for (int k = 1; k <= kChecks; ++k) {
    const double t = blend.start + blend.duration * k / (kChecks + 1);
    const Vec3 planned = plan.track.position((t - plan.startTime) / plan.horizon);
    const Vec3 offset = blend.at(t).position;
    if (offset.norm() < 1e-4) continue;
    const Vec3 played = planned + offset;
    RayQuery& q = queries[count++];
    for (int i = 0; i < 3; ++i) {
      q.origin[i] = static_cast<float>(planned[i]);
      q.target[i] = static_cast<float>(played[i]);
    }
  }
  if (count == 0) return true;
  rays.classify(queries.data(), count, epsilon, classes.data());
  for (int i = 0; i < count; ++i)
    if (classes[i] != RayClass::Visible) return false;
  return true;
}

}  // namespace

void Tracker::makeCurrent(std::shared_ptr<const PlanResult> plan) {
  const double t = plan->startTime;
  SwitchBlend next;
  if (current_ && config_.switchSmoothingS > 0) {
    next.start = t;
    next.position = cameraPositionAt(t) - plan->track.position(0.0);
    next.velocity = cameraVelocityAt(t) - plan->track.velocity(0.0);
    // Analytic on both sides: WorldTrack takes the transform's piece the curve is on,
    // and at the new track's start the one its tangent leaves into.
    next.acceleration = cameraAccelerationAt(t) - plan->track.acceleration(0.0);
    // A shorter fade keeps the offset closer to the track; where even the shortest would
    // leave the checked free space, the switch is made at once.
    const SceneSnapshotPtr snapshot = scene_.snapshot();
    const float epsilon = static_cast<float>(config_.rayEpsilon);
    next.duration = std::min(config_.switchSmoothingS, plan->horizon);
    while (next.duration >= kShortestSwitchSmoothingS &&
           !blendStaysClear(*plan, next, *snapshot->rays, epsilon))
      next.duration *= 0.5;
    if (next.duration < kShortestSwitchSmoothingS) {
      next = SwitchBlend{};
      ++stats_.unsmoothedSwitches;
    }
  }
  blend_ = next;
  current_ = std::move(plan);
}

bool Tracker::replanDue(double startTime) const {
  if (needsPlan_ || cameraInside_) return true;
  if (startTime - lastLaunchStart_ < config_.replanMinIntervalS) return false;
  if (replanRequested_ || !current_) return true;
  if (startTime - lastLaunchStart_ >= config_.replanIntervalS) return true;
  if ((startTime - current_->startTime) / current_->horizon >= config_.replanProgress) return true;
  if (target_.behavior != behaviorAtLastLaunch_) return true;
  if (current_) {
    // Where the played plan expected the target to be now.
    const std::vector<Vec3>& path = current_->predictedPath;
    const double dt = current_->horizon / (path.size() - 1);
    const double x = std::clamp((time_ - current_->startTime) / dt, 0.0, double(path.size() - 1));
    const size_t i = std::min(static_cast<size_t>(x), path.size() - 2);
    const Vec3 expected = path[i] + (x - i) * (path[i + 1] - path[i]);
    if ((target_.position - expected).norm() > config_.replanDeviationM) return true;
  }
  return false;
}

Result<PlanResult> Tracker::runJob(const PlanJob& job) {
  const auto started = std::chrono::steady_clock::now();
  const double dt = config_.dt();
  const int steps = config_.steps;
  // Predict from now to the end of the plan's horizon, then read B at the plan's steps.
  PredictionInput input = job.prediction;
  const int lead = static_cast<int>(std::ceil((job.plan.startTime - input.t0) / dt - 1e-9));
  input.steps = steps + std::max(lead, 0);
  Prediction prediction;
  if (Status s = job.predictor->predictInto(input, job.scene.get(), prediction); !s) return s;

  PlanRequest request = job.plan;
  request.scene = job.scene;
  request.predictedPath.resize(steps + 1);
  for (int k = 0; k <= steps; ++k)
    request.predictedPath[k] = prediction.at(request.startTime + k * dt);

  auto result =
      arena_ ? arena_->execute([&] { return planner_->plan(request); }) : planner_->plan(request);
  if (!result) return result;
  result.value().predictorFallback = prediction.usedFallback;
  result.value().sceneVersion = job.scene->version;
  result.value().elapsedMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

void Tracker::launchPlan(double startTime) {
  // With async on, the job is written into the tracker's one job slot, reused plan after
  // plan so a launch allocates nothing once the slot's vectors have their size: the
  // worker reads the slot only while it runs the job, and a plan is launched only while
  // the worker is idle (update() checks busy()).
  PlanJob inlineJob;
  PlanJob& job = worker_ ? *asyncJob_ : inlineJob;
  job.scene = scene_.snapshot();
  // Built here, on the host thread, at most once per commit: the plan may run on the
  // worker. Slices that cannot be built (no memory) leave the plan to the committed scene.
  job.plan.motionSlices.clear();
  if (planner_->tracesMotionSlices())
    if (auto slices = scene_.motionSlices(*job.scene, config_.movingMarginM))
      job.plan.motionSlices = std::move(slices).value();
  job.predictor = predictorFor(predictorKind_);
  job.prediction.t0 = time_;
  job.prediction.position = target_.position;
  job.prediction.velocity = target_.velocity;
  job.prediction.desiredVelocity = target_.desiredVelocity;
  job.prediction.yawRate = target_.yawRate;
  job.prediction.behavior = target_.behavior;
  job.prediction.dt = config_.dt();
  job.prediction.steps = config_.steps;

  PlanRequest& plan = job.plan;
  plan.startTime = startTime;
  plan.startPosition = cameraPositionAt(startTime);
  const PlanResult* played = current_.get();
  // A camera left far behind (a jump under teleport_distance_m, a target faster than
  // the sampled tracks can follow) plans as if nothing played: holding on to its course
  // through the transition cost, or its velocity under c1, is what carried it further
  // away plan after plan.
  const bool lost = (plan.startPosition - (target_.position + config_.targetOffset)).norm() >
                    kLostCameraDistanceRatio * config_.distanceMax;
  plan.firstPlan = played == nullptr || lost;
  if (played && !lost) {
    plan.playedVelocity = cameraVelocityAt(startTime);
    plan.playedAcceleration = cameraAccelerationAt(startTime);
  }
  plan.fallbackHeading = lastHeading_;
  plan.scales = adaptive_.scales();
  plan.viewpoints = viewpoints_;

  lastLaunchStart_ = startTime;
  behaviorAtLastLaunch_ = target_.behavior;
  needsPlan_ = false;
  replanRequested_ = false;
  cameraInside_ = false;

  if (worker_) {
    inFlightStart_ = startTime;
    inFlightLaunchTime_ = time_;
    inFlightLaunchWall_ = std::chrono::steady_clock::now();
    // Capturing only `this` keeps the std::function's target in its own small buffer.
    worker_->submit(generation_, [this]() -> Result<std::shared_ptr<PlanResult>> {
      auto result = runJob(*asyncJob_);
      if (!result) return result.status();
      return std::make_shared<PlanResult>(std::move(result).value());
    });
    return;
  }
  auto result = runJob(job);
  if (!result) {
    ++stats_.failedPlans;
    replanRequested_ = true;
    lastError_ = result.status();
    return;
  }
  acceptPlan(std::make_shared<PlanResult>(std::move(result).value()));
}

void Tracker::acceptPlan(std::shared_ptr<PlanResult> shared) {
  const PlanResult& plan = *shared;
  adaptive_.update(plan.evaluation.histograms);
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
  if (shared->startTime <= time_) {
    makeCurrent(std::move(shared));
    next_.reset();
  } else {
    next_ = std::move(shared);
  }
}

void Tracker::collectAsyncResult() {
  auto finished = worker_->poll();
  if (!finished) return;
  if (finished->tag != generation_) {
    ++stats_.droppedPlans;  // made before a reset
    return;
  }
  if (!finished->result) {
    ++stats_.failedPlans;
    replanRequested_ = true;
    lastError_ = finished->result.status();
    return;
  }
  // Made shared on the worker thread, so accepting it allocates nothing here.
  std::shared_ptr<PlanResult> plan = std::move(finished->result).value();
  expectedLatencyS_ = nextLatencyEstimate(expectedLatencyS_, plan->elapsedMs / 1000.0);
  if (plan->startTime < time_) {
    if (current_ || next_) {
      // A start after the last frame shown is still ahead of everything played: the plan
      // continues the played curve there, and this frame shows it. A start at or before
      // that frame is too late: playing it now would jump.
      if (plan->startTime <= previousTime_) {
        ++stats_.droppedPlans;
        replanRequested_ = true;
        return;
      }
    } else {
      // Nothing plays yet and the camera has waited at q_start: the first plan may start
      // late without a jump; only its timing against the prediction shifts by the delay.
      plan->startTime = time_;
    }
  }
  acceptPlan(std::move(plan));
}

void Tracker::waitForDuePlan() {
  if (time_ < inFlightStart_) return;
  const double wallS = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                     inFlightLaunchWall_)
                           .count();
  if (time_ - inFlightLaunchTime_ <= kFasterThanRealTime * wallS) return;
  if (worker_->waitUntilFinished()) ++stats_.asyncWaits;
}

Status Tracker::update(double dt, const TargetState& target, CameraPose& pose) {
  if (!std::isfinite(dt) || dt < 0 || dt > 60)
    return invalidArgument("dt: must be finite and in [0, 60] seconds");
  if (Status s = checkTarget(target); !s) return s;
  if (!haveTarget_) {
    if (Status s = reset(target, nullptr); !s) return s;
  } else if (dt >= config_.horizonS) {
    // Every played track ends within the horizon: nothing continues across such a frame.
    if (Status s = cutTo(target, CutReason::LongFrame); !s) return s;
  } else if (targetJumped(dt, target)) {
    if (Status s = cutTo(target, CutReason::TargetJumped); !s) return s;
  }

  previousTime_ = time_;
  time_ += dt;
  if (dt > 0) lastDt_ = dt;
  target_ = target;
  lastHeading_ = currentHeading(target, lastHeading_);

  if (worker_) {
    waitForDuePlan();
    collectAsyncResult();
  }
  if (next_ && time_ >= next_->startTime) {
    makeCurrent(std::move(next_));
    next_.reset();
  }
  // After the clock moved, so that a long frame compares the camera and the target at
  // the same time. The update has changed things by now, so a cut that cannot find its
  // viewpoint (the scene's rays failed) is left for the next update instead of failing it.
  if (cameraLeftBehind()) static_cast<void>(cutTo(target, CutReason::TargetJumped));

  // A plan launched while an accepted one waits for its start would continue from the
  // waiting plan's track; the waiting plan must be played first, so the next launch waits
  // until it has started.
  if ((!worker_ || !worker_->busy()) && !next_) {
    // Async plans start ahead by the expected latency, so they are ready when due.
    const double lead = worker_ ? std::clamp(1.5 * expectedLatencyS_ + 1.5 * lastDt_, lastDt_,
                                             0.5 * config_.horizonS)
                                : 0.0;
    const double start = time_ + lead;
    if (replanDue(start)) launchPlan(start);
  }

  pose.position = cameraPositionAt(time_);
  const Vec3 centre = target.position + config_.targetOffset;
  if (config_.lookDampingS > 0 && havePose_) {
    const double alpha = 1.0 - std::exp(-dt / config_.lookDampingS);
    lookAt_ += alpha * (centre - lookAt_);
  } else {
    lookAt_ = centre;
  }
  // The tracker's own checks (inside geometry, the occlusion trigger) are about the
  // played curve, which the plans continue; the guard only moves what is shown. Both look
  // at the same committed scene.
  const SceneSnapshotPtr snapshot = scene_.snapshot();
  checkSphereRays(*snapshot, pose.position, centre);
  const uint64_t movesBefore = viewGuard_.moves();
  pose.position = viewGuard_.apply(*snapshot->rays, pose.position, centre, dt,
                                   sceneChangedSincePlan(*snapshot));
  stats_.viewGuardMoves += viewGuard_.moves() - movesBefore;
  // Last, on what is shown, so that no pose leaves the bound; a cut that cannot find its
  // viewpoint is left for the next update, as above.
  if (cameraLost(pose.position) && cutTo(target, CutReason::CameraLost))
    pose.position = cameraPositionAt(time_);
  orientation_ = lookAtOrientation(pose.position, lookAt_, orientation_);
  havePose_ = true;
  pose.orientation = orientation_;
  pose.lookAt = lookAt_;
  pose.visibility = current_ ? current_->expectedVisibility(time_) : 1.0;

  stats_.time = time_;
  stats_.planInFlight = worker_ && worker_->busy();
  stats_.expectedLatencyMs = expectedLatencyS_ * 1000.0;
  return Status::ok();
}

void Tracker::checkSphereRays(const SceneSnapshot& snapshot, const Vec3& camera,
                              const Vec3& sphereCentre) {
  // Six points on the target sphere; four back-face exits out of six say "inside", so
  // one ray grazing an edge, or the target itself touching a wall, does not. The inside
  // probe, cast with them, says it without the target: inside the mesh the target
  // stands in, every ray to the target reads Visible.
  static const Vec3 kDirections[kTrackerSphereRays] = {
      Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  std::array<RayQuery, kTrackerSphereRays + 1> queries;
  std::array<RayClass, kTrackerSphereRays + 1> classes;
  for (int r = 0; r < kTrackerSphereRays; ++r) {
    const Vec3 target = sphereCentre + config_.targetRadius * kDirections[r];
    for (int i = 0; i < 3; ++i) {
      queries[r].origin[i] = static_cast<float>(camera[i]);
      queries[r].target[i] = static_cast<float>(target[i]);
    }
  }
  queries[kTrackerSphereRays] = insideProbe(camera, insideProbeTopY(*snapshot.rays));
  snapshot.rays->classify(queries.data(), queries.size(), static_cast<float>(config_.rayEpsilon),
                          classes.data());
  const auto sphereEnd = classes.begin() + kTrackerSphereRays;

  // The plan scored the scene as it was committed when it started; a box flying into the
  // line of sight since then is news to it. Re-planning at the onset, not at the next 4 Hz
  // tick, lets the next plan look for a way around it up to 0.25 s sooner.
  if (config_.replanOccludedRays > 0) {
    const auto occluded = std::count(classes.begin(), sphereEnd, RayClass::Occluded);
    // Only what changed since the plan looked is news: a static wall that blocks part of
    // the view was scored by the plan, and re-planning at its edge would only trade the
    // chosen way past it for another (in the toy maze, one that cut a wall).
    const bool sceneMoved = sceneChangedSincePlan(snapshot);
    if (occluded < config_.replanOccludedRays) {
      occlusionTriggerArmed_ = true;
    } else if (occlusionTriggerArmed_ && sceneMoved) {
      replanRequested_ = true;
      occlusionTriggerArmed_ = false;
      ++stats_.occlusionTriggers;
    }
  }

  const auto collided = std::count(classes.begin(), sphereEnd, RayClass::Collided);
  if (collided < 4 && !probeSaysInside(classes[kTrackerSphereRays])) {
    insideTriggerArmed_ = true;
    return;
  }
  if (insideTriggerArmed_) {
    cameraInside_ = true;
    insideTriggerArmed_ = false;
    ++stats_.insideTriggers;
  }
}

bool Tracker::sceneChangedSincePlan(const SceneSnapshot& snapshot) const {
  return !current_ || snapshot.version != current_->sceneVersion;
}

PlannerConfig Tracker::effectiveConfig() const {
  PlannerConfig effective = config_;
  effective.viewpoints = viewpoints_;
  effective.predictor = predictorKind_;
  return effective;
}

TrackerStats Tracker::stats() const {
  return stats_;
}

}  // namespace cinetrack
