// SPDX-License-Identifier: MIT
#include "samples/evaluation/VisibilityProbe.h"

#include <algorithm>
#include <cmath>

#include "samples/common/PointInMesh.h"

namespace ctsamples {

namespace {

// Fibonacci sphere: evenly spread heights, golden-angle longitudes.
std::vector<Eigen::Vector3d> fibonacciPoints(int count) {
  const double goldenAngle = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / count;
    const double ring = std::sqrt(1.0 - y * y);
    const double phi = goldenAngle * i;
    points.emplace_back(ring * std::cos(phi), y, ring * std::sin(phi));
  }
  return points;
}

}  // namespace

VisibilityProbe::VisibilityProbe(const SceneQueries& queries, double targetRadius)
    : queries_(queries),
      radius_(targetRadius),
      unitPoints_(fibonacciPoints(kRays)),
      plannerSamplePoints_(fibonacciPoints(kPlannerSampleRays)) {}

bool VisibilityProbe::tooClose(const Eigen::Vector3d& camera, const Eigen::Vector3d& centre) const {
  return (camera - centre).norm() < radius_ + kTooCloseMargin;
}

Result<double> VisibilityProbe::measure(const Eigen::Vector3d& camera,
                                        const Eigen::Vector3d& centre) const {
  return shareReaching(unitPoints_, camera, centre);
}

Result<double> VisibilityProbe::measureAtPlannerSamples(const Eigen::Vector3d& camera,
                                                        const Eigen::Vector3d& centre) const {
  return shareReaching(plannerSamplePoints_, camera, centre);
}

Result<double> VisibilityProbe::shareReaching(const std::vector<Eigen::Vector3d>& unitPoints,
                                              const Eigen::Vector3d& camera,
                                              const Eigen::Vector3d& centre) const {
  if (tooClose(camera, centre)) return 0.0;
  const size_t count = unitPoints.size();
  origins_.assign(count, camera);
  targets_.resize(count);
  for (size_t i = 0; i < count; ++i) targets_[i] = centre + radius_ * unitPoints[i];
  if (Status s = queries_.classify(origins_, targets_, classes_); !s) return s;
  const auto visible = std::count(classes_.begin(), classes_.end(), uint8_t{CT_RAY_VISIBLE});
  return static_cast<double>(visible) / static_cast<double>(count);
}

int VisibilityProbe::pointsInside(const SceneGeometry& geometry,
                                  const Eigen::Vector3d& centre) const {
  int inside = 0;
  for (const Eigen::Vector3d& u : unitPoints_)
    inside += findInstanceContaining(geometry, centre + radius_ * u) >= 0;
  return inside;
}

}  // namespace ctsamples
