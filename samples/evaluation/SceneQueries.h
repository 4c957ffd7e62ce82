/* SPDX-License-Identifier: MIT */
#pragma once
// The ray and sphere queries the baselines need, built on the one query a host has:
// ct_scene_classify_rays (is the segment from a to b clear, blocked by a front face, or
// starting inside a mesh). Nothing here reads the SDK's internals.
//
// A classify call answers yes or no per segment, not where it is blocked. Blocking is
// monotone along a segment (a longer segment from the same origin is blocked wherever a
// shorter one is), so the first hit is found by a search: each round tests 15 evenly
// spaced lengths of every segment at once in one call, and the bracket shrinks 16-fold;
// three rounds place the hit within 1/4096 of the segment's length (1 mm on 4 m).
//
// A sphere sweep (Unreal's probe, Cinemachine's camera radius) is approximated by a
// bundle of 9 parallel rays: the sweep's axis and 8 rays on a circle of the sphere's
// radius around it, each run from the start to the end extended by the radius. The
// sphere's centre stops at the first hit of the axis less the radius (the sphere's front
// cap), or at the first hit of a ring ray (its equator), whichever comes first. Obstacles
// thinner than the gaps between the rays can slip through; for the 0.1 to 0.12 m radii of
// the baselines the gaps are under 0.1 m, less than any object of the shipped scenes.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/Result.h"

namespace ctsamples {

class SceneQueries {
 public:
  explicit SceneQueries(ct_scene scene) : scene_(scene) {}

  // ct_ray_class of each segment origins[i] -> targets[i].
  Status classify(const std::vector<Eigen::Vector3d>& origins,
                  const std::vector<Eigen::Vector3d>& targets, std::vector<uint8_t>& classes) const;

  // For each segment, the largest fraction of it (in [0, 1]) known to be clear: 1 when
  // nothing blocks it, else within 1/4096 short of the first surface met.
  Status clearFractions(const std::vector<Eigen::Vector3d>& origins,
                        const std::vector<Eigen::Vector3d>& targets,
                        std::vector<double>& fractions) const;

  // How far (fraction of from -> to, in [0, 1]) a sphere of this radius travels from
  // `from` towards `to` before touching something, by the ray bundle above.
  Result<double> sweepSphere(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                             double radius) const;

  ct_scene scene() const { return scene_; }

 private:
  ct_scene scene_;
  mutable std::vector<float> origins_, targets_;
};

}  // namespace ctsamples
