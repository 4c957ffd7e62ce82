/* SPDX-License-Identifier: MIT */
#pragma once
// The inside probe: whether a camera point is inside a closed mesh, asked of the scene
// alone. A sight ray to the target cannot tell: when the target stands inside the same
// mesh (it walked through a bus or a pillar), the camera's rays to it cross no face and
// read Visible. The probe is one more ray, from the point up (+Y, leaning a little) to above
// every surface of the snapshot (RaySnapshot::surfaceTopY). Its first hit is the lowest
// face above the point; a back face there (Collided) means the point is inside the mesh
// that face bounds. Meshes are taken to be closed, as the Collided class already takes
// them: under a lone one-sided plane facing up the probe also reads Collided.
//
// Every consumer builds its probe here, so the planner's evaluators, the goal
// selection, the view guard and the tracker's inside check ask the same question.

#include <algorithm>
#include <cmath>

#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack {

// How far above the top of the scene (and above the camera point, when that is higher)
// the probe ends, metres: clear of every surface once the ends are rounded to float.
// The Vulkan evaluator's shader reads the same value (CT_EVAL_PROBE_CLEARANCE).
constexpr float kInsideProbeClearanceM = 1.0f;
// The probe's lean off the vertical, metres sideways per metre up (see insideProbe); the
// shader reads the same values (CT_EVAL_PROBE_LEAN_X, CT_EVAL_PROBE_LEAN_Z).
constexpr float kInsideProbeLeanX = 0.0137f;
constexpr float kInsideProbeLeanZ = 0.0219f;

// The height at which probes against snapshots with this surface top end: the top plus
// the clearance, within the world bound (so every probe is finite and no longer than the
// scene requires; an empty scene's top is -infinity).
inline float insideProbeTopY(double surfaceTopY) {
  const double top = surfaceTopY + kInsideProbeClearanceM;
  return static_cast<float>(
      std::isnan(top) ? kMaxCoordinateMagnitude
                      : std::clamp(top, -kMaxCoordinateMagnitude, kMaxCoordinateMagnitude));
}
inline float insideProbeTopY(const RaySnapshot& snapshot) {
  return insideProbeTopY(snapshot.surfaceTopY());
}

// The probe from a camera point already rounded to float (as the sight rays' origins
// are) up to topY, or kInsideProbeClearanceM above the point where that is higher, so
// the ray always runs upwards. Classify it with the sight rays' epsilon.
//
// The probe leans a little off the vertical, kInsideProbeLeanX and kInsideProbeLeanZ per
// metre of rise, so that it never runs inside the plane of an upright wall: a camera point
// within float rounding of such a wall would otherwise graze its face along the whole
// probe, where each backend's rounding picks the answer.
inline RayQuery insideProbe(const float camera[3], float topY) {
  RayQuery probe;
  for (int i = 0; i < 3; ++i) probe.origin[i] = probe.target[i] = camera[i];
  probe.target[1] = std::max(topY, camera[1] + kInsideProbeClearanceM);
  const float rise = probe.target[1] - camera[1];
  probe.target[0] = camera[0] + kInsideProbeLeanX * rise;
  probe.target[2] = camera[2] + kInsideProbeLeanZ * rise;
  return probe;
}
inline RayQuery insideProbe(const Vec3& camera, float topY) {
  const float point[3] = {static_cast<float>(camera.x()), static_cast<float>(camera.y()),
                          static_cast<float>(camera.z())};
  return insideProbe(point, topY);
}

// Whether a probe's class says the point is inside geometry.
inline bool probeSaysInside(RayClass probeClass) {
  return probeClass == RayClass::Collided;
}

}  // namespace cinetrack
