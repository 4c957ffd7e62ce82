/* SPDX-License-Identifier: MIT */
#pragma once
// A spring arm, after Unreal Engine's USpringArmComponent as its documentation describes
// it: an arm from a pivot on the target back to the camera, with position lag, shortened
// by a sphere probe whenever it would pass through the world.
//
// Each frame: the pivot is the target sphere's centre; with camera lag on, a lagged pivot
// moves towards it by the share min(1, dt * lag speed) of the gap (Unreal's VInterpTo);
// the desired camera is the lagged pivot plus the arm (the shared framing's offset, its
// length the framing's distance, turning with the target's heading at once, as an arm
// without rotation lag does). A sphere of the probe's size is swept from the real pivot
// to the desired camera (the ray bundle of SceneQueries) and the camera goes where the
// sweep stops: collisions shorten the arm at once, without lag, and it springs back as
// soon as the way is clear.
//
// docs/DESIGN.md#evaluation's defaults: probe size 0.12 m (Unreal's 12 cm), lag speed 10, collision
// test on. The camera looks at the sphere's centre.

#include "samples/evaluation/BaselineCamera.h"

namespace ctsamples {

struct SpringArmParameters {
  double probeSize = 0.12;
  bool enableCameraLag = true;
  double cameraLagSpeed = 10.0;
  bool doCollisionTest = true;

  static Result<SpringArmParameters> fromJson(const nlohmann::ordered_json& overrides);
  nlohmann::ordered_json toJson() const;
};

class SpringArmCamera : public BaselineCamera<SpringArmParameters> {
 public:
  SpringArmCamera(ct_scene scene, const Framing& framing, const SpringArmParameters& parameters)
      : BaselineCamera(scene, framing, parameters) {}

  std::string name() const override { return "spring_arm"; }
  Status reset(const FrameInput& start, const std::optional<Eigen::Vector3d>& cameraStart) override;
  Result<CameraPose> update(const FrameInput& frame) override;

 private:
  // The arm's length is the framing's distance.
  void addDerivedConfig(nlohmann::ordered_json& config) const override;

  Eigen::Vector3d laggedPivot_ = Eigen::Vector3d::Zero();
};

}  // namespace ctsamples
