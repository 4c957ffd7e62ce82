/* SPDX-License-Identifier: MIT */
#pragma once
// The target's heading read off a predicted path: the horizontal direction it moves in.
// Viewpoints (docs/DESIGN.md#goal-viewpoints) are placed in the target frame at the end of the horizon,
// so the heading there decides what "behind" and "to its right" mean.

#include <optional>
#include <vector>

#include "sdk/math/Types.h"

namespace cinetrack {

// Horizontal motion shorter than this (metres per step) has no usable direction.
constexpr double kMinHeadingMotion = 1e-6;

// Used when even the caller's fallback has no horizontal direction: -Z, the way an
// OpenGL camera with identity orientation looks.
inline const Vec3 kDefaultHeading{0.0, 0.0, -1.0};

// The unit horizontal direction of v, or none when its horizontal part is shorter than
// minLength or not finite.
std::optional<Vec3> horizontalDirection(const Vec3& v, double minLength = kMinHeadingMotion);

// heading flattened onto the horizontal plane and normalised; kDefaultHeading when that
// leaves nothing (vertical, zero, NaN).
Vec3 horizontalHeading(const Vec3& heading);

// The heading at the end of path: the direction of its last step,
// path[n-1] - path[n-2]. When the path ends at rest (a host path that finished, a body
// stopped by a wall), it is the direction from the latest earlier point at least
// minMotion away (horizontally) to the end point: the way the target arrived, still the
// best guess of where it faces, and measured against the end point so that jitter of a
// body at rest does not turn it around. Only when no point is that far from the end is
// the caller's fallback (its last known heading) used, flattened by horizontalHeading.
Vec3 pathEndHeading(const std::vector<Vec3>& path, const Vec3& fallback,
                    double minMotion = kMinHeadingMotion);

}  // namespace cinetrack
