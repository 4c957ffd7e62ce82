// SPDX-License-Identifier: MIT
#include "samples/evaluation/VisibilityProbe.h"

#include <algorithm>
#include <cmath>

#include "samples/common/PointInMesh.h"

namespace ctsamples {

VisibilityProbe::VisibilityProbe(const SceneQueries& queries, double targetRadius)
    : queries_(queries), radius_(targetRadius) {
  // Fibonacci sphere: evenly spread heights, golden-angle longitudes.
  const double goldenAngle = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kRays; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / kRays;
    const double ring = std::sqrt(1.0 - y * y);
    const double phi = goldenAngle * i;
    unitPoints_.emplace_back(ring * std::cos(phi), y, ring * std::sin(phi));
  }
}

Result<double> VisibilityProbe::measure(const Eigen::Vector3d& camera,
                                        const Eigen::Vector3d& centre) const {
  if ((camera - centre).norm() < radius_ + kTooCloseMargin) return 0.0;
  origins_.assign(kRays, camera);
  targets_.resize(kRays);
  for (int i = 0; i < kRays; ++i) targets_[i] = centre + radius_ * unitPoints_[i];
  if (Status s = queries_.classify(origins_, targets_, classes_); !s) return s;
  const auto visible = std::count(classes_.begin(), classes_.end(), uint8_t{CT_RAY_VISIBLE});
  return static_cast<double>(visible) / kRays;
}

int VisibilityProbe::pointsInside(const SceneGeometry& geometry,
                                  const Eigen::Vector3d& centre) const {
  int inside = 0;
  for (const Eigen::Vector3d& u : unitPoints_)
    inside += findInstanceContaining(geometry, centre + radius_ * u) >= 0;
  return inside;
}

}  // namespace ctsamples
