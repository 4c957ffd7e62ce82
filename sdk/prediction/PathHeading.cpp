// SPDX-License-Identifier: MIT
#include "sdk/prediction/PathHeading.h"

#include <cmath>

namespace cinetrack {

std::optional<Vec3> horizontalDirection(const Vec3& v, double minLength) {
  const Vec3 flat(v.x(), 0.0, v.z());
  const double length = flat.norm();
  if (!std::isfinite(length) || length < minLength || length == 0.0) return std::nullopt;
  return Vec3(flat / length);
}

Vec3 horizontalHeading(const Vec3& heading) {
  // Any non-zero horizontal part of a direction is meaningful, however short.
  if (auto direction = horizontalDirection(heading, 0.0)) return *direction;
  return kDefaultHeading;
}

Vec3 pathEndHeading(const std::vector<Vec3>& path, const Vec3& fallback, double minMotion) {
  if (path.size() >= 2) {
    const Vec3& end = path.back();
    for (size_t k = path.size() - 1; k-- > 0;)
      if (auto direction = horizontalDirection(end - path[k], minMotion)) return *direction;
  }
  return horizontalHeading(fallback);
}

}  // namespace cinetrack
