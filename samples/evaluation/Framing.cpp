// SPDX-License-Identifier: MIT
#include "samples/evaluation/Framing.h"

#include <Eigen/Geometry>
#include <cmath>

namespace ctsamples {
namespace {
constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kUp(0, 1, 0);
}  // namespace

Eigen::Vector3d Framing::preferredDirection(const Eigen::Vector3d& heading) const {
  const double elevation = elevationDeg * kPi / 180.0;
  const double azimuth = azimuthDeg * kPi / 180.0;
  const Eigen::Vector3d horizontal =
      std::cos(azimuth) * (-heading) + std::sin(azimuth) * heading.cross(kUp);
  return std::cos(elevation) * horizontal + std::sin(elevation) * kUp;
}

Eigen::Vector3d Framing::preferredCamera(const Eigen::Vector3d& centre,
                                         const Eigen::Vector3d& heading) const {
  return centre + distance * preferredDirection(heading);
}

nlohmann::ordered_json Framing::toJson() const {
  return {{"target_radius", targetRadius},
          {"target_offset", {targetOffset.x(), targetOffset.y(), targetOffset.z()}},
          {"viewpoint",
           {{"distance", distance}, {"elevation_deg", elevationDeg}, {"azimuth_deg", azimuthDeg}}},
          {"distance_range", {distanceMin, distanceMax}}};
}

Eigen::Vector3d horizontalHeading(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const Eigen::Vector3d flat(v.x(), 0, v.z());
  const double length = flat.norm();
  return length > 1e-9 ? Eigen::Vector3d(flat / length) : fallback;
}

}  // namespace ctsamples
