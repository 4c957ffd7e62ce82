// SPDX-License-Identifier: MIT
#include "sdk/viewpoints/TargetFrame.h"

#include <cmath>

#include "sdk/prediction/PathHeading.h"

namespace cinetrack {
namespace {

constexpr double kRadiansPerDegree = M_PI / 180.0;

}  // namespace

TargetFrame::TargetFrame(const Vec3& sphereCentre, const Vec3& heading)
    : centre_(sphereCentre), heading_(horizontalHeading(heading)) {}

TargetFrame TargetFrame::atPathEnd(const std::vector<Vec3>& path, const Vec3& targetOffset,
                                   const Vec3& fallbackHeading) {
  const Vec3 end = path.empty() ? Vec3::Zero() : path.back();
  return TargetFrame(end + targetOffset, pathEndHeading(path, fallbackHeading));
}

Vec3 TargetFrame::cameraPosition(const Viewpoint& viewpoint) const {
  const double elevation = viewpoint.elevationDeg * kRadiansPerDegree;
  const double azimuth = viewpoint.azimuthDeg * kRadiansPerDegree;
  const Vec3 horizontal = std::cos(azimuth) * behind() + std::sin(azimuth) * right();
  return centre_ +
         viewpoint.distance * (std::cos(elevation) * horizontal + std::sin(elevation) * kWorldUp);
}

}  // namespace cinetrack
