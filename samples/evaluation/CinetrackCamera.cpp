// SPDX-License-Identifier: MIT
#include "samples/evaluation/CinetrackCamera.h"

#include <cstring>

namespace ctsamples {
namespace {

Status callFailed(const char* call) {
  return Status::failure(std::string(call) + ": " + ct_last_error_message());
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
  return result;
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
  stats_.planInFlight = stats.plan_in_flight != 0;
  stats_.expectedLatencyMs = stats.expected_latency_ms;
  return {};
}

}  // namespace ctsamples
