/* SPDX-License-Identifier: MIT */
#pragma once
// What every compared system is asked to frame, so the comparison is fair: the target
// sphere and the preferred camera offset, taken from cinetrack's own defaults (docs/CONFIG.md): the sphere of radius 0.4 m centred 1.2 m above the feet, the first default
// viewpoint (4 m away, 20 degrees up, 30 degrees to the target's right from straight
// behind: over the right shoulder) and the distance range [2, 8] m.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace ctsamples {

struct Framing {
  double targetRadius = 0.4;
  Eigen::Vector3d targetOffset = Eigen::Vector3d(0, 1.2, 0);
  double distance = 4.0;
  double elevationDeg = 20.0;
  double azimuthDeg = 30.0;
  double distanceMin = 2.0;
  double distanceMax = 8.0;

  // The preferred camera position around the sphere centre for a horizontal unit heading,
  // with cinetrack's conventions: behind is -heading, the target's right is heading x up.
  Eigen::Vector3d preferredCamera(const Eigen::Vector3d& centre,
                                  const Eigen::Vector3d& heading) const;
  // Unit vector from the centre towards the preferred camera.
  Eigen::Vector3d preferredDirection(const Eigen::Vector3d& heading) const;
  bool inRange(double cameraDistance) const {
    return cameraDistance >= distanceMin && cameraDistance <= distanceMax;
  }
  nlohmann::ordered_json toJson() const;
};

// The horizontal unit direction of v, or fallback when v has no horizontal part.
Eigen::Vector3d horizontalHeading(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback);

}  // namespace ctsamples
