/* SPDX-License-Identifier: MIT */
#pragma once
// The transform M of one plan (docs/DESIGN.md#tracks): places the canonical tracks between
// q_start and q_goal. Canonical z runs along q_goal - q_start at its full length; x is
// horizontal (world up cross z, or the target's heading when z is vertical) and y = z
// cross x, so +-y are above/below and +-x left/right. Along x and y the extent is
// baseLength * the half-axis scale picked by the sign of the canonical coordinate, with
// baseLength = max(|q_goal - q_start|, tracks.min_extent_m) so a camera already at its goal
// still has room to move. M is therefore linear on each of the four quadrants, not
// one matrix.

#include <array>

#include "sdk/math/Types.h"

namespace cinetrack {

enum HalfAxis : int { kPlusX = 0, kMinusX = 1, kPlusY = 2, kMinusY = 3 };

struct HalfAxisScales {
  std::array<double, 4> value{1.0, 1.0, 1.0, 1.0};  // indexed by HalfAxis
};

class AnimationTransform {
 public:
  AnimationTransform() = default;

  // heading: the target's horizontal heading, used for x when q_goal - q_start is
  // vertical (or zero). scales: the current adaptive half-axis scales.
  static AnimationTransform build(const Vec3& qStart, const Vec3& qGoal, const Vec3& heading,
                                  double minExtent, const HalfAxisScales& scales);

  // Canonical point to world.
  Vec3 toWorld(const Vec3& canonical) const;
  // Canonical tangent at a canonical point to world; on the axis (|x| or |y| below
  // 1e-6) the tangent's own sign picks the half-axis scale.
  Vec3 tangentToWorld(const Vec3& canonicalPoint, const Vec3& canonicalTangent) const;
  // A canonical second derivative at a point where the curve has that tangent: M is
  // linear on each quadrant, so it maps the curvature by the quadrant's linear part,
  // picked by the point, on the axis by the tangent, and where the tangent lies on the
  // axis too by the curvature itself (the side the curve bends into).
  Vec3 curvatureToWorld(const Vec3& canonicalPoint, const Vec3& canonicalTangent,
                        const Vec3& canonicalCurvature) const;

  // Per-half-axis world vectors: toWorld(p) = origin + p.z * axisZ
  //   + |p.x| * (p.x >= 0 ? plusX : minusX) + |p.y| * (p.y >= 0 ? plusY : minusY).
  const Vec3& origin() const { return origin_; }
  const Vec3& axisZ() const { return axisZ_; }
  const Vec3& unitX() const { return unitX_; }
  const Vec3& unitY() const { return unitY_; }
  double baseLength() const { return baseLength_; }
  const HalfAxisScales& scales() const { return scales_; }
  // The world displacement for one canonical unit along a half-axis (signed: minusX
  // already points along -unitX).
  Vec3 halfAxisVector(HalfAxis a) const;

 private:
  // The linear part of the quadrant on the given sides (>= 0: plus) applied to v.
  Vec3 linearPart(const Vec3& v, double xSide, double ySide) const;

  Vec3 origin_ = Vec3::Zero();
  Vec3 axisZ_ = Vec3::UnitZ();
  Vec3 unitX_ = Vec3::UnitX();
  Vec3 unitY_ = Vec3::UnitY();
  double baseLength_ = 1.0;
  HalfAxisScales scales_;
};

}  // namespace cinetrack
