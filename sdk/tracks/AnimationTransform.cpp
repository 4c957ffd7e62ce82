// SPDX-License-Identifier: MIT
#include "sdk/tracks/AnimationTransform.h"

#include <algorithm>
#include <cmath>

namespace cinetrack {

AnimationTransform AnimationTransform::build(const Vec3& qStart, const Vec3& qGoal,
                                             const Vec3& heading, double minExtent,
                                             const HalfAxisScales& scales) {
  AnimationTransform m;
  m.origin_ = qStart;
  m.axisZ_ = qGoal - qStart;
  m.scales_ = scales;
  const double length = m.axisZ_.norm();
  m.baseLength_ = std::max(length, minExtent);

  // z direction for building the frame; when the goal is at the start the heading
  // stands in for it so x and y stay defined.
  Vec3 zDir = length > 1e-9 ? Vec3(m.axisZ_ / length) : Vec3::Zero();
  Vec3 x = kWorldUp.cross(zDir);
  if (x.norm() < 1e-6) {
    // Vertical or zero z: x is horizontal and perpendicular to the heading, as "left/
    // right" of a camera looking along it.
    Vec3 h(heading.x(), 0.0, heading.z());
    if (h.norm() < 1e-9) h = Vec3(0, 0, -1);
    h.normalize();
    x = kWorldUp.cross(h);
    if (zDir.norm() < 1e-9) zDir = h;
  }
  m.unitX_ = x.normalized();
  m.unitY_ = zDir.cross(m.unitX_).normalized();
  return m;
}

Vec3 AnimationTransform::halfAxisVector(HalfAxis a) const {
  switch (a) {
    case kPlusX:
      return baseLength_ * scales_.value[kPlusX] * unitX_;
    case kMinusX:
      return -baseLength_ * scales_.value[kMinusX] * unitX_;
    case kPlusY:
      return baseLength_ * scales_.value[kPlusY] * unitY_;
    case kMinusY:
      return -baseLength_ * scales_.value[kMinusY] * unitY_;
  }
  return Vec3::Zero();
}

Vec3 AnimationTransform::toWorld(const Vec3& p) const {
  const double sx = p.x() >= 0 ? scales_.value[kPlusX] : scales_.value[kMinusX];
  const double sy = p.y() >= 0 ? scales_.value[kPlusY] : scales_.value[kMinusY];
  return origin_ + p.z() * axisZ_ + (p.x() * baseLength_ * sx) * unitX_ +
         (p.y() * baseLength_ * sy) * unitY_;
}

namespace {
constexpr double kOnAxis = 1e-6;
}  // namespace

Vec3 AnimationTransform::linearPart(const Vec3& v, double xSide, double ySide) const {
  const double sx = xSide >= 0 ? scales_.value[kPlusX] : scales_.value[kMinusX];
  const double sy = ySide >= 0 ? scales_.value[kPlusY] : scales_.value[kMinusY];
  return v.z() * axisZ_ + (v.x() * baseLength_ * sx) * unitX_ + (v.y() * baseLength_ * sy) * unitY_;
}

Vec3 AnimationTransform::tangentToWorld(const Vec3& p, const Vec3& d) const {
  return linearPart(d, std::abs(p.x()) < kOnAxis ? d.x() : p.x(),
                    std::abs(p.y()) < kOnAxis ? d.y() : p.y());
}

Vec3 AnimationTransform::curvatureToWorld(const Vec3& p, const Vec3& d, const Vec3& c) const {
  auto side = [](double pi, double di, double ci) {
    if (std::abs(pi) >= kOnAxis) return pi;
    return std::abs(di) >= kOnAxis ? di : ci;
  };
  return linearPart(c, side(p.x(), d.x(), c.x()), side(p.y(), d.y(), c.y()));
}

}  // namespace cinetrack
