/* SPDX-License-Identifier: MIT */
#pragma once
// The runner's own measure of how much of the target a camera sees (docs/DESIGN.md#evaluation),
// independent of every planner's samples: 64 rays from the camera to a fixed Fibonacci
// set of points on the target sphere, cast with ct_scene_classify_rays against the scene
// as it is this frame. A camera closer than the sphere's radius plus 0.3 m to its centre
// sees nothing by definition, so an arm collapsed onto the target scores 0, not 1.
// The same measure with 20 points, the Fibonacci set of cinetrack's default
// target.samples, tells a frame whose occluder slips between the planner's sample rays
// from one the planner's own rays see (measureAtPlannerSamples).

#include <Eigen/Core>
#include <vector>

#include "samples/common/Result.h"
#include "samples/common/SceneGeometry.h"
#include "samples/evaluation/SceneQueries.h"

namespace ctsamples {

class VisibilityProbe {
 public:
  static constexpr int kRays = 64;
  static constexpr int kPlannerSampleRays = 20;   // cinetrack's default target.samples
  static constexpr double kTooCloseMargin = 0.3;  // m beyond the sphere's radius

  VisibilityProbe(const SceneQueries& queries, double targetRadius);

  // Share of the rays that reach the sphere, in [0, 1].
  Result<double> measure(const Eigen::Vector3d& camera, const Eigen::Vector3d& centre) const;
  // The same with kPlannerSampleRays points, in [0, 1].
  Result<double> measureAtPlannerSamples(const Eigen::Vector3d& camera,
                                         const Eigen::Vector3d& centre) const;
  // Whether the camera is closer than the radius plus kTooCloseMargin to the centre, where
  // both measures read 0.
  bool tooClose(const Eigen::Vector3d& camera, const Eigen::Vector3d& centre) const;
  // How many of the probe's points on the sphere lie inside some instance of geometry: no
  // camera can see those, so a frame with any is occluded for every system alike.
  int pointsInside(const SceneGeometry& geometry, const Eigen::Vector3d& centre) const;

 private:
  Result<double> shareReaching(const std::vector<Eigen::Vector3d>& unitPoints,
                               const Eigen::Vector3d& camera, const Eigen::Vector3d& centre) const;

  const SceneQueries& queries_;
  double radius_;
  std::vector<Eigen::Vector3d> unitPoints_, plannerSamplePoints_;
  mutable std::vector<Eigen::Vector3d> origins_, targets_;
  mutable std::vector<uint8_t> classes_;
};

}  // namespace ctsamples
