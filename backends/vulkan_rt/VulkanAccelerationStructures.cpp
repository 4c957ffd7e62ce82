// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanAccelerationStructures.h"

#include <algorithm>
#include <array>
#include <limits>
#include <numeric>
#include <utility>

namespace cinetrack {
namespace {

Result<std::shared_ptr<AccelerationStructure>> createAccelerationStructure(
    const std::shared_ptr<VulkanContext>& context, VkAccelerationStructureTypeKHR type,
    VkDeviceSize size) {
  auto as = std::make_shared<AccelerationStructure>();
  as->context = context;
  auto storage = VulkanBuffer::create(context, size,
                                      VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_STORAGE_BIT_KHR |
                                          VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                                      false);
  if (!storage) return storage.status();
  as->storage = std::move(storage).value();
  auto info = vulkanStruct<VkAccelerationStructureCreateInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_CREATE_INFO_KHR);
  info.buffer = as->storage->handle();
  info.size = size;
  info.type = type;
  if (VkResult r = context->fn().vkCreateAccelerationStructureKHR(context->device(), &info, nullptr,
                                                                  &as->handle);
      r != VK_SUCCESS) {
    as->handle = VK_NULL_HANDLE;
    return context->statusOf(r, "create acceleration structure");
  }
  auto addressInfo = vulkanStruct<VkAccelerationStructureDeviceAddressInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_DEVICE_ADDRESS_INFO_KHR);
  addressInfo.accelerationStructure = as->handle;
  as->address =
      context->fn().vkGetAccelerationStructureDeviceAddressKHR(context->device(), &addressInfo);
  return as;
}

// A device-local buffer holding `bytes`, for acceleration-structure build inputs.
Result<std::unique_ptr<VulkanBuffer>> uploadBuildInput(
    const std::shared_ptr<VulkanContext>& context, const void* data, VkDeviceSize bytes) {
  auto buffer =
      VulkanBuffer::create(context, bytes,
                           VK_BUFFER_USAGE_ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_BIT_KHR |
                               VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
                           false);
  if (!buffer) return buffer.status();
  if (Status s = buffer.value()->upload(data, bytes); !s) return s;
  return buffer;
}

Result<std::unique_ptr<VulkanBuffer>> createScratch(const std::shared_ptr<VulkanContext>& context,
                                                    VkDeviceSize bytes, VkDeviceAddress& aligned) {
  const VkDeviceSize alignment = std::max<VkDeviceSize>(
      1, context->accelerationStructureProperties().minAccelerationStructureScratchOffsetAlignment);
  auto scratch = VulkanBuffer::create(
      context, bytes + alignment,
      VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT, false);
  if (!scratch) return scratch.status();
  aligned = alignUp(scratch.value()->deviceAddress(), alignment);
  return scratch;
}

void barrierAfterBuild(const VulkanFunctions& fn, VkCommandBuffer cmd) {
  recordMemoryBarrier(fn, cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                      VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR,
                      VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR |
                          VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR |
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                      VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR |
                          VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR);
}

struct BuiltStructure {
  std::shared_ptr<AccelerationStructure> structure;
  VkDeviceSize buildSize = 0;  // what a full build of this geometry asks for
};

// Runs `build` (type, mode, flags and geometry set; an update names its source) into a
// new structure: of the size the build asks for, or for an update of `updateSize`, the
// size the source was made with. The scratch goes once the build is done.
Result<BuiltStructure> runBuild(const std::shared_ptr<VulkanContext>& context,
                                VkAccelerationStructureBuildGeometryInfoKHR& build,
                                uint32_t primitiveCount, VkDeviceSize updateSize,
                                const char* what) {
  const bool update = build.mode == VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR;
  const VulkanFunctions& fn = context->fn();
  auto sizes = vulkanStruct<VkAccelerationStructureBuildSizesInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR);
  fn.vkGetAccelerationStructureBuildSizesKHR(context->device(),
                                             VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR,
                                             &build, &primitiveCount, &sizes);
  auto as = createAccelerationStructure(context, build.type,
                                        update ? updateSize : sizes.accelerationStructureSize);
  if (!as) return as.status();
  VkDeviceAddress scratchAddress = 0;
  auto scratch = createScratch(context, update ? sizes.updateScratchSize : sizes.buildScratchSize,
                               scratchAddress);
  if (!scratch) return scratch.status();
  build.dstAccelerationStructure = as.value()->handle;
  build.scratchData.deviceAddress = scratchAddress;
  VkAccelerationStructureBuildRangeInfoKHR range{primitiveCount, 0, 0, 0};
  const VkAccelerationStructureBuildRangeInfoKHR* ranges = &range;
  if (Status s = context->submitAndWait(
          [&](VkCommandBuffer cmd) {
            fn.vkCmdBuildAccelerationStructuresKHR(cmd, 1, &build, &ranges);
            barrierAfterBuild(fn, cmd);
          },
          what);
      !s)
    return s;
  return BuiltStructure{std::move(as).value(), sizes.accelerationStructureSize};
}

// Spreads the low 10 bits of v so that two zero bits follow each.
uint32_t spreadBits(uint32_t v) {
  v &= 0x3ffu;
  v = (v | (v << 16)) & 0x030000ffu;
  v = (v | (v << 8)) & 0x0300f00fu;
  v = (v | (v << 4)) & 0x030c30c3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

// The Morton code of each triangle's centroid within the centroids' bounding box.
std::vector<uint32_t> centroidMortonCodes(const TriangleInput& input) {
  const size_t triangles = input.triangleCount;
  std::vector<std::array<float, 3>> centroids(triangles);
  std::array<float, 3> lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::max()};
  std::array<float, 3> hi{-lo[0], -lo[1], -lo[2]};
  for (size_t t = 0; t < triangles; ++t)
    for (int axis = 0; axis < 3; ++axis) {
      float sum = 0;
      for (int corner = 0; corner < 3; ++corner)
        sum += input.positions[3 * input.indices[3 * t + corner] + axis];
      centroids[t][axis] = sum / 3.0f;
      lo[axis] = std::min(lo[axis], centroids[t][axis]);
      hi[axis] = std::max(hi[axis], centroids[t][axis]);
    }
  std::vector<uint32_t> codes(triangles);
  for (size_t t = 0; t < triangles; ++t) {
    uint32_t code = 0;
    for (int axis = 0; axis < 3; ++axis) {
      const float extent = hi[axis] - lo[axis];
      const float unit = extent > 0 ? (centroids[t][axis] - lo[axis]) / extent : 0.0f;
      code |= spreadBits(static_cast<uint32_t>(std::min(1023.0f, std::max(0.0f, unit * 1023.0f))))
              << axis;
    }
    codes[t] = code;
  }
  return codes;
}

// The triangles' order along a Morton curve of their centroids. lavapipe's builder keeps
// the input order, so spatially close triangles must come close in the input for a
// usable tree (2-8 times faster tracing); real drivers sort anyway.
std::vector<uint32_t> mortonOrder(const TriangleInput& input) {
  const std::vector<uint32_t> codes = centroidMortonCodes(input);
  std::vector<uint32_t> order(input.triangleCount);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return codes[a] < codes[b]; });
  return order;
}

}  // namespace

Result<BottomLevelStructure> buildBottomLevel(const std::shared_ptr<VulkanContext>& context,
                                              const TriangleInput& input) {
  std::vector<uint32_t> order = mortonOrder(input);
  std::vector<uint32_t> indices(3 * input.triangleCount);
  for (size_t k = 0; k < order.size(); ++k)
    for (int corner = 0; corner < 3; ++corner)
      indices[3 * k + corner] = input.indices[3 * size_t{order[k]} + corner];
  auto vertexBuffer =
      uploadBuildInput(context, input.positions, 3 * input.vertexCount * sizeof(float));
  if (!vertexBuffer) return vertexBuffer.status();
  auto indexBuffer = uploadBuildInput(context, indices.data(), indices.size() * sizeof(uint32_t));
  if (!indexBuffer) return indexBuffer.status();

  auto geometry = vulkanStruct<VkAccelerationStructureGeometryKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR);
  geometry.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
  // Opaque; the instances that the tie rule's ray query must see candidate by candidate
  // are flagged to force non-opaque (VulkanRayBackend.cpp, shaders/surface_ties.glsl).
  geometry.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
  auto& triangles = geometry.geometry.triangles;
  triangles = vulkanStruct<VkAccelerationStructureGeometryTrianglesDataKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR);
  triangles.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;
  triangles.vertexData.deviceAddress = vertexBuffer.value()->deviceAddress();
  triangles.vertexStride = 3 * sizeof(float);
  triangles.maxVertex = static_cast<uint32_t>(input.vertexCount - 1);
  triangles.indexType = VK_INDEX_TYPE_UINT32;
  triangles.indexData.deviceAddress = indexBuffer.value()->deviceAddress();

  auto build = vulkanStruct<VkAccelerationStructureBuildGeometryInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR);
  build.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
  build.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
  build.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
  build.geometryCount = 1;
  build.pGeometries = &geometry;
  auto built = runBuild(context, build, static_cast<uint32_t>(input.triangleCount), 0,
                        "build bottom-level structure");
  if (!built) return built.status();
  // The inputs go now: the built structure no longer needs them.
  return BottomLevelStructure{SharedAccelerationStructure(std::move(built.value().structure)),
                              std::move(order)};
}

Result<SharedAccelerationStructure> buildBottomLevel(const std::shared_ptr<VulkanContext>& context,
                                                     const MeshData& mesh) {
  auto built = buildBottomLevel(context, TriangleInput{mesh.positions.data(), mesh.vertexCount(),
                                                       mesh.indices.data(), mesh.triangleCount()});
  if (!built) return built.status();
  return std::move(built.value().structure);
}

Result<TopLevelStructure> buildTopLevel(
    const std::shared_ptr<VulkanContext>& context,
    const std::vector<VkAccelerationStructureInstanceKHR>& records, TopLevelRefit refit) {
  // Never an empty buffer: the build input must have a valid address even for none.
  std::vector<VkAccelerationStructureInstanceKHR> upload = records;
  if (upload.empty()) upload.push_back(VkAccelerationStructureInstanceKHR{});
  auto instanceBuffer = uploadBuildInput(context, upload.data(), upload.size() * sizeof(upload[0]));
  if (!instanceBuffer) return instanceBuffer.status();

  auto geometry = vulkanStruct<VkAccelerationStructureGeometryKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR);
  geometry.geometryType = VK_GEOMETRY_TYPE_INSTANCES_KHR;
  geometry.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
  geometry.geometry.instances = vulkanStruct<VkAccelerationStructureGeometryInstancesDataKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_INSTANCES_DATA_KHR);
  geometry.geometry.instances.arrayOfPointers = VK_FALSE;
  geometry.geometry.instances.data.deviceAddress = instanceBuffer.value()->deviceAddress();

  auto build = vulkanStruct<VkAccelerationStructureBuildGeometryInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR);
  build.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
  build.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR |
                VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_UPDATE_BIT_KHR;
  build.mode = refit.from ? VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR
                          : VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
  build.geometryCount = 1;
  build.pGeometries = &geometry;
  build.srcAccelerationStructure = refit.from ? refit.from->handle : VK_NULL_HANDLE;
  auto built = runBuild(context, build, static_cast<uint32_t>(records.size()), refit.size,
                        refit.from ? "refit top-level structure" : "build top-level structure");
  if (!built) return built.status();
  return TopLevelStructure{std::move(built.value().structure), std::move(instanceBuffer).value(),
                           built.value().buildSize};
}

}  // namespace cinetrack
