/* SPDX-License-Identifier: MIT */
#pragma once
// The ray backend's acceleration structures: bottom-level structures (of a mesh, or of a
// subset of its triangles) and the top-level structure of a commit, each built by one
// submit (design notes in README.md, "Structures").

#include <memory>
#include <vector>

#include "backends/vulkan_rt/VulkanContext.h"
#include "sdk/core/Status.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack {

// An acceleration structure and the buffer holding it. Holds its context alive.
struct AccelerationStructure {
  std::shared_ptr<VulkanContext> context;
  std::unique_ptr<VulkanBuffer> storage;
  VkAccelerationStructureKHR handle = VK_NULL_HANDLE;
  VkDeviceAddress address = 0;

  ~AccelerationStructure() {
    if (handle) context->fn().vkDestroyAccelerationStructureKHR(context->device(), handle, nullptr);
  }
};
using SharedAccelerationStructure = std::shared_ptr<const AccelerationStructure>;

// Triangles to build a bottom-level structure from: xyz per vertex, three indices per
// triangle, alive for the build.
struct TriangleInput {
  const float* positions = nullptr;
  size_t vertexCount = 0;
  const uint32_t* indices = nullptr;
  size_t triangleCount = 0;
};

// A built bottom-level structure and the input triangle each of its primitives is: a
// ray query's primitive index k is the input's triangle primitiveOrder[k].
struct BottomLevelStructure {
  SharedAccelerationStructure structure;
  std::vector<uint32_t> primitiveOrder;
};

// The triangles in Morton order of their centroids, opaque, built for fast tracing; the
// build inputs and scratch are freed once it is built. At least one triangle.
Result<BottomLevelStructure> buildBottomLevel(const std::shared_ptr<VulkanContext>& context,
                                              const TriangleInput& input);
// The same for a mesh, whose primitive order no caller needs.
Result<SharedAccelerationStructure> buildBottomLevel(const std::shared_ptr<VulkanContext>& context,
                                                     const MeshData& mesh);

// A built top-level structure and the instance buffer it was built from.
struct TopLevelStructure {
  SharedAccelerationStructure structure;
  std::unique_ptr<VulkanBuffer> instances;
  // The size the build asked for: an update from this structure must be as large.
  VkDeviceSize buildSize = 0;
};

// Where a top-level build may start from: a refit (update) of `from` into a new
// structure of `size` bytes. A null `from` is a full build.
struct TopLevelRefit {
  const AccelerationStructure* from = nullptr;
  VkDeviceSize size = 0;
};

// Builds a new top-level structure over `records` (none is a valid, empty structure),
// or refits refit.from into a new one; the structure it refits stays as it was.
Result<TopLevelStructure> buildTopLevel(
    const std::shared_ptr<VulkanContext>& context,
    const std::vector<VkAccelerationStructureInstanceKHR>& records, TopLevelRefit refit);

}  // namespace cinetrack
