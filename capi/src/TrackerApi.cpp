// SPDX-License-Identifier: MIT
// The ct_tracker_* entry points: C structs in, cinetrack::Tracker calls, C structs out.
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "capi/src/ApiBoundary.h"
#include "capi/src/BackendFactory.h"
#include "capi/src/Handles.h"
#include "sdk/config/PlannerConfig.h"

using namespace cinetrack;
using namespace cinetrack::capi;

static_assert(sizeof(ct_target_state) == kTargetStateSizeV0_1 &&
                  offsetof(ct_camera_pose, cut) == kCameraPoseSizeV0_1 &&
                  sizeof(ct_camera_pose) == kCameraPoseSizeV0_1 + 8 &&
                  offsetof(ct_tracker_stats, teleport_cuts) == kTrackerStatsSizeV0_1 &&
                  offsetof(ct_tracker_stats, async_waits) == kTrackerStatsSizeV0_1 + 24 &&
                  offsetof(ct_tracker_stats, editor_cuts) == kTrackerStatsSizeV0_1 + 32 &&
                  offsetof(ct_tracker_stats, view_guard_moves) == kTrackerStatsSizeV0_1 + 40 &&
                  offsetof(ct_tracker_stats, look_state) == kTrackerStatsSizeV0_1 + 64 &&
                  sizeof(ct_tracker_stats) == kTrackerStatsSizeV0_1 + 80 &&
                  sizeof(ct_look_input) == kLookInputFirstSize &&
                  sizeof(ct_plan_info) == kPlanInfoSizeV0_1 &&
                  sizeof(ct_debug_draw) == kDebugDrawFirstSize,
              "an ABI struct changed size: append fields and keep the first-version sizes");

namespace {

Vec3 vec3(const double v[3]) {
  return {v[0], v[1], v[2]};
}
void store(const Vec3& v, double out[3]) {
  out[0] = v.x();
  out[1] = v.y();
  out[2] = v.z();
}

// Reads a ct_target_state of any size from struct_size's first version on.
ct_status readTarget(const ct_target_state* given, TargetState& out) {
  ct_target_state in;
  if (ct_status s = readVersioned(given, kTargetStateSizeV0_1, "target", in); s != CT_OK) return s;
  out.position = vec3(in.position);
  out.velocity = vec3(in.velocity);
  out.desiredVelocity = vec3(in.desired_velocity);
  out.yawRate = in.yaw_rate;
  out.behavior = in.behavior;
  return CT_OK;
}

int32_t cutReasonToC(CutReason reason) {
  switch (reason) {
    case CutReason::Editor:
      return CT_CUT_EDITOR;
    case CutReason::TargetJumped:
      return CT_CUT_TELEPORT;
    case CutReason::LongFrame:
      return CT_CUT_LONG_FRAME;
    case CutReason::CameraLost:
      return CT_CUT_LOST_CAMERA;
    case CutReason::None:
      break;
  }
  return CT_CUT_NONE;
}

ct_status requireTracker(ct_tracker tracker) {
  return requireNotNull(tracker, "tracker");
}

// Async waits are reported through the log at most once per this many seconds of the
// tracker's clock (and at the first wait after a reset).
constexpr double kAsyncWaitReportIntervalS = 10.0;

std::string seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g s", s);
  return text;
}

// The counters of the decisions an update reports: read before it, compared after.
struct ReportedCounts {
  uint64_t longFrameCuts = 0;
  uint64_t lostCameraCuts = 0;
  uint64_t asyncWaits = 0;
};
ReportedCounts reportedCounts(const TrackerStats& stats) {
  return {stats.longFrameCuts, stats.lostCameraCuts, stats.asyncWaits};
}

// Tells the host, through the context's log, what an update decided on its own.
void reportUpdate(ct_tracker_t& handle, double dt, const ReportedCounts& before,
                  const TrackerStats& after) {
  const ct_context_t& context = *handle.scene->context;
  const PlannerConfig& config = handle.tracker->config();
  if (after.longFrameCuts > before.longFrameCuts)
    context.log(CT_LOG_WARNING,
                "ct_tracker_update: dt of " + seconds(dt) + " is at least tracks.horizon_s (" +
                    seconds(config.tracks.horizonS) + "): cut to the best viewpoint");
  if (after.lostCameraCuts > before.lostCameraCuts)
    context.log(
        CT_LOG_WARNING,
        "ct_tracker_update: the camera was more than twice its reach from the target: cut to the "
        "best viewpoint");
  if (after.asyncWaits > before.asyncWaits) {
    const bool first = before.asyncWaits == 0 || after.time < handle.lastAsyncWaitReport;
    if (first || after.time - handle.lastAsyncWaitReport >= kAsyncWaitReportIntervalS) {
      handle.lastAsyncWaitReport = after.time;
      context.log(
          CT_LOG_WARNING,
          "ct_tracker_update: the tracker's clock reached the start of the async plan in flight, "
          "so "
          "the update waits for it (" +
              std::to_string(after.asyncWaits) +
              " waits since the last reset): the host's clock runs faster than the wall clock; "
              "\"async\": false plans inline and never waits");
    }
  }
}

ct_predictor_kind toC(PredictorKind k) {
  switch (k) {
    case PredictorKind::Bullet:
      return CT_PREDICTOR_BULLET;
    case PredictorKind::Host:
      return CT_PREDICTOR_HOST;
    case PredictorKind::ConstantVelocity:
      return CT_PREDICTOR_CONSTANT_VELOCITY;
  }
  return CT_PREDICTOR_CONSTANT_VELOCITY;
}

static_assert(kRankedTracks == CT_DEBUG_BEST_TRACKS &&
                  sizeof(ct_debug_draw::track_costs) == CT_DEBUG_BEST_TRACKS * sizeof(double),
              "the C ABI gives every ranked track");

// The parts of a debug fill whose sizes the caller's buffers must hold.
struct DebugCounts {
  uint32_t viewpoints = 0;
  uint32_t trackPoints = 0;  // every track's points together
  uint32_t sightRays = 0;
};

// One caller buffer against what it must hold: NULL skips it, unless a capacity says
// otherwise.
ct_status checkDebugBuffer(const void* buffer, uint32_t capacity, uint32_t needed, const char* name,
                           const char* capacityName) {
  if (!buffer && capacity > 0)
    return fail(CT_ERROR_INVALID_ARGUMENT,
                std::string("debug.") + name + ": NULL with " + capacityName + " > 0");
  if (buffer && capacity < needed)
    return fail(CT_ERROR_INVALID_ARGUMENT, std::string("debug.") + capacityName + ": " +
                                               std::to_string(capacity) + ", " + name + " needs " +
                                               std::to_string(needed));
  return CT_OK;
}

ct_status checkDebugBuffers(const ct_debug_draw& d, const DebugCounts& n) {
  if (ct_status s = checkDebugBuffer(d.viewpoint_positions, d.viewpoint_capacity, n.viewpoints,
                                     "viewpoint_positions", "viewpoint_capacity");
      s != CT_OK)
    return s;
  if (ct_status s = checkDebugBuffer(d.track_points, d.track_point_capacity, n.trackPoints,
                                     "track_points", "track_point_capacity");
      s != CT_OK)
    return s;
  if (ct_status s = checkDebugBuffer(d.sight_ray_points, d.sight_ray_capacity, n.sightRays,
                                     "sight_ray_points", "sight_ray_capacity");
      s != CT_OK)
    return s;
  return checkDebugBuffer(d.sight_ray_classes, d.sight_ray_capacity, n.sightRays,
                          "sight_ray_classes", "sight_ray_capacity");
}

// The counts and fixed-size fields of o from the tracker's debug values.
DebugCounts fillDebugFields(const TrackerDebug& t, ct_debug_draw& o) {
  DebugCounts n;
  o.has_plan = t.plan ? 1u : 0u;
  o.goal_viewpoint = -1;
  o.viewpoint_count = o.track_count = o.points_per_track = 0;
  for (double& cost : o.track_costs) cost = 0;
  store(Vec3::Zero(), o.goal_position);
  if (t.plan) {
    const PlanResult& plan = *t.plan;
    o.viewpoint_count = static_cast<uint32_t>(plan.goal.viewpoints.size());
    o.goal_viewpoint = plan.goal.index;
    store(plan.goal.position, o.goal_position);
    o.track_count =
        static_cast<uint32_t>(std::min<size_t>(plan.bestTracks.size(), CT_DEBUG_BEST_TRACKS));
    o.points_per_track =
        plan.bestTracks.empty() ? 0u : static_cast<uint32_t>(plan.bestTracks[0].points.size());
    for (uint32_t r = 0; r < o.track_count; ++r) o.track_costs[r] = plan.bestTracks[r].cost;
  }
  o.sight_ray_count = static_cast<uint32_t>(t.sightRayCount);
  store(t.targetCentre, o.target_centre);
  o.target_radius = t.targetRadius;
  o.distance_min = t.distanceMin;
  o.distance_max = t.distanceMax;
  store(t.viewGuardOffset, o.view_guard_offset);
  o.view_guard_active = t.viewGuardActive ? 1u : 0u;
  o.reserved = 0;
  n.viewpoints = o.viewpoint_count;
  n.trackPoints = o.track_count * o.points_per_track;
  n.sightRays = o.sight_ray_count;
  return n;
}

// Writes the buffers of d that are given; checkDebugBuffers has passed.
void writeDebugBuffers(const TrackerDebug& t, const ct_debug_draw& d) {
  if (t.plan && d.viewpoint_positions)
    for (size_t v = 0; v < t.plan->goal.viewpoints.size(); ++v)
      store(t.plan->goal.viewpoints[v].position, d.viewpoint_positions + 3 * v);
  if (t.plan && d.track_points) {
    double* out = d.track_points;
    for (uint32_t r = 0; r < d.track_count; ++r)
      for (const Vec3& p : t.plan->bestTracks[r].points) {
        store(p, out);
        out += 3;
      }
  }
  for (size_t r = 0; r < t.sightRayCount; ++r) {
    const SightRay& ray = t.sightRays[r];
    if (d.sight_ray_points) {
      store(ray.from, d.sight_ray_points + 6 * r);
      store(ray.to, d.sight_ray_points + 6 * r + 3);
    }
    if (d.sight_ray_classes) d.sight_ray_classes[r] = static_cast<uint8_t>(ray.rayClass);
  }
}

}  // namespace

extern "C" {

ct_status ct_tracker_create(ct_scene scene, const char* config_json, ct_tracker* out_tracker) {
  return guarded("ct_tracker_create", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(out_tracker, "out_tracker"); s != CT_OK) return s;
    auto config = parsePlannerConfig(config_json);
    if (!config) return fromStatus(config.status());
    const WorkerPoolPtr& pool = scene->context->workerPool;
    auto evaluator = createTrackEvaluator(scene->context->backend, pool);
    if (!evaluator) return fromStatus(evaluator.status());
    auto tracker =
        Tracker::create(*scene->scene, config.value(), std::move(evaluator).value(), pool);
    if (!tracker) return fromStatus(tracker.status());
    auto handle = std::make_unique<ct_tracker_t>();
    handle->scene = scene;
    handle->tracker = std::move(tracker).value();
    scene->retain();
    scene->context->liveTrackers.fetch_add(1);
    *out_tracker = handle.release();
    return CT_OK;
  });
}

ct_status ct_tracker_set_viewpoints(ct_tracker tracker, const double* viewpoints, uint32_t count) {
  return guarded("ct_tracker_set_viewpoints", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = requireNotNull(viewpoints, "viewpoints"); s != CT_OK) return s;
    if (ct_status s = requireCount(count, CT_MAX_VIEWPOINTS, "count"); s != CT_OK) return s;
    std::vector<Viewpoint> list(count);
    for (uint32_t i = 0; i < count; ++i)
      list[i] = Viewpoint{viewpoints[3 * i], viewpoints[3 * i + 1], viewpoints[3 * i + 2]};
    return fromStatus(tracker->tracker->setViewpoints(std::move(list)));
  });
}

ct_status ct_tracker_reset(ct_tracker tracker, const ct_target_state* target,
                           const double* camera_position) {
  return guarded("ct_tracker_reset", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    TargetState state;
    if (ct_status s = readTarget(target, state); s != CT_OK) return s;
    Vec3 camera;
    if (camera_position) camera = vec3(camera_position);
    return fromStatus(tracker->tracker->reset(state, camera_position ? &camera : nullptr));
  });
}

ct_status ct_tracker_update(ct_tracker tracker, double dt, const ct_target_state* target,
                            ct_camera_pose* out_pose) {
  return guarded("ct_tracker_update", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = checkOutput(out_pose, kCameraPoseSizeV0_1, "out_pose"); s != CT_OK) return s;
    // Every field appended after the first version is 4 bytes: a size that cuts one in two
    // is a bug.
    const uint32_t poseSize = out_pose->struct_size;
    if (poseSize < sizeof(ct_camera_pose) &&
        (poseSize - kCameraPoseSizeV0_1) % sizeof(uint32_t) != 0)
      return fail(CT_ERROR_INVALID_ARGUMENT, "out_pose.struct_size: " + std::to_string(poseSize) +
                                                 " ends inside an appended field");
    TargetState state;
    if (ct_status s = readTarget(target, state); s != CT_OK) return s;
    CameraPose pose;
    const ReportedCounts before = reportedCounts(tracker->tracker->stats());
    if (ct_status s = fromStatus(tracker->tracker->update(dt, state, pose)); s != CT_OK) return s;
    reportUpdate(*tracker, dt, before, tracker->tracker->stats());
    ct_camera_pose o;
    std::memset(&o, 0, sizeof o);
    store(pose.position, o.position);
    o.orientation[0] = pose.orientation.x();
    o.orientation[1] = pose.orientation.y();
    o.orientation[2] = pose.orientation.z();
    o.orientation[3] = pose.orientation.w();
    store(pose.lookAt, o.look_at);
    o.visibility = pose.visibility;
    o.cut = pose.cut == CutReason::None ? 0u : 1u;
    o.cut_reason = cutReasonToC(pose.cut);
    writeVersioned(o, out_pose);
    return CT_OK;
  });
}

ct_status ct_tracker_set_prediction(ct_tracker tracker, const double* positions, uint32_t count,
                                    double step_s) {
  return guarded("ct_tracker_set_prediction", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = requireNotNull(positions, "positions"); s != CT_OK) return s;
    if (ct_status s = requireCount(count, CT_MAX_PREDICTION_POINTS, "count"); s != CT_OK) return s;
    std::vector<Vec3> path(count);
    for (uint32_t i = 0; i < count; ++i) {
      path[i] = vec3(positions + 3 * i);
      if (path[i].allFinite() && !withinWorldBounds(path[i]))
        return fail(CT_ERROR_INVALID_ARGUMENT,
                    "positions: point " + std::to_string(i) + " is beyond the bound of 1e7 m");
    }
    return fromStatus(tracker->tracker->setHostPrediction(path.data(), path.size(), step_s));
  });
}

ct_status ct_tracker_set_predictor(ct_tracker tracker, ct_predictor_kind predictor) {
  return guarded("ct_tracker_set_predictor", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    switch (enumValue(predictor)) {
      case CT_PREDICTOR_BULLET:
        return fromStatus(tracker->tracker->setPredictor(PredictorKind::Bullet));
      case CT_PREDICTOR_HOST:
        return fromStatus(tracker->tracker->setPredictor(PredictorKind::Host));
      case CT_PREDICTOR_CONSTANT_VELOCITY:
        return fromStatus(tracker->tracker->setPredictor(PredictorKind::ConstantVelocity));
      default:
        break;
    }
    return fail(CT_ERROR_INVALID_ARGUMENT, "predictor: " + std::to_string(enumValue(predictor)) +
                                               " is not a ct_predictor_kind");
  });
}

ct_status ct_tracker_set_look_input(ct_tracker tracker, const ct_look_input* input) {
  return guarded("ct_tracker_set_look_input", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    ct_look_input in;
    if (ct_status s = readVersioned(input, kLookInputFirstSize, "look_input", in); s != CT_OK)
      return s;
    LookInput look;
    switch (enumValue(in.mode)) {
      case CT_LOOK_RATE:
        look.mode = LookMode::Rate;
        break;
      case CT_LOOK_DELTA:
        look.mode = LookMode::Delta;
        break;
      default:
        return fail(
            CT_ERROR_INVALID_ARGUMENT,
            "look_input.mode: " + std::to_string(enumValue(in.mode)) + " is not a ct_look_mode");
    }
    look.yaw = in.yaw;
    look.pitch = in.pitch;
    look.zoom = in.zoom;
    return fromStatus(tracker->tracker->setLookInput(look));
  });
}

ct_status ct_tracker_get_stats(ct_tracker tracker, ct_tracker_stats* out_stats) {
  return guarded("ct_tracker_get_stats", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = checkOutput(out_stats, kTrackerStatsSizeV0_1, "out_stats"); s != CT_OK)
      return s;
    // Sizes come from some version of the header, and every field appended after the first
    // version is 8 bytes: a size that cuts one in two is a bug.
    const uint32_t size = out_stats->struct_size;
    if (size > kTrackerStatsSizeV0_1 && size < sizeof(ct_tracker_stats) &&
        (size - kTrackerStatsSizeV0_1) % sizeof(uint64_t) != 0)
      return fail(CT_ERROR_INVALID_ARGUMENT, "out_stats.struct_size: " + std::to_string(size) +
                                                 " ends inside an appended field");
    const TrackerStats st = tracker->tracker->stats();
    ct_tracker_stats o;
    std::memset(&o, 0, sizeof o);
    o.backend = tracker->scene->context->backend;
    o.plans = st.plans;
    o.dropped_plans = st.droppedPlans;
    o.failed_plans = st.failedPlans;
    o.last_plan_rays = st.lastPlanRays;
    o.last_plan_ms = st.lastPlanMs;
    o.expected_latency_ms = st.expectedLatencyMs;
    o.time = st.time;
    o.best_cost = st.bestCost.total;
    o.cost_occlusion = st.bestCost.occlusion;
    o.cost_collision = st.bestCost.collision;
    o.cost_distance_range = st.bestCost.distanceRange;
    o.cost_view_angle = st.bestCost.viewAngle;
    o.cost_distance_change = st.bestCost.distanceChange;
    o.cost_transition = st.bestCost.transition;
    o.mean_cost_of_five_best = st.meanCostOfFiveBest;
    for (int a = 0; a < 4; ++a) {
      o.scales[a] = st.scales.value[a];
      o.fail_ratio[a] = st.failRatio[a];
    }
    o.goal_viewpoint = st.goalViewpoint;
    o.predictor = toC(tracker->tracker->predictorKind());
    o.plan_in_flight = st.planInFlight ? 1u : 0u;
    o.predictor_fallback = st.predictorFallback ? 1u : 0u;
    o.teleport_cuts = st.teleportCuts;
    o.long_frame_cuts = st.longFrameCuts;
    o.lost_camera_cuts = st.lostCameraCuts;
    o.async_waits = st.asyncWaits;
    o.editor_cuts = st.editorCuts;
    o.view_guard_moves = st.viewGuardMoves;
    o.view_guard_jumps = st.viewGuardJumps;
    o.view_guard_state = st.viewGuardState;
    o.look_state = static_cast<uint32_t>(st.lookState);
    o.look_blocked = st.lookBlocked ? 1u : 0u;
    o.look_offset_deg = st.lookOffsetDeg;
    writeVersioned(o, out_stats);
    return CT_OK;
  });
}

ct_status ct_tracker_get_plan(ct_tracker tracker, ct_plan_info* out_plan, double* positions_out,
                              uint32_t capacity) {
  return guarded("ct_tracker_get_plan", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = checkOutput(out_plan, kPlanInfoSizeV0_1, "out_plan"); s != CT_OK) return s;
    if (capacity > 0 && !positions_out)
      return fail(CT_ERROR_INVALID_ARGUMENT, "positions_out: NULL with capacity > 0");
    ct_plan_info o;
    std::memset(&o, 0, sizeof o);
    o.goal_viewpoint = -1;
    const auto plan = tracker->tracker->currentPlan();
    if (plan) {
      const int steps = tracker->tracker->config().tracks.steps;
      o.has_plan = 1;
      o.start_time = plan->startTime;
      o.horizon = plan->horizon;
      store(plan->goal.position, o.goal);
      o.track_index = static_cast<uint32_t>(plan->trackIndex);
      o.goal_viewpoint = plan->goal.index;
      o.point_count = static_cast<uint32_t>(steps + 1);
      o.cost = plan->evaluation.costs[plan->trackIndex].total;
      const uint32_t n = std::min<uint32_t>(capacity, o.point_count);
      for (uint32_t k = 0; k < n; ++k)
        store(plan->track.position(static_cast<double>(k) / steps), positions_out + 3 * k);
    }
    writeVersioned(o, out_plan);
    return CT_OK;
  });
}

ct_status ct_tracker_get_debug(ct_tracker tracker, ct_debug_draw* debug) {
  return guarded("ct_tracker_get_debug", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    ct_debug_draw o;
    if (ct_status s = readVersioned(debug, kDebugDrawFirstSize, "debug", o); s != CT_OK) return s;
    const TrackerDebug t = tracker->tracker->debug();
    const DebugCounts counts = fillDebugFields(t, o);
    const ct_status fits = checkDebugBuffers(o, counts);
    writeVersioned(o, debug);
    if (fits != CT_OK) return fits;
    writeDebugBuffers(t, o);
    return CT_OK;
  });
}

ct_status ct_tracker_get_config(ct_tracker tracker, char* buffer, size_t capacity, size_t* length) {
  return guarded("ct_tracker_get_config", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = requireNotNull(length, "length"); s != CT_OK) return s;
    if (capacity > 0 && !buffer)
      return fail(CT_ERROR_INVALID_ARGUMENT, "buffer: NULL with capacity > 0");
    const std::string text = plannerConfigToJson(tracker->tracker->effectiveConfig());
    const size_t needed = text.size() + 1;
    *length = needed;
    if (!buffer) return CT_OK;
    if (capacity < needed)
      return fail(CT_ERROR_INVALID_ARGUMENT, "capacity: " + std::to_string(capacity) +
                                                 " bytes, the configuration needs " +
                                                 std::to_string(needed));
    std::memcpy(buffer, text.c_str(), needed);
    return CT_OK;
  });
}

ct_status ct_tracker_set_config(ct_tracker tracker, const char* json) {
  return guarded("ct_tracker_set_config", [&]() -> ct_status {
    if (ct_status s = requireTracker(tracker); s != CT_OK) return s;
    if (ct_status s = requireNotNull(json, "json"); s != CT_OK) return s;
    return fromStatus(tracker->tracker->setConfig(json));
  });
}

void ct_tracker_destroy(ct_tracker tracker) {
  if (!tracker) return;
  ct_scene_t* scene = tracker->scene;
  delete tracker;
  scene->context->liveTrackers.fetch_sub(1);
  scene->release();
}

}  // extern "C"
