// SPDX-License-Identifier: MIT
#pragma once
// The floor every camera should beat: a camera held at the shared framing's preferred
// offset from the target sphere (4 m, 20 degrees up, 30 degrees to the right of straight
// behind, turning with the target's heading), with no knowledge of the geometry at all.
// It never asks the scene anything, so walls, pillars and ceilings between it and the
// target, or around it, show as they are.
//
// follow_damping_s (default 0: rigidly attached) damps the approach to the offset as the
// deoccluder's follow body does (1 % of a step left after the damping time). The camera
// looks at the sphere's centre.

#include "samples/evaluation/BaselineCamera.h"

namespace ctsamples {

struct FollowParameters {
  double followDampingS = 0.0;

  static Result<FollowParameters> fromJson(const nlohmann::ordered_json& overrides);
  nlohmann::ordered_json toJson() const;
};

class FollowCamera : public BaselineCamera<FollowParameters> {
 public:
  FollowCamera(ct_scene scene, const Framing& framing, const FollowParameters& parameters)
      : BaselineCamera(scene, framing, parameters) {}

  std::string name() const override { return "follow"; }
  Status reset(const FrameInput& start, const std::optional<Eigen::Vector3d>& cameraStart) override;
  Result<CameraPose> update(const FrameInput& frame) override;

 private:
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
};

}  // namespace ctsamples
