/* SPDX-License-Identifier: MIT */
#pragma once
// The static occluders of a Vulkan commit as top-level instances under the tie rule's
// split (sdk/ray/StaticTriangles.h; README.md, "Structures"). Each static instance keeps
// its own transform over an object-space structure: its mesh's structure when all its
// triangles are on one side of the split, else two structures of its mesh's triangles,
// the tie-free ones and the rest, which every static instance of that mesh with the same
// split shares. The tie-free parts are traced opaque, and their triangles' edge heights
// (world metres, in each structure's primitive order) fill one storage buffer. Internal to
// this folder.

#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "backends/vulkan_rt/VulkanAccelerationStructures.h"
#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayTypes.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

// A mesh's structure, the mesh triangle each of its primitives is, and the mesh's
// object-space bounds.
struct MeshStructure {
  MeshId id = kInvalidId;
  MeshDataPtr data;
  SharedAccelerationStructure blas;
  std::vector<uint32_t> primitiveOrder;
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
};

// One static occluder to place.
struct StaticPlacement {
  const MeshStructure* mesh = nullptr;
  Mat4 transform = Mat4::Identity();
};

// One top-level instance of the static occluders.
struct StaticPart {
  SharedAccelerationStructure blas;
  Mat4 transform = Mat4::Identity();
  bool tieFree = false;        // traced opaque; its heights start at heightsOffset
  uint32_t heightsOffset = 0;  // in triangles, into StaticOccluders::tieFreeEdges
};

// The subset structures of one mesh under one split, kept from bake to bake.
struct SplitStructures {
  BottomLevelStructure tieProne;
  BottomLevelStructure tieFree;
};
using SplitStructureCache = std::map<std::pair<MeshId, std::vector<uint8_t>>, SplitStructures>;

struct StaticOccluders {
  std::vector<StaticPart> parts;
  std::shared_ptr<const VulkanBuffer> tieFreeEdges;  // null when no part is tie-free
  size_t tieFreeTriangles = 0;
};

// Most triangles the tie-free parts may hold together: their heights offsets share the
// instance's 24-bit custom index (shaders/ShaderBindings.h). Parts beyond it are traced
// as tie-prone, which the rule allows (only slower).
constexpr uint32_t kMaxTieFreeHeightsOffset = 0xFFFFFFu;

// Bakes placements (in the order given) and returns their parts; the marking runs on
// pool's tasks when there is a pool. cache gives the split structures already built and
// is left holding those this bake uses.
Result<std::shared_ptr<const StaticOccluders>> buildStaticOccluders(
    const std::shared_ptr<VulkanContext>& context, const std::vector<StaticPlacement>& placements,
    WorkerPool* pool, SplitStructureCache& cache);

}  // namespace cinetrack
