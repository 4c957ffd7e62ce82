// SPDX-License-Identifier: MIT
#include "samples/evaluation/FollowCamera.h"

#include <cmath>

#include "samples/evaluation/ParameterReader.h"

namespace ctsamples {

Result<FollowParameters> FollowParameters::fromJson(const nlohmann::ordered_json& overrides) {
  ParameterReader reader("follow", overrides);
  FollowParameters p;
  p.followDampingS = reader.number("follow_damping_s", p.followDampingS, 0, 100);
  if (Status s = reader.finish(); !s) return s;
  return p;
}

nlohmann::ordered_json FollowParameters::toJson() const {
  return {{"follow_damping_s", followDampingS}};
}

Status FollowCamera::reset(const FrameInput& start,
                           const std::optional<Eigen::Vector3d>& cameraStart) {
  position_ =
      cameraStart ? *cameraStart : framing_.preferredCamera(start.targetCentre, start.heading);
  return {};
}

Result<CameraPose> FollowCamera::update(const FrameInput& frame) {
  const Eigen::Vector3d preferred = framing_.preferredCamera(frame.targetCentre, frame.heading);
  // Cinemachine's damping: 1 % of the step is left after the damping time; none at 0.
  const double share =
      parameters_.followDampingS > 0
          ? 1.0 - std::exp(-std::log(100.0) * frame.dt / parameters_.followDampingS)
          : 1.0;
  position_ += (preferred - position_) * share;
  CameraPose pose;
  pose.position = position_;
  pose.lookAt = frame.targetCentre;
  return pose;
}

}  // namespace ctsamples
