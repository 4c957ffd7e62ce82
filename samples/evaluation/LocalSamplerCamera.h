/* SPDX-License-Identifier: MIT */
#pragma once
// A purely local camera planner, in the spirit of the paper's baseline (Burg et al.
// 2020): no prediction and no horizon, only the neighbourhood of the current camera.
//
// Each frame it scores candidate goals around the camera: the camera's own position and
// points at each of `candidate_radii` in 26 fixed directions (the faces, edges and
// corners of a cube). A candidate is dropped when the straight way to it is blocked or
// when it lies inside geometry (a collided ray). Each remaining candidate costs
//   w_visibility * (1 - share of `rays_per_candidate` rays from it reaching the target
//                       sphere now)
//   + w_distance_range * (1 if outside [d_min, d_max] of the sphere's centre)
//   + w_viewpoint * |candidate - preferred camera| / preferred distance
//   + w_goal_change * |candidate - last goal| / largest radius
// and the cheapest (ties to the lowest index) becomes the goal. The camera moves towards
// the goal as a critically damped spring of angular frequency `spring_omega`, its
// acceleration and speed clamped; a step whose path is blocked is not taken (the camera
// stops). The goal-change term holds on to a choice for a few frames, but a local
// planner still hesitates between neighbouring local minima, as the paper observes.
//
// The weights and limits are this project's choices (no engine documents such a camera):
// committed before any tuning of cinetrack and not tuned on the scenes.

#include <vector>

#include "samples/evaluation/BaselineCamera.h"

namespace ctsamples {

struct LocalSamplerParameters {
  std::vector<double> candidateRadii = {0.5, 1.0, 2.0};
  int raysPerCandidate = 16;
  double weightVisibility = 1.0;
  double weightDistanceRange = 0.5;
  double weightViewpoint = 0.25;
  double weightGoalChange = 0.05;
  double springOmega = 4.0;  // rad/s
  double maxAccel = 20.0;    // m/s^2
  double maxSpeed = 8.0;     // m/s

  static Result<LocalSamplerParameters> fromJson(const nlohmann::ordered_json& overrides);
  nlohmann::ordered_json toJson() const;
};

class LocalSamplerCamera : public BaselineCamera<LocalSamplerParameters> {
 public:
  LocalSamplerCamera(ct_scene scene, const Framing& framing,
                     const LocalSamplerParameters& parameters);

  std::string name() const override { return "local_sampler"; }
  Status reset(const FrameInput& start, const std::optional<Eigen::Vector3d>& cameraStart) override;
  Result<CameraPose> update(const FrameInput& frame) override;

 private:
  std::vector<Eigen::Vector3d> offsets_;       // candidate goals relative to the camera
  std::vector<Eigen::Vector3d> spherePoints_;  // unit Fibonacci set
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> origins_, targets_;
  std::vector<uint8_t> classes_;
};

}  // namespace ctsamples
