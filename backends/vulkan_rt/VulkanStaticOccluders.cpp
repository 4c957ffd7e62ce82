// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanStaticOccluders.h"

#include <algorithm>
#include <array>
#include <string>

#include "sdk/ray/StaticTriangles.h"

namespace cinetrack {
namespace {

// The structure of the mesh triangles whose flag is `want`, in object space; its primitive
// order names mesh triangles.
Result<BottomLevelStructure> buildSubset(const std::shared_ptr<VulkanContext>& context,
                                         const MeshData& mesh, const uint8_t* flags, uint8_t want) {
  std::vector<uint32_t> members;
  std::vector<uint32_t> indices;
  for (uint32_t t = 0; t < mesh.triangleCount(); ++t) {
    if (flags[t] != want) continue;
    members.push_back(t);
    indices.insert(indices.end(), mesh.indices.begin() + 3 * t, mesh.indices.begin() + 3 * t + 3);
  }
  auto built = buildBottomLevel(context, TriangleInput{mesh.positions.data(), mesh.vertexCount(),
                                                       indices.data(), members.size()});
  if (!built) return built.status();
  for (uint32_t& k : built.value().primitiveOrder) k = members[k];
  return built;
}

// The split structures of placement's mesh under flags: from this bake, the last one's,
// or built now.
Result<const SplitStructures*> splitStructures(const std::shared_ptr<VulkanContext>& context,
                                               const MeshStructure& mesh, const uint8_t* flags,
                                               SplitStructureCache& previous,
                                               SplitStructureCache& used) {
  auto key =
      std::make_pair(mesh.id, std::vector<uint8_t>(flags, flags + mesh.data->triangleCount()));
  if (auto it = used.find(key); it != used.end()) return &it->second;
  if (auto it = previous.find(key); it != previous.end())
    return &used.emplace(key, it->second).first->second;  // a copy: a failed bake keeps all
  auto prone = buildSubset(context, *mesh.data, flags, 0);
  if (!prone) return prone.status();
  auto free = buildSubset(context, *mesh.data, flags, 1);
  if (!free) return free.status();
  SplitStructures split{std::move(prone).value(), std::move(free).value()};
  return &used.emplace(std::move(key), std::move(split)).first->second;
}

}  // namespace

Result<std::shared_ptr<const StaticOccluders>> buildStaticOccluders(
    const std::shared_ptr<VulkanContext>& context, const std::vector<StaticPlacement>& placements,
    WorkerPool* pool, SplitStructureCache& cache) {
  std::vector<StaticInstance> instances;
  for (const StaticPlacement& p : placements)
    instances.push_back({p.mesh->data.get(), p.transform});
  StaticTriangles baked;
  if (Status s = bakeStaticTriangles(instances, pool, baked); !s)
    return Status(s.code(), "vulkan: " + s.message());

  auto out = std::make_shared<StaticOccluders>();
  SplitStructureCache used;
  std::vector<float> heights;  // 3 per tie-free part's primitive
  for (size_t i = 0; i < placements.size(); ++i) {
    const MeshStructure& mesh = *placements[i].mesh;
    const uint8_t* flags = &baked.tieFree[baked.instanceFirstTriangle[i]];
    const uint32_t firstVertex = baked.instanceFirstVertex[i];
    auto addPart = [&](const SharedAccelerationStructure& blas,
                       const std::vector<uint32_t>* order) {
      StaticPart part{blas, placements[i].transform, false, 0};
      const size_t offset = heights.size() / 3;
      if (order && offset + order->size() <= kMaxTieFreeHeightsOffset) {
        part.tieFree = true;
        part.heightsOffset = static_cast<uint32_t>(offset);
        for (uint32_t t : *order) {
          const uint32_t* corner = &mesh.data->indices[3 * size_t{t}];
          const std::array<float, 3> h =
              cornerHeights(baked.vertices.data(), firstVertex + corner[0], firstVertex + corner[1],
                            firstVertex + corner[2]);
          heights.insert(heights.end(), h.begin(), h.end());
        }
      }
      out->parts.push_back(std::move(part));
    };
    const size_t triangles = mesh.data->triangleCount();
    const size_t tieFree = static_cast<size_t>(std::count(flags, flags + triangles, uint8_t{1}));
    if (tieFree == 0 || tieFree == triangles) {
      addPart(mesh.blas, tieFree ? &mesh.primitiveOrder : nullptr);
      continue;
    }
    auto split = splitStructures(context, mesh, flags, cache, used);
    if (!split) return split.status();
    addPart(split.value()->tieProne.structure, nullptr);
    addPart(split.value()->tieFree.structure, &split.value()->tieFree.primitiveOrder);
  }
  if (!heights.empty()) {
    const VkDeviceSize bytes = heights.size() * sizeof(float);
    auto buffer = VulkanBuffer::create(context, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
    if (!buffer) return buffer.status();
    if (Status s = buffer.value()->upload(heights.data(), bytes); !s) return s;
    out->tieFreeEdges = std::move(buffer).value();
    out->tieFreeTriangles = heights.size() / 3;
  }
  cache = std::move(used);
  return std::shared_ptr<const StaticOccluders>(std::move(out));
}

}  // namespace cinetrack
