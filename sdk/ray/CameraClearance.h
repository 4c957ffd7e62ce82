/* SPDX-License-Identifier: MIT */
#pragma once
// The camera's radius (evaluation.camera_radius_m): the camera is a sphere, and a camera
// point closer than the radius to a surface counts as collided, as a near plane that
// would cut the surface does. Every consumer asks it the same way, with the clearance
// rays built here, classified with the sight rays' epsilon; any hit (front or back face)
// means the sphere touches a surface. A radius of 0 casts none (docs/DESIGN.md#rays).
//
// The rays run from the camera point to the face centres and the corners of the cube of
// half-size radius around it: six along +-x, +-y, +-z, the radius long, and eight along
// the diagonals, sqrt(3) radius long. What they find, for a point at distance d from a
// surface:
// - a plane of any orientation with d < radius, always: the diagonal nearest its normal
//   n reaches radius (|n_x| + |n_y| + |n_z|) >= radius towards it;
// - a wall, floor or ceiling along the axes: exactly where d < radius (no ray reaches
//   farther than the radius across such a plane);
// - an edge or corner of an axis-aligned box: wherever its distance along every axis is
//   below the radius (so also up to sqrt(2) radius away diagonally from an edge);
// - a thin pole facing the camera: through the axis rays.
// A thin or sharp feature at another angle may pass between the rays.
//
// The Vulkan evaluator's shader casts the same rays (shaders/evaluate_tracks.rgen).

#include <cmath>

#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack {

constexpr int kClearanceRays = 14;  // 6 along the axes, then 8 along the diagonals

inline int clearanceRayCount(float radius) {
  return radius > 0 ? kClearanceRays : 0;
}

// Clearance ray i from a camera point already rounded to float, its end moved by the
// radius in float: i = 0..5 along +x, -x, +y, -y, +z, -z (one coordinate moves); i = 6..13
// to the cube's corner whose sign on axis a is - where bit a of i - 6 is set (all three move).
inline RayQuery clearanceRay(const float camera[3], int i, float radius) {
  RayQuery q;
  for (int a = 0; a < 3; ++a) q.origin[a] = q.target[a] = camera[a];
  if (i < 6) {
    const int axis = i / 2;
    q.target[axis] = (i % 2 == 0) ? camera[axis] + radius : camera[axis] - radius;
    return q;
  }
  for (int a = 0; a < 3; ++a)
    q.target[a] = (((i - 6) >> a) & 1) == 0 ? camera[a] + radius : camera[a] - radius;
  return q;
}

// Whether a clearance ray's class says the camera sphere touches a surface.
inline bool clearanceSaysTouching(RayClass c) {
  return c != RayClass::Visible;
}

// The end of a sweep ray from `from` to `to` (both rounded to float) carried on by the
// radius along the step, so that the sweep also finds a surface the sphere's leading
// side reaches at `to`. A step of length 0 keeps its end (the clearance rays cover it).
inline void sweptEndWithRadius(const float from[3], float to[3], float radius) {
  if (!(radius > 0)) return;
  const float dx = to[0] - from[0], dy = to[1] - from[1], dz = to[2] - from[2];
  const float length = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(length > 0)) return;
  const float scale = radius / length;
  to[0] = to[0] + dx * scale;
  to[1] = to[1] + dy * scale;
  to[2] = to[2] + dz * scale;
}

// Whether a sphere of the radius around camera touches a surface of rays: the clearance
// rays cast on the calling thread (a per-frame query of the host's). False for radius 0.
inline bool cameraTouchesSurface(const RaySnapshot& rays, const Vec3& camera, float radius,
                                 float rayEpsilon) {
  if (!(radius > 0)) return false;
  float point[3];
  roundToFloat(camera, point);
  RayQuery queries[kClearanceRays];
  RayClass classes[kClearanceRays];
  for (int i = 0; i < kClearanceRays; ++i) queries[i] = clearanceRay(point, i, radius);
  rays.classifyOnCallingThread(queries, kClearanceRays, rayEpsilon, classes);
  for (RayClass c : classes)
    if (clearanceSaysTouching(c)) return true;
  return false;
}

}  // namespace cinetrack
