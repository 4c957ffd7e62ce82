/* SPDX-License-Identifier: MIT */
#pragma once
// The rays the exhaustive CPU evaluation casts for a request, in its order (per track,
// every step's N target rays, then with swept collision one sweep ray per step, then one
// inside probe per step, then with a camera radius the clearance rays of each step): the floor a
// plan is timed against is one Embree call on exactly these.

#include <algorithm>
#include <vector>

#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack::bench {

inline void setRayEnds(const Vec3& from, const Vec3& to, RayQuery& q) {
  for (int a = 0; a < 3; ++a) {
    q.origin[a] = static_cast<float>(from[a]);
    q.target[a] = static_cast<float>(to[a]);
  }
}

// scene: the snapshot the request is evaluated against, whose top (and its slices') ends
// the probes.
inline std::vector<RayQuery> exhaustiveRays(const EvaluationRequest& request,
                                            const RaySnapshot& scene) {
  float probeTopY = insideProbeTopY(scene);
  for (const RaySnapshotPtr& slice : request.motionSlices)
    probeTopY = std::max(probeTopY, insideProbeTopY(*slice));
  std::vector<RayQuery> rays;
  rays.reserve(request.tracks->size() * request.steps * request.raysPerStep());
  for (size_t j = 0; j < request.tracks->size(); ++j) {
    const WorldTrack track = WorldTrack::fromRequest(request, j);
    for (int k = 1; k <= request.steps; ++k) {
      const Vec3 camera = track.position(static_cast<double>(k) / request.steps);
      for (const Vec3& offset : request.sampleOffsets) {
        rays.emplace_back();
        setRayEnds(camera, request.sphereCentres[k] + offset, rays.back());
      }
    }
    for (int k = 1; request.sweptCollision && k <= request.steps; ++k) {
      rays.emplace_back();
      setRayEnds(track.position(static_cast<double>(k - 1) / request.steps),
                 track.position(static_cast<double>(k) / request.steps), rays.back());
      sweptEndWithRadius(rays.back().origin, rays.back().target, request.cameraRadius);
    }
    for (int k = 1; k <= request.steps; ++k)
      rays.push_back(
          insideProbe(track.position(static_cast<double>(k) / request.steps), probeTopY));
    for (int k = 1; k <= request.steps; ++k) {
      float camera[3];
      roundToFloat(track.position(static_cast<double>(k) / request.steps), camera);
      for (int i = 0; i < clearanceRayCount(request.cameraRadius); ++i)
        rays.push_back(clearanceRay(camera, i, request.cameraRadius));
    }
  }
  return rays;
}

}  // namespace cinetrack::bench
