// SPDX-License-Identifier: MIT
#include "samples/evaluation/SpringArmCamera.h"

#include <algorithm>

#include "samples/evaluation/ParameterReader.h"

namespace ctsamples {

Result<SpringArmParameters> SpringArmParameters::fromJson(const nlohmann::ordered_json& overrides) {
  ParameterReader reader("spring_arm", overrides);
  SpringArmParameters p;
  p.probeSize = reader.number("probe_size", p.probeSize, 0, 10);
  p.enableCameraLag = reader.boolean("enable_camera_lag", p.enableCameraLag);
  p.cameraLagSpeed = reader.number("camera_lag_speed", p.cameraLagSpeed, 0, 1000);
  p.doCollisionTest = reader.boolean("do_collision_test", p.doCollisionTest);
  if (Status s = reader.finish(); !s) return s;
  return p;
}

nlohmann::ordered_json SpringArmParameters::toJson() const {
  return {{"probe_size", probeSize},
          {"enable_camera_lag", enableCameraLag},
          {"camera_lag_speed", cameraLagSpeed},
          {"do_collision_test", doCollisionTest}};
}

void SpringArmCamera::addDerivedConfig(nlohmann::ordered_json& config) const {
  config["arm_length"] = framing_.distance;
}

Status SpringArmCamera::reset(const FrameInput& start,
                              const std::optional<Eigen::Vector3d>& cameraStart) {
  // A given start camera is honoured through the lag: the lagged pivot starts where the
  // arm would put the camera there, and catches up with the target from it.
  laggedPivot_ = start.targetCentre;
  if (cameraStart && parameters_.enableCameraLag)
    laggedPivot_ = *cameraStart - framing_.distance * framing_.preferredDirection(start.heading);
  return {};
}

Result<CameraPose> SpringArmCamera::update(const FrameInput& frame) {
  const Eigen::Vector3d pivot = frame.targetCentre;
  if (parameters_.enableCameraLag && parameters_.cameraLagSpeed > 0)
    laggedPivot_ += (pivot - laggedPivot_) * std::min(1.0, frame.dt * parameters_.cameraLagSpeed);
  else
    laggedPivot_ = pivot;
  const Eigen::Vector3d desired =
      laggedPivot_ + framing_.distance * framing_.preferredDirection(frame.heading);

  CameraPose pose;
  pose.position = desired;
  if (parameters_.doCollisionTest) {
    Result<double> travel = queries_.sweepSphere(pivot, desired, parameters_.probeSize);
    if (!travel) return travel.status();
    pose.position = pivot + travel.value() * (desired - pivot);
  }
  pose.lookAt = frame.targetCentre;
  return pose;
}

}  // namespace ctsamples
