/* SPDX-License-Identifier: MIT */
#pragma once
// The fixed set of sample points on the target sphere (docs/DESIGN.md#rays): a Fibonacci
// spiral of n points on the unit sphere, the same on every backend. Callers scale by the
// target radius and add the sphere's centre at each time step.

#include <cmath>
#include <vector>

#include "sdk/math/Types.h"

namespace cinetrack {

inline std::vector<Vec3> fibonacciSphere(int n) {
  std::vector<Vec3> points;
  points.reserve(n > 0 ? n : 0);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));  // the golden angle
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / n;  // strictly inside (-1, 1): no pole twice
    const double r = std::sqrt(std::max(0.0, 1.0 - y * y));
    const double phi = golden * i;
    points.emplace_back(r * std::cos(phi), y, r * std::sin(phi));
  }
  return points;
}

}  // namespace cinetrack
