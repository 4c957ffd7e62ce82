// SPDX-License-Identifier: MIT
#pragma once
// The aim (docs/DESIGN.md#orientation): the point the camera looks at, the target
// sphere's centre smoothed with a time constant, and the zero-roll orientation from the
// shown camera towards it. It runs after the view guard, on the pose that is shown.

#include "sdk/math/Types.h"

namespace cinetrack {

class Aim {
 public:
  // dampingS: time constant of the look-at smoothing, s (0: the centre itself).
  explicit Aim(double dampingS) : dampingS_(dampingS) {}

  // The next frame looks at the centre at once.
  void restart() { aimed_ = false; }
  void setDamping(double dampingS) { dampingS_ = dampingS; }

  // Moves the look-at point towards centre over dt (s) and returns it.
  const Vec3& follow(const Vec3& centre, double dt);
  // The orientation from camera towards the look-at point; where that is undefined
  // (straight up or down, or at the point), the last orientation.
  const Quat& orient(const Vec3& camera);

  const Vec3& lookAt() const { return lookAt_; }

 private:
  double dampingS_;
  Vec3 lookAt_ = Vec3::Zero();
  Quat orientation_ = Quat::Identity();
  bool aimed_ = false;
};

}  // namespace cinetrack
