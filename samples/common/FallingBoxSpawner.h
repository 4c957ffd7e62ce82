/* SPDX-License-Identifier: MIT */
#pragma once
// Where and how each falling box of the dynamic scene is thrown in. A pure function of
// (seed, group, box, throw number): the loader places the boxes at their first throw and
// the simulation computes every later throw the same way, with no random state to carry
// between them or to keep in step.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "samples/common/SceneDescription.h"

namespace ctsamples {

struct BoxThrow {
  Vec3 position = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity = Vec3::Zero();
  Vec3 angularVelocity = Vec3::Zero();
  double lifetimeS = 0;  // until the next throw
};

// The box's edge lengths: drawn once per box, the same for all its throws.
Vec3 fallingBoxSize(const DynamicSection& dynamic, int group, int box);
// Its throw number `throwNumber` (0 = the start of the scene).
BoxThrow fallingBoxThrow(const DynamicSection& dynamic, int group, int box, uint64_t throwNumber);

}  // namespace ctsamples
