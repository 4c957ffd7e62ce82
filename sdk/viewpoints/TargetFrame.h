/* SPDX-License-Identifier: MIT */
#pragma once
// The target's local frame at one time (paper section 4.2, docs/DESIGN.md#goal-viewpoints): the centre
// of the sphere that stands for the target, and its horizontal heading. Viewpoints are
// spherical coordinates in this frame.
//
// Conventions (right-handed, +Y up): "behind" is -heading; "its right" is
// heading x up. For a target facing -Z, like an OpenGL camera, right is +X and behind
// is +Z.

#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/math/Types.h"

namespace cinetrack {

class TargetFrame {
 public:
  TargetFrame() = default;
  // heading is flattened onto the horizontal plane and normalised (kDefaultHeading when
  // it has no horizontal part), so callers may pass a raw velocity.
  TargetFrame(const Vec3& sphereCentre, const Vec3& heading);

  // The frame at the end of a predicted path B (t_i + h): centre B.back() + targetOffset,
  // heading from pathEndHeading(path, fallbackHeading). path must not be empty.
  static TargetFrame atPathEnd(const std::vector<Vec3>& path, const Vec3& targetOffset,
                               const Vec3& fallbackHeading);

  const Vec3& centre() const { return centre_; }
  const Vec3& heading() const { return heading_; }
  Vec3 right() const { return heading_.cross(kWorldUp); }
  Vec3 behind() const { return -heading_; }

  // The world camera position of viewpoint (d, phi, theta): d metres from the centre,
  // phi degrees above the horizontal plane, theta degrees about world up from straight
  // behind towards the target's right.
  Vec3 cameraPosition(const Viewpoint& viewpoint) const;

 private:
  Vec3 centre_ = Vec3::Zero();
  Vec3 heading_{0.0, 0.0, -1.0};
};

}  // namespace cinetrack
