// SPDX-License-Identifier: MIT
#include "samples/evaluation/DeoccluderCamera.h"

#include <cmath>

#include "samples/evaluation/ParameterReader.h"

namespace ctsamples {

double dampingFactor(double dt, double dampTime) {
  if (dampTime <= 0) return 1.0;
  const double kLnResidual = std::log(100.0);  // 1 % left after dampTime
  return 1.0 - std::exp(-kLnResidual * dt / dampTime);
}

Result<DeoccluderParameters> DeoccluderParameters::fromJson(
    const nlohmann::ordered_json& overrides) {
  ParameterReader reader("deoccluder", overrides);
  DeoccluderParameters p;
  p.followDampingS = reader.number("follow_damping_s", p.followDampingS, 0, 100);
  p.cameraRadius = reader.number("camera_radius", p.cameraRadius, 0, 10);
  p.minimumDistanceFromTarget =
      reader.number("minimum_distance_from_target", p.minimumDistanceFromTarget, 0, 10);
  p.dampingS = reader.number("damping_s", p.dampingS, 0, 100);
  p.dampingWhenOccludedS = reader.number("damping_when_occluded_s", p.dampingWhenOccludedS, 0, 100);
  p.minimumOcclusionTimeS =
      reader.number("minimum_occlusion_time_s", p.minimumOcclusionTimeS, 0, 100);
  if (Status s = reader.finish(); !s) return s;
  return p;
}

nlohmann::ordered_json DeoccluderParameters::toJson() const {
  return {{"strategy", "pull_camera_forward"},
          {"follow_damping_s", followDampingS},
          {"camera_radius", cameraRadius},
          {"minimum_distance_from_target", minimumDistanceFromTarget},
          {"damping_s", dampingS},
          {"damping_when_occluded_s", dampingWhenOccludedS},
          {"minimum_occlusion_time_s", minimumOcclusionTimeS}};
}

Status DeoccluderCamera::reset(const FrameInput& start,
                               const std::optional<Eigen::Vector3d>& cameraStart) {
  followPosition_ =
      cameraStart ? *cameraStart : framing_.preferredCamera(start.targetCentre, start.heading);
  correction_.setZero();
  occludedFor_ = 0;
  return {};
}

Result<CameraPose> DeoccluderCamera::update(const FrameInput& frame) {
  const Eigen::Vector3d preferred = framing_.preferredCamera(frame.targetCentre, frame.heading);
  followPosition_ +=
      (preferred - followPosition_) * dampingFactor(frame.dt, parameters_.followDampingS);

  const Eigen::Vector3d toCamera = followPosition_ - frame.targetCentre;
  const double distance = toCamera.norm();
  Eigen::Vector3d wanted = Eigen::Vector3d::Zero();  // the correction this frame calls for
  bool occluded = false;
  if (distance > parameters_.minimumDistanceFromTarget + 1e-6) {
    const Eigen::Vector3d direction = toCamera / distance;
    const Eigen::Vector3d sightStart =
        frame.targetCentre + parameters_.minimumDistanceFromTarget * direction;
    std::vector<uint8_t> classes;
    if (Status s = queries_.classify({sightStart}, {followPosition_}, classes); !s) return s;
    occluded = classes[0] != CT_RAY_VISIBLE;
    occludedFor_ = occluded ? occludedFor_ + frame.dt : 0.0;
    if (occluded && occludedFor_ >= parameters_.minimumOcclusionTimeS - 1e-9) {
      Result<double> travel =
          queries_.sweepSphere(sightStart, followPosition_, parameters_.cameraRadius);
      if (!travel) return travel.status();
      const Eigen::Vector3d pulled = sightStart + travel.value() * (followPosition_ - sightStart);
      wanted = pulled - followPosition_;
    }
  }
  const double damping = occluded ? parameters_.dampingWhenOccludedS : parameters_.dampingS;
  correction_ += (wanted - correction_) * dampingFactor(frame.dt, damping);

  CameraPose pose;
  pose.position = followPosition_ + correction_;
  pose.lookAt = frame.targetCentre;
  return pose;
}

}  // namespace ctsamples
