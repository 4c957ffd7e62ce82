// SPDX-License-Identifier: MIT
#include "sdk/tracker/Aim.h"

#include <cmath>

#include "sdk/tracker/CameraOrientation.h"

namespace cinetrack {

const Vec3& Aim::follow(const Vec3& centre, double dt) {
  if (dampingS_ > 0 && aimed_) {
    const double alpha = 1.0 - std::exp(-dt / dampingS_);
    lookAt_ += alpha * (centre - lookAt_);
  } else {
    lookAt_ = centre;
  }
  return lookAt_;
}

const Quat& Aim::orient(const Vec3& camera) {
  orientation_ = lookAtOrientation(camera, lookAt_, orientation_);
  aimed_ = true;
  return orientation_;
}

}  // namespace cinetrack
