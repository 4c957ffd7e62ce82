// SPDX-License-Identifier: MIT
#include "samples/evaluation/CinetrackCamera.h"

#include <Eigen/Geometry>
#include <cstring>
#include <vector>

namespace ctsamples {
namespace {

Status callFailed(const char* call) {
  return Status::failure(std::string(call) + ": " + ct_last_error_message());
}

Eigen::Vector3d point(const double* xyz) {
  return Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
}

// The buffers of a ct_debug_draw filled by a host: the counts first, then the data.
PlannerDebug debugFrom(const ct_debug_draw& d, const std::vector<double>& viewpoints,
                       const std::vector<double>& tracks, const std::vector<double>& rays,
                       const std::vector<uint8_t>& classes) {
  PlannerDebug out;
  for (uint32_t v = 0; v < d.viewpoint_count; ++v)
    out.viewpoints.push_back(point(&viewpoints[3 * v]));
  out.goalViewpoint = d.goal_viewpoint;
  for (uint32_t t = 0; t < d.track_count; ++t) {
    std::vector<Eigen::Vector3d> polyline;
    for (uint32_t k = 0; k < d.points_per_track; ++k)
      polyline.push_back(point(&tracks[3 * (t * d.points_per_track + k)]));
    out.tracks.push_back(std::move(polyline));
  }
  out.targetCentre = point(d.target_centre);
  out.targetRadius = d.target_radius;
  out.distanceMin = d.distance_min;
  out.distanceMax = d.distance_max;
  for (uint32_t r = 0; r < d.sight_ray_count; ++r)
    out.sightRays.push_back({point(&rays[6 * r]), point(&rays[6 * r + 3]), classes[r]});
  out.viewGuardOffset = point(d.view_guard_offset);
  out.viewGuardActive = d.view_guard_active != 0;
  return out;
}

}  // namespace

Result<std::unique_ptr<CameraSystem>> CinetrackCamera::create(
    ct_scene scene, const nlohmann::ordered_json& config) {
  ct_tracker tracker = nullptr;
  const std::string text = config.dump();
  if (ct_tracker_create(scene, text.c_str(), &tracker) != CT_OK)
    return callFailed("ct_tracker_create");
  return std::unique_ptr<CameraSystem>(new CinetrackCamera(tracker, config));
}

CinetrackCamera::~CinetrackCamera() {
  ct_tracker_destroy(tracker_);
}

Status CinetrackCamera::reset(const FrameInput& start,
                              const std::optional<Eigen::Vector3d>& cameraStart) {
  if (ct_tracker_reset(tracker_, &start.target, cameraStart ? cameraStart->data() : nullptr) !=
      CT_OK)
    return callFailed("ct_tracker_reset");
  return readStats();
}

Result<CameraPose> CinetrackCamera::update(const FrameInput& frame) {
  ct_camera_pose pose;
  std::memset(&pose, 0, sizeof pose);
  pose.struct_size = sizeof pose;
  if (ct_tracker_update(tracker_, frame.dt, &frame.target, &pose) != CT_OK)
    return callFailed("ct_tracker_update");
  if (Status s = readStats(); !s) return s;
  CameraPose result;
  result.position = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  result.lookAt = Eigen::Vector3d(pose.look_at[0], pose.look_at[1], pose.look_at[2]);
  // The quaternion (x, y, z, w) turns the camera's local -Z, its viewing direction.
  const Eigen::Quaterniond orientation(pose.orientation[3], pose.orientation[0],
                                       pose.orientation[1], pose.orientation[2]);
  result.viewDirection = Eigen::Vector3d(orientation.normalized() * Eigen::Vector3d(0, 0, -1));
  return result;
}

std::optional<PlannerDebug> CinetrackCamera::plannerDebug() const {
  ct_debug_draw d;
  std::memset(&d, 0, sizeof d);
  d.struct_size = sizeof d;
  if (ct_tracker_get_debug(tracker_, &d) != CT_OK) return std::nullopt;
  std::vector<double> viewpoints(3 * d.viewpoint_count);
  std::vector<double> tracks(3 * d.track_count * d.points_per_track);
  std::vector<double> rays(6 * d.sight_ray_count);
  std::vector<uint8_t> classes(d.sight_ray_count);
  d.viewpoint_positions = viewpoints.data();
  d.viewpoint_capacity = d.viewpoint_count;
  d.track_points = tracks.data();
  d.track_point_capacity = d.track_count * d.points_per_track;
  d.sight_ray_points = rays.data();
  d.sight_ray_classes = classes.data();
  d.sight_ray_capacity = d.sight_ray_count;
  if (ct_tracker_get_debug(tracker_, &d) != CT_OK) return std::nullopt;
  return debugFrom(d, viewpoints, tracks, rays, classes);
}

Status CinetrackCamera::readStats() {
  ct_tracker_stats stats;
  std::memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  if (ct_tracker_get_stats(tracker_, &stats) != CT_OK) return callFailed("ct_tracker_get_stats");
  stats_.plans = stats.plans;
  for (int k = 0; k < 4; ++k) {
    stats_.scales[k] = stats.scales[k];
    stats_.failRatio[k] = stats.fail_ratio[k];
  }
  stats_.bestCost = stats.best_cost;
  stats_.meanCostOfFiveBest = stats.mean_cost_of_five_best;
  stats_.lastPlanMs = stats.last_plan_ms;
  stats_.droppedPlans = stats.dropped_plans;
  stats_.failedPlans = stats.failed_plans;
  stats_.asyncWaits = stats.async_waits;
  stats_.editorCuts = stats.editor_cuts;
  stats_.planInFlight = stats.plan_in_flight != 0;
  stats_.expectedLatencyMs = stats.expected_latency_ms;
  stats_.viewGuardState = stats.view_guard_state;
  stats_.viewGuardMoves = stats.view_guard_moves;
  stats_.viewGuardJumps = stats.view_guard_jumps;
  return {};
}

}  // namespace ctsamples
