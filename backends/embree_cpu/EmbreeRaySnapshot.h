/* SPDX-License-Identifier: MIT */
#pragma once
// The Embree backend's snapshots: how a batch of rays is traced through the static scene
// and the dynamic instances under the tie rule (README.md, "Where surfaces meet").
// Internal to this folder.

#include <memory>
#include <vector>

#include "backends/embree_cpu/EmbreeDevice.h"
#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

// The static scene's two triangle geometries (sdk/ray/TieFreeTriangles.h): the tie-prone
// triangles, whose candidates the tie rule's filter sees, and the tie-free ones, traced as
// a closest-hit query.
constexpr unsigned kTieProneGeometry = 0;
constexpr unsigned kTieFreeGeometry = 1;

// The static triangles in one scene of two geometries, split by
// sdk/ray/TieFreeTriangles.h.
struct StaticScenes {
  SharedScene scene;
  // Per tie-free triangle (Embree's primID in kTieFreeGeometry), the height of each corner
  // over the opposite edge: barycentric weight times height is the hit's distance to it.
  std::vector<float> edgeHeights;

  // Whether a hit at barycentrics (u, v) lies within kTieFreeEdgeBand of an edge.
  bool nearEdge(unsigned primID, float u, float v) const;
};
using StaticScenesPtr = std::shared_ptr<const StaticScenes>;

// The tie rule's intersection filter, and the user pointer every geometry that carries it
// must carry too.
void applyTieRule(const RTCFilterFunctionNArguments* args);
void* filteredGeometryMarker();

// A snapshot tracing the static scenes (may be null), then the top scene of dynamic
// instances (may be null); instanced holds the mesh scenes the top scene instances.
RaySnapshotPtr makeEmbreeRaySnapshot(std::shared_ptr<EmbreeDevice> device,
                                     StaticScenesPtr staticScenes, SharedScene dynamicScene,
                                     std::vector<SharedScene> instanced, EmbreeTraceMode mode);

}  // namespace cinetrack
