// SPDX-License-Identifier: MIT
#pragma once
// What the host tells the tracker about its target each frame.

#include <cstdint>

#include "sdk/math/Types.h"

namespace cinetrack {

struct TargetState {
  Vec3 position = Vec3::Zero();         // the target's base (feet), metres
  Vec3 velocity = Vec3::Zero();         // m/s
  Vec3 desiredVelocity = Vec3::Zero();  // the player's input, m/s
  double yawRate = 0;                   // rad/s about +Y, positive turns left
  int32_t behavior = 0;                 // host-defined; a change triggers a plan
};

}  // namespace cinetrack
