/* SPDX-License-Identifier: MIT */
#pragma once
// Look-at orientation with zero roll (docs/DESIGN.md#orientation): the camera looks along its local
// -Z with +Y up, as in OpenGL.

#include "sdk/math/Types.h"

namespace cinetrack {

// The rotation that points the camera's -Z from eye towards target with the world's +Y
// as up. When the direction is (nearly) vertical or zero, roll is undefined: fallback is
// returned instead.
inline Quat lookAtOrientation(const Vec3& eye, const Vec3& target, const Quat& fallback) {
  const Vec3 toTarget = target - eye;
  const double length = toTarget.norm();
  if (length < 1e-9) return fallback;
  const Vec3 forward = toTarget / length;
  Vec3 right = forward.cross(kWorldUp);
  if (right.norm() < 1e-6) return fallback;
  right.normalize();
  const Vec3 up = right.cross(forward);
  Mat3 basis;
  basis.col(0) = right;
  basis.col(1) = up;
  basis.col(2) = -forward;
  Quat q(basis);
  q.normalize();
  return q;
}

}  // namespace cinetrack
