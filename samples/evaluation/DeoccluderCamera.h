/* SPDX-License-Identifier: MIT */
#pragma once
// A follow camera with a deoccluder, after Unity Cinemachine's public description (a
// follow body with position damping, plus the Deoccluder/Collider extension with its
// default strategy "Pull Camera Forward").
//
// Follow: the camera's preferred place is the shared framing's offset in the target's
// heading frame (the heading turns at once, as Cinemachine's yaw damping of 0 does); the
// camera's unobstructed position approaches it with position damping, where a damping
// time T means about 1 % of a step change is left after T seconds, as Cinemachine damps.
//
// Deoccluder: each frame a ray runs from the target's sphere centre (plus the minimum
// distance from the target, whose obstacles are ignored) to the unobstructed camera. If
// it is blocked, and has been for at least the minimum occlusion time, the camera is
// pulled forward along that line of sight to just in front of the nearest obstacle,
// keeping the camera radius from it (a sphere sweep from the target, approximated by the
// ray bundle of SceneQueries). The correction moves in with "damping when occluded" and
// relaxes back with "damping"; Cinemachine's defaults make both instantaneous.
//
// docs/DESIGN.md#evaluation's defaults: pull camera forward, camera radius 0.1 m, no damping,
// minimum occlusion time 0. Follow damping 1 s per axis is Cinemachine's default for its
// follow body (Transposer / CinemachineFollow). Differences from the engine: the camera
// looks straight at the sphere's centre (no composer damping), and the camera radius is
// kept along the pull only, not pushed out sideways from walls the line of sight misses.

#include "samples/evaluation/BaselineCamera.h"

namespace ctsamples {

struct DeoccluderParameters {
  double followDampingS = 1.0;
  double cameraRadius = 0.1;
  double minimumDistanceFromTarget = 0.1;
  double dampingS = 0.0;
  double dampingWhenOccludedS = 0.0;
  double minimumOcclusionTimeS = 0.0;

  static Result<DeoccluderParameters> fromJson(const nlohmann::ordered_json& overrides);
  nlohmann::ordered_json toJson() const;
};

class DeoccluderCamera : public BaselineCamera<DeoccluderParameters> {
 public:
  DeoccluderCamera(ct_scene scene, const Framing& framing, const DeoccluderParameters& parameters)
      : BaselineCamera(scene, framing, parameters) {}

  std::string name() const override { return "deoccluder"; }
  Status reset(const FrameInput& start, const std::optional<Eigen::Vector3d>& cameraStart) override;
  Result<CameraPose> update(const FrameInput& frame) override;

 private:
  Eigen::Vector3d followPosition_ = Eigen::Vector3d::Zero();  // before the deoccluder
  Eigen::Vector3d correction_ = Eigen::Vector3d::Zero();      // the deoccluder's displacement
  double occludedFor_ = 0;
};

// The share of a gap closed in dt by Cinemachine-style damping of time dampTime: 99 % of it
// after dampTime; 1 (at once) for dampTime 0.
double dampingFactor(double dt, double dampTime);

}  // namespace ctsamples
