/* SPDX-License-Identifier: MIT */
#pragma once
// The static instances of a ray backend baked into one world-space triangle set and split
// by the tie-free marking (sdk/ray/TieFreeTriangles.h): Embree builds its static scene
// from the split lists, Vulkan splits each instance by the per-triangle flags, so both
// backends trace the same triangles under the same split.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayTypes.h"
#include "sdk/ray/TieFreeTriangles.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

// One static occluder: its mesh (alive for the call) and where it stands.
struct StaticInstance {
  const MeshData* mesh = nullptr;
  Mat4 transform = Mat4::Identity();
};

struct StaticTriangles {
  // Every instance's vertices in world space, instance after instance in the order given,
  // in double (what the marking reads; backends round them to float).
  std::vector<double> vertices;
  // Index triples into vertices, instance after instance, each in its mesh's order, wound
  // counter-clockwise seen from the physical outside (a mirrored instance's triangles
  // have two corners swapped).
  std::vector<uint32_t> indices;
  // The marking, one flag per triangle of indices (1: tie-free).
  std::vector<uint8_t> tieFree;
  // Where each instance's vertices and triangles start.
  std::vector<uint32_t> instanceFirstVertex;
  std::vector<uint32_t> instanceFirstTriangle;

  size_t vertexCount() const { return vertices.size() / 3; }
  size_t triangleCount() const { return indices.size() / 3; }
  bool empty() const { return indices.empty(); }
};

// Bakes instances (in the order given) into out; the marking runs on pool's tasks when
// there is a pool. OutOfMemory, with out left as it was, when the vertices do not fit
// 32-bit indices.
Status bakeStaticTriangles(const std::vector<StaticInstance>& instances, WorkerPool* pool,
                           StaticTriangles& out);

// The index triples of the tie-free triangles (tieFree) or of the rest, in baked order.
// With heights, appends each one's cornerHeights there: a hit's barycentric weight of a
// corner times its height is the hit's distance to the opposite edge.
std::vector<uint32_t> splitTriangles(const StaticTriangles& baked, bool tieFree,
                                     std::vector<float>* heights = nullptr);

// The height of each corner of the triangle (a, b, c) of positions (xyz) over the
// opposite edge, in that corner order.
std::array<float, 3> cornerHeights(const double* positions, uint32_t a, uint32_t b, uint32_t c);

// Whether a hit at barycentrics (u, v) on a triangle with these corner heights lies within
// kTieFreeEdgeBand of one of its edges; the GPU shader makes the same test in float.
// Inline: Embree asks it per packet lane.
inline bool withinTieFreeEdgeBand(const float* heights, float u, float v) {
  const float closest = std::min({(1.0f - u - v) * heights[0], u * heights[1], v * heights[2]});
  return !(closest >= static_cast<float>(kTieFreeEdgeBand));
}

}  // namespace cinetrack
