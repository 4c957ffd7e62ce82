/* SPDX-License-Identifier: MIT */
#pragma once
// cinetrack behind the runner's CameraSystem interface, driven through the C ABI exactly
// as a host drives it: one ct_tracker on the run's ct_scene, ct_tracker_reset at the
// start, ct_tracker_update every frame, ct_tracker_get_stats for the planner's figures.

#include <string>

#include "samples/evaluation/CameraSystem.h"

namespace ctsamples {

class CinetrackCamera : public CameraSystem {
 public:
  // config: the JSON object handed to ct_tracker_create (docs/CONFIG.md).
  static Result<std::unique_ptr<CameraSystem>> create(ct_scene scene,
                                                      const nlohmann::ordered_json& config);
  ~CinetrackCamera() override;
  CinetrackCamera(const CinetrackCamera&) = delete;
  CinetrackCamera& operator=(const CinetrackCamera&) = delete;

  std::string name() const override { return "cinetrack"; }
  nlohmann::ordered_json config() const override { return config_; }
  Status reset(const FrameInput& start, const std::optional<Eigen::Vector3d>& cameraStart) override;
  Result<CameraPose> update(const FrameInput& frame) override;
  std::optional<PlannerStats> plannerStats() const override { return stats_; }
  std::optional<PlannerDebug> plannerDebug() const override;

 private:
  CinetrackCamera(ct_tracker tracker, nlohmann::ordered_json config)
      : tracker_(tracker), config_(std::move(config)) {}
  Status readStats();

  ct_tracker tracker_;
  nlohmann::ordered_json config_;
  PlannerStats stats_;
};

}  // namespace ctsamples
