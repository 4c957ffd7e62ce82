// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanRayBackend.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <mutex>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "sdk/ray/SurfaceTies.h"
#include "shaders/ShaderBindings.h"

namespace cinetrack {
namespace {

static_assert(sizeof(RayQuery) == CT_FLOATS_PER_RAY * sizeof(float),
              "the shader reads RayQuery as CT_FLOATS_PER_RAY floats");
static_assert(static_cast<int>(RayClass::Visible) == CT_RAY_CLASS_VISIBLE &&
                  static_cast<int>(RayClass::Occluded) == CT_RAY_CLASS_OCCLUDED &&
                  static_cast<int>(RayClass::Collided) == CT_RAY_CLASS_COLLIDED,
              "shader class values must be RayClass's");
static_assert(kSurfaceTieEpsilon == static_cast<float>(CT_SURFACE_TIE_EPSILON),
              "the shaders' tie window must be the CPU backends'");

// Rays per launch even where the device would allow more: 2 M rays are 48 MB of rays
// and 8 MB of classes held by each idle workspace, and one launch of them is long enough
// that the fixed per-launch cost (docs/BENCHMARKS.md) does not show.
constexpr size_t kDefaultMaxRaysPerLaunch = size_t(1) << 21;
// Per launch dimension; the notes in docs measured 65535 as the safe common limit.
constexpr uint32_t kMaxLaunchDimension = 65535;
// Refits degrade the top-level tree as instances wander; a rebuild after this many in a
// row keeps tracing speed from drifting.
constexpr int kMaxConsecutiveRefits = 16;

// An acceleration structure and the buffer holding it.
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
  auto barrier = vulkanStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
  barrier.srcAccessMask = VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR;
  barrier.dstAccessMask = VK_ACCESS_ACCELERATION_STRUCTURE_READ_BIT_KHR |
                          VK_ACCESS_ACCELERATION_STRUCTURE_WRITE_BIT_KHR;
  fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR,
                          VK_PIPELINE_STAGE_ACCELERATION_STRUCTURE_BUILD_BIT_KHR |
                              VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR |
                              VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                          0, 1, &barrier, 0, nullptr, 0, nullptr);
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

// The mesh's index triples reordered along a Morton curve of their centroids. lavapipe's
// builder keeps the input order, so spatially close triangles must come close in the
// input for a usable tree (2-8 times faster tracing); real drivers sort anyway.
std::vector<uint32_t> mortonOrderedIndices(const MeshData& mesh) {
  const size_t triangles = mesh.triangleCount();
  std::vector<std::array<float, 3>> centroids(triangles);
  std::array<float, 3> lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::max()};
  std::array<float, 3> hi{-lo[0], -lo[1], -lo[2]};
  for (size_t t = 0; t < triangles; ++t)
    for (int axis = 0; axis < 3; ++axis) {
      float sum = 0;
      for (int corner = 0; corner < 3; ++corner)
        sum += mesh.positions[3 * mesh.indices[3 * t + corner] + axis];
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
  std::vector<uint32_t> order(triangles);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return codes[a] < codes[b]; });
  std::vector<uint32_t> out(3 * triangles);
  for (size_t k = 0; k < triangles; ++k)
    for (int corner = 0; corner < 3; ++corner)
      out[3 * k + corner] = mesh.indices[3 * order[k] + corner];
  return out;
}

Result<SharedAccelerationStructure> buildBottomLevel(const std::shared_ptr<VulkanContext>& context,
                                                     const MeshData& mesh) {
  const std::vector<uint32_t> indices = mortonOrderedIndices(mesh);
  auto vertexBuffer =
      uploadBuildInput(context, mesh.positions.data(), mesh.positions.size() * sizeof(float));
  if (!vertexBuffer) return vertexBuffer.status();
  auto indexBuffer = uploadBuildInput(context, indices.data(), indices.size() * sizeof(uint32_t));
  if (!indexBuffer) return indexBuffer.status();

  auto geometry = vulkanStruct<VkAccelerationStructureGeometryKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_KHR);
  geometry.geometryType = VK_GEOMETRY_TYPE_TRIANGLES_KHR;
  // Opaque: no any-hit shader, the closest hit decides.
  geometry.flags = VK_GEOMETRY_OPAQUE_BIT_KHR;
  auto& triangles = geometry.geometry.triangles;
  triangles = vulkanStruct<VkAccelerationStructureGeometryTrianglesDataKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_GEOMETRY_TRIANGLES_DATA_KHR);
  triangles.vertexFormat = VK_FORMAT_R32G32B32_SFLOAT;
  triangles.vertexData.deviceAddress = vertexBuffer.value()->deviceAddress();
  triangles.vertexStride = 3 * sizeof(float);
  triangles.maxVertex = static_cast<uint32_t>(mesh.vertexCount() - 1);
  triangles.indexType = VK_INDEX_TYPE_UINT32;
  triangles.indexData.deviceAddress = indexBuffer.value()->deviceAddress();

  auto build = vulkanStruct<VkAccelerationStructureBuildGeometryInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR);
  build.type = VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR;
  build.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR;
  build.mode = VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
  build.geometryCount = 1;
  build.pGeometries = &geometry;
  const uint32_t primitiveCount = static_cast<uint32_t>(mesh.triangleCount());
  auto sizes = vulkanStruct<VkAccelerationStructureBuildSizesInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR);
  context->fn().vkGetAccelerationStructureBuildSizesKHR(
      context->device(), VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &build, &primitiveCount,
      &sizes);

  auto as = createAccelerationStructure(context, VK_ACCELERATION_STRUCTURE_TYPE_BOTTOM_LEVEL_KHR,
                                        sizes.accelerationStructureSize);
  if (!as) return as.status();
  VkDeviceAddress scratchAddress = 0;
  auto scratch = createScratch(context, sizes.buildScratchSize, scratchAddress);
  if (!scratch) return scratch.status();
  build.dstAccelerationStructure = as.value()->handle;
  build.scratchData.deviceAddress = scratchAddress;
  VkAccelerationStructureBuildRangeInfoKHR range{primitiveCount, 0, 0, 0};
  const VkAccelerationStructureBuildRangeInfoKHR* ranges = &range;
  const VulkanFunctions& fn = context->fn();
  if (Status s = context->submitAndWait(
          [&](VkCommandBuffer cmd) {
            fn.vkCmdBuildAccelerationStructuresKHR(cmd, 1, &build, &ranges);
            barrierAfterBuild(fn, cmd);
          },
          "build bottom-level structure");
      !s)
    return s;
  // The inputs and scratch go now: the built structure no longer needs them.
  return SharedAccelerationStructure(std::move(as).value());
}

// ---- The classification pipeline ----------------------------------------------------------

// Buffers and a descriptor set for one classify launch at a time; reused across calls.
struct Workspace {
  std::shared_ptr<VulkanContext> context;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::unique_ptr<VulkanBuffer> rays;
  std::unique_ptr<VulkanBuffer> classes;
  size_t capacity = 0;

  ~Workspace() {
    if (pool) context->fn().vkDestroyDescriptorPool(context->device(), pool, nullptr);
  }
};

class ClassifyPipeline {
 public:
  static Result<std::shared_ptr<ClassifyPipeline>> create(std::shared_ptr<VulkanContext> context);
  ~ClassifyPipeline();

  Status classify(VkAccelerationStructureKHR tlas, const RayQuery* rays, size_t count,
                  float epsilon, RayClass* classes, size_t maxRaysPerLaunch) const;
  size_t deviceMaxRaysPerLaunch() const;

 private:
  ClassifyPipeline() = default;
  Status initialise();
  Result<std::unique_ptr<Workspace>> acquire(size_t rays) const;
  void release(std::unique_ptr<Workspace> workspace) const;
  Status launch(Workspace& workspace, VkAccelerationStructureKHR tlas, const RayQuery* rays,
                size_t count, float epsilon, RayClass* classes) const;

  std::shared_ptr<VulkanContext> context_;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::unique_ptr<VulkanBuffer> sbt_;
  VkStridedDeviceAddressRegionKHR raygenRegion_{};
  VkStridedDeviceAddressRegionKHR missRegion_{};
  VkStridedDeviceAddressRegionKHR hitRegion_{};
  VkStridedDeviceAddressRegionKHR callableRegion_{};

  mutable std::mutex idleMutex_;
  mutable std::vector<std::unique_ptr<Workspace>> idle_;
};

Result<std::shared_ptr<ClassifyPipeline>> ClassifyPipeline::create(
    std::shared_ptr<VulkanContext> context) {
  std::shared_ptr<ClassifyPipeline> pipeline(new ClassifyPipeline());
  pipeline->context_ = std::move(context);
  if (Status s = pipeline->initialise(); !s) return s;
  return pipeline;
}

ClassifyPipeline::~ClassifyPipeline() {
  idle_.clear();
  const VulkanFunctions& fn = context_->fn();
  if (pipeline_) fn.vkDestroyPipeline(context_->device(), pipeline_, nullptr);
  if (layout_) fn.vkDestroyPipelineLayout(context_->device(), layout_, nullptr);
  if (setLayout_) fn.vkDestroyDescriptorSetLayout(context_->device(), setLayout_, nullptr);
}

Status ClassifyPipeline::initialise() {
  VulkanContext& ctx = *context_;
  const VulkanFunctions& fn = ctx.fn();
  const VkDevice device = ctx.device();

  std::array<VkDescriptorSetLayoutBinding, 3> bindings{};
  bindings[0] = {CT_CLASSIFY_BINDING_TLAS, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1,
                 VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr};
  bindings[1] = {CT_CLASSIFY_BINDING_RAYS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                 VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr};
  bindings[2] = {CT_CLASSIFY_BINDING_CLASSES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
                 VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr};
  auto setInfo = vulkanStruct<VkDescriptorSetLayoutCreateInfo>(
      VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
  setInfo.bindingCount = static_cast<uint32_t>(bindings.size());
  setInfo.pBindings = bindings.data();
  if (VkResult r = fn.vkCreateDescriptorSetLayout(device, &setInfo, nullptr, &setLayout_);
      r != VK_SUCCESS) {
    setLayout_ = VK_NULL_HANDLE;
    return ctx.statusOf(r, "create descriptor set layout");
  }
  const VkPushConstantRange push{VK_SHADER_STAGE_RAYGEN_BIT_KHR, 0,
                                 sizeof(shader::ClassifyPushConstants)};
  auto layoutInfo =
      vulkanStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  layoutInfo.setLayoutCount = 1;
  layoutInfo.pSetLayouts = &setLayout_;
  layoutInfo.pushConstantRangeCount = 1;
  layoutInfo.pPushConstantRanges = &push;
  if (VkResult r = fn.vkCreatePipelineLayout(device, &layoutInfo, nullptr, &layout_);
      r != VK_SUCCESS) {
    layout_ = VK_NULL_HANDLE;
    return ctx.statusOf(r, "create pipeline layout");
  }

  const char* names[3] = {"classify.rgen", "classify.rmiss", "classify.rchit"};
  const VkShaderStageFlagBits stages[3] = {VK_SHADER_STAGE_RAYGEN_BIT_KHR,
                                           VK_SHADER_STAGE_MISS_BIT_KHR,
                                           VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR};
  std::array<VkShaderModule, 3> modules{};
  std::array<VkPipelineShaderStageCreateInfo, 3> stageInfos{};
  Status status;
  for (int i = 0; i < 3 && status; ++i) {
    auto module = ctx.createShaderModule(names[i]);
    if (!module) {
      status = module.status();
      break;
    }
    modules[i] = module.value();
    stageInfos[i] = vulkanStruct<VkPipelineShaderStageCreateInfo>(
        VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    stageInfos[i].stage = stages[i];
    stageInfos[i].module = modules[i];
    stageInfos[i].pName = "main";
  }
  if (status) {
    std::array<VkRayTracingShaderGroupCreateInfoKHR, 3> groups{};
    for (uint32_t i = 0; i < 3; ++i) {
      groups[i] = vulkanStruct<VkRayTracingShaderGroupCreateInfoKHR>(
          VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR);
      groups[i].type = i < 2 ? VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR
                             : VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
      groups[i].generalShader = i < 2 ? i : VK_SHADER_UNUSED_KHR;
      groups[i].closestHitShader = i == 2 ? i : VK_SHADER_UNUSED_KHR;
      groups[i].anyHitShader = VK_SHADER_UNUSED_KHR;
      groups[i].intersectionShader = VK_SHADER_UNUSED_KHR;
    }
    auto info = vulkanStruct<VkRayTracingPipelineCreateInfoKHR>(
        VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR);
    info.stageCount = 3;
    info.pStages = stageInfos.data();
    info.groupCount = 3;
    info.pGroups = groups.data();
    info.maxPipelineRayRecursionDepth = 1;  // raygen traces; the hit shaders do not
    info.layout = layout_;
    if (VkResult r = fn.vkCreateRayTracingPipelinesKHR(device, VK_NULL_HANDLE, VK_NULL_HANDLE, 1,
                                                       &info, nullptr, &pipeline_);
        r != VK_SUCCESS) {
      pipeline_ = VK_NULL_HANDLE;
      status = ctx.statusOf(r, "create the classification pipeline");
    }
  }
  for (VkShaderModule m : modules)
    if (m) fn.vkDestroyShaderModule(device, m, nullptr);
  if (!status) return status;

  // Shader binding table: raygen, miss and hit regions, each on the base alignment; the
  // raygen region's size must equal its stride.
  const auto& rt = ctx.rayTracingProperties();
  const VkDeviceSize handleSize = rt.shaderGroupHandleSize;
  const VkDeviceSize baseAlignment = std::max<VkDeviceSize>(1, rt.shaderGroupBaseAlignment);
  const VkDeviceSize stride =
      alignUp(handleSize, std::max<VkDeviceSize>(1, rt.shaderGroupHandleAlignment));
  const VkDeviceSize regionSize = alignUp(stride, baseAlignment);
  std::vector<uint8_t> handles(3 * handleSize);
  if (VkResult r = fn.vkGetRayTracingShaderGroupHandlesKHR(device, pipeline_, 0, 3, handles.size(),
                                                           handles.data());
      r != VK_SUCCESS)
    return ctx.statusOf(r, "get shader group handles");
  // One base alignment of slack, so the table can start aligned whatever the buffer's
  // own address is.
  std::vector<uint8_t> table(3 * regionSize + baseAlignment, 0);
  auto sbt = VulkanBuffer::create(
      context_, table.size(),
      VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
      false);
  if (!sbt) return sbt.status();
  sbt_ = std::move(sbt).value();
  const VkDeviceAddress base = alignUp(sbt_->deviceAddress(), baseAlignment);
  const VkDeviceSize skip = base - sbt_->deviceAddress();
  for (int g = 0; g < 3; ++g)
    std::memcpy(table.data() + skip + g * regionSize, handles.data() + g * handleSize, handleSize);
  if (Status s = sbt_->upload(table.data(), table.size()); !s) return s;
  raygenRegion_ = {base, regionSize, regionSize};
  missRegion_ = {base + regionSize, stride, regionSize};
  hitRegion_ = {base + 2 * regionSize, stride, regionSize};
  callableRegion_ = {0, 0, 0};
  return Status::ok();
}

size_t ClassifyPipeline::deviceMaxRaysPerLaunch() const {
  const VkDeviceSize range = context_->limits().maxStorageBufferRange;
  size_t rays = std::min<size_t>(kDefaultMaxRaysPerLaunch, range / sizeof(RayQuery));
  rays = std::min<size_t>(rays, context_->rayTracingProperties().maxRayDispatchInvocationCount);
  return std::max<size_t>(rays, 1);
}

Result<std::unique_ptr<Workspace>> ClassifyPipeline::acquire(size_t rays) const {
  std::unique_ptr<Workspace> workspace;
  {
    std::lock_guard<std::mutex> lock(idleMutex_);
    if (!idle_.empty()) {
      workspace = std::move(idle_.back());
      idle_.pop_back();
    }
  }
  VulkanContext& ctx = *context_;
  const VulkanFunctions& fn = ctx.fn();
  if (!workspace) {
    workspace = std::make_unique<Workspace>();
    workspace->context = context_;
    std::array<VkDescriptorPoolSize, 2> sizes{
        VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1},
        VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2}};
    auto poolInfo =
        vulkanStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    poolInfo.maxSets = 1;
    poolInfo.poolSizeCount = static_cast<uint32_t>(sizes.size());
    poolInfo.pPoolSizes = sizes.data();
    if (VkResult r = fn.vkCreateDescriptorPool(ctx.device(), &poolInfo, nullptr, &workspace->pool);
        r != VK_SUCCESS) {
      workspace->pool = VK_NULL_HANDLE;
      return ctx.statusOf(r, "classify: create descriptor pool");
    }
    auto allocInfo =
        vulkanStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    allocInfo.descriptorPool = workspace->pool;
    allocInfo.descriptorSetCount = 1;
    allocInfo.pSetLayouts = &setLayout_;
    if (VkResult r = fn.vkAllocateDescriptorSets(ctx.device(), &allocInfo, &workspace->set);
        r != VK_SUCCESS)
      return ctx.statusOf(r, "classify: allocate descriptor set");
  }
  if (workspace->capacity < rays) {
    // Grow to what was asked, at least double, so a stream of growing batches settles.
    const size_t capacity = std::max(rays, 2 * workspace->capacity);
    workspace->rays.reset();
    workspace->classes.reset();
    workspace->capacity = 0;
    auto rayBuffer = VulkanBuffer::create(context_, capacity * sizeof(RayQuery),
                                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    if (!rayBuffer) return rayBuffer.status();
    auto classBuffer = VulkanBuffer::create(context_, capacity * sizeof(uint32_t),
                                            VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
    if (!classBuffer) return classBuffer.status();
    workspace->rays = std::move(rayBuffer).value();
    workspace->classes = std::move(classBuffer).value();
    workspace->capacity = capacity;
  }
  return workspace;
}

void ClassifyPipeline::release(std::unique_ptr<Workspace> workspace) const {
  std::lock_guard<std::mutex> lock(idleMutex_);
  idle_.push_back(std::move(workspace));
}

Status ClassifyPipeline::launch(Workspace& workspace, VkAccelerationStructureKHR tlas,
                                const RayQuery* rays, size_t count, float epsilon,
                                RayClass* classes) const {
  VulkanContext& ctx = *context_;
  const VulkanFunctions& fn = ctx.fn();
  std::memcpy(workspace.rays->map(), rays, count * sizeof(RayQuery));

  auto tlasWrite = vulkanStruct<VkWriteDescriptorSetAccelerationStructureKHR>(
      VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR);
  tlasWrite.accelerationStructureCount = 1;
  tlasWrite.pAccelerationStructures = &tlas;
  const VkDescriptorBufferInfo rayInfo{workspace.rays->handle(), 0, count * sizeof(RayQuery)};
  const VkDescriptorBufferInfo classInfo{workspace.classes->handle(), 0, count * sizeof(uint32_t)};
  std::array<VkWriteDescriptorSet, 3> writes{};
  for (auto& w : writes) {
    w = vulkanStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = workspace.set;
    w.descriptorCount = 1;
  }
  writes[0].pNext = &tlasWrite;
  writes[0].dstBinding = CT_CLASSIFY_BINDING_TLAS;
  writes[0].descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
  writes[1].dstBinding = CT_CLASSIFY_BINDING_RAYS;
  writes[1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  writes[1].pBufferInfo = &rayInfo;
  writes[2].dstBinding = CT_CLASSIFY_BINDING_CLASSES;
  writes[2].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
  writes[2].pBufferInfo = &classInfo;
  fn.vkUpdateDescriptorSets(ctx.device(), static_cast<uint32_t>(writes.size()), writes.data(), 0,
                            nullptr);

  // As square as the per-dimension limit allows: height rows of width rays, the last row
  // partly idle.
  const uint32_t height =
      static_cast<uint32_t>((count + kMaxLaunchDimension - 1) / kMaxLaunchDimension);
  const uint32_t width = static_cast<uint32_t>((count + height - 1) / height);
  shader::ClassifyPushConstants push{static_cast<uint32_t>(count), width, epsilon, 0};

  Status s = ctx.submitAndWait(
      [&](VkCommandBuffer cmd) {
        fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_);
        fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout_, 0, 1,
                                   &workspace.set, 0, nullptr);
        fn.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_RAYGEN_BIT_KHR, 0, sizeof push, &push);
        fn.vkCmdTraceRaysKHR(cmd, &raygenRegion_, &missRegion_, &hitRegion_, &callableRegion_,
                             width, height, 1);
        auto barrier = vulkanStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
                                VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &barrier, 0, nullptr, 0, nullptr);
      },
      "classify rays");
  if (!s) return s;
  const auto* words = static_cast<const uint32_t*>(workspace.classes->map());
  for (size_t i = 0; i < count; ++i) {
    const uint32_t c = words[i];
    classes[i] = c == CT_RAY_CLASS_OCCLUDED   ? RayClass::Occluded
                 : c == CT_RAY_CLASS_COLLIDED ? RayClass::Collided
                                              : RayClass::Visible;
  }
  return Status::ok();
}

Status ClassifyPipeline::classify(VkAccelerationStructureKHR tlas, const RayQuery* rays,
                                  size_t count, float epsilon, RayClass* classes,
                                  size_t maxRaysPerLaunch) const {
  const size_t perLaunch = std::min(count, maxRaysPerLaunch);
  auto workspace = acquire(perLaunch);
  if (!workspace) return workspace.status();
  Status status;
  for (size_t first = 0; first < count && status; first += perLaunch) {
    const size_t n = std::min(perLaunch, count - first);
    status = launch(*workspace.value(), tlas, rays + first, n, epsilon, classes + first);
  }
  release(std::move(workspace).value());
  return status;
}

// What a top-level build needs to know about one occluding instance.
struct TopLevelEntry {
  InstanceId id;
  SharedAccelerationStructure blas;
  Mat4 transform;
};

}  // namespace

// ---- VulkanRaySnapshot ----------------------------------------------------------------------

struct VulkanRaySnapshot::Impl {
  std::shared_ptr<VulkanContext> context;
  std::shared_ptr<const ClassifyPipeline> pipeline;
  SharedAccelerationStructure tlas;
  std::shared_ptr<const VulkanBuffer> instances;
  std::vector<SharedAccelerationStructure> blases;  // every structure tlas instances
  uint32_t instanceCount = 0;
  size_t maxRaysPerLaunch = 1;
};

VulkanRaySnapshot::VulkanRaySnapshot(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VulkanRaySnapshot::~VulkanRaySnapshot() = default;

Status VulkanRaySnapshot::classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                                          RayClass* classes) const {
  if (count == 0) return Status::ok();
  if (impl_->instanceCount == 0) {  // nothing occludes: no need for the GPU
    std::fill(classes, classes + count, RayClass::Visible);
    return Status::ok();
  }
  Status status = impl_->pipeline->classify(impl_->tlas->handle, rays, count, epsilon, classes,
                                            impl_->maxRaysPerLaunch);
  // Launches before the failing one have written real classes: overwrite them too, so
  // a failed batch never mixes real and conservative answers.
  if (!status) std::fill(classes, classes + count, RayClass::Occluded);
  return status;
}

void VulkanRaySnapshot::classify(const RayQuery* rays, size_t count, float epsilon,
                                 RayClass* classes) const {
  (void)classifyChecked(rays, count, epsilon, classes);
}

VkAccelerationStructureKHR VulkanRaySnapshot::tlas() const {
  return impl_->tlas->handle;
}
VkDeviceAddress VulkanRaySnapshot::tlasDeviceAddress() const {
  return impl_->tlas->address;
}
uint32_t VulkanRaySnapshot::instanceCount() const {
  return impl_->instanceCount;
}
std::shared_ptr<VulkanContext> VulkanRaySnapshot::context() const {
  return impl_->context;
}

// ---- VulkanRayBackend -----------------------------------------------------------------------

namespace {

struct MeshEntry {
  MeshDataPtr data;
  SharedAccelerationStructure blas;
};

struct InstanceEntry {
  MeshId mesh = kInvalidId;
  Mat4 transform = Mat4::Identity();
  uint32_t flags = 0;

  bool occludes() const { return (flags & kInstanceNotOccluder) == 0; }
};

}  // namespace

struct VulkanRayBackend::Impl {
  std::shared_ptr<VulkanContext> context;
  std::shared_ptr<const ClassifyPipeline> pipeline;
  std::map<MeshId, MeshEntry> meshes;
  // Ordered by id, so the same edits give the same top-level instance order.
  std::map<InstanceId, InstanceEntry> instances;
  bool dirty = true;
  RaySnapshotPtr lastSnapshot;
  size_t maxRaysPerLaunchOverride = 0;
  uint64_t builds = 0;
  uint64_t refits = 0;
  int consecutiveRefits = 0;
  // The last top-level structure and what it instanced, in order: a commit whose
  // occluders are the same (ids and structures) refits it into a new one.
  SharedAccelerationStructure lastTlas;
  std::vector<std::pair<InstanceId, const AccelerationStructure*>> lastTlasKey;
  VkDeviceSize lastTlasSize = 0;

  Result<RaySnapshotPtr> buildSnapshot();
};

Result<RaySnapshotPtr> VulkanRayBackend::Impl::buildSnapshot() {
  VulkanContext& ctx = *context;
  const VulkanFunctions& fn = ctx.fn();
  std::vector<VkAccelerationStructureInstanceKHR> records;
  std::vector<SharedAccelerationStructure> blases;
  std::vector<std::pair<InstanceId, const AccelerationStructure*>> key;
  for (const auto& [id, instance] : instances) {
    if (!instance.occludes()) continue;
    const SharedAccelerationStructure& blas = meshes.at(instance.mesh).blas;
    VkAccelerationStructureInstanceKHR record{};
    // Row-major 3x4, the transpose of the column-major layout of Mat4.
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c)
        record.transform.matrix[r][c] = static_cast<float>(instance.transform(r, c));
    record.instanceCustomIndex = static_cast<uint32_t>(records.size()) & 0xFFFFFFu;
    record.mask = 0xFF;
    record.instanceShaderBindingTableRecordOffset = 0;
    // No facing flip for mirrors: the hit kind is decided in object space, which is the
    // physical facing (README.md, "Facing").
    record.flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR;
    record.accelerationStructureReference = blas->address;
    records.push_back(record);
    blases.push_back(blas);
    key.emplace_back(id, blas.get());
  }
  const uint32_t count = static_cast<uint32_t>(records.size());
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

  const bool refit =
      lastTlas && key == lastTlasKey && count > 0 && consecutiveRefits < kMaxConsecutiveRefits;
  auto build = vulkanStruct<VkAccelerationStructureBuildGeometryInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_GEOMETRY_INFO_KHR);
  build.type = VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR;
  build.flags = VK_BUILD_ACCELERATION_STRUCTURE_PREFER_FAST_TRACE_BIT_KHR |
                VK_BUILD_ACCELERATION_STRUCTURE_ALLOW_UPDATE_BIT_KHR;
  build.mode = refit ? VK_BUILD_ACCELERATION_STRUCTURE_MODE_UPDATE_KHR
                     : VK_BUILD_ACCELERATION_STRUCTURE_MODE_BUILD_KHR;
  build.geometryCount = 1;
  build.pGeometries = &geometry;
  auto sizes = vulkanStruct<VkAccelerationStructureBuildSizesInfoKHR>(
      VK_STRUCTURE_TYPE_ACCELERATION_STRUCTURE_BUILD_SIZES_INFO_KHR);
  fn.vkGetAccelerationStructureBuildSizesKHR(
      ctx.device(), VK_ACCELERATION_STRUCTURE_BUILD_TYPE_DEVICE_KHR, &build, &count, &sizes);
  // An update writes a new structure from the old one (snapshots never change), which
  // must be as large as the old one was made.
  const VkDeviceSize size = refit ? lastTlasSize : sizes.accelerationStructureSize;
  auto tlas =
      createAccelerationStructure(context, VK_ACCELERATION_STRUCTURE_TYPE_TOP_LEVEL_KHR, size);
  if (!tlas) return tlas.status();
  VkDeviceAddress scratchAddress = 0;
  auto scratch = createScratch(context, refit ? sizes.updateScratchSize : sizes.buildScratchSize,
                               scratchAddress);
  if (!scratch) return scratch.status();
  build.srcAccelerationStructure = refit ? lastTlas->handle : VK_NULL_HANDLE;
  build.dstAccelerationStructure = tlas.value()->handle;
  build.scratchData.deviceAddress = scratchAddress;
  VkAccelerationStructureBuildRangeInfoKHR range{count, 0, 0, 0};
  const VkAccelerationStructureBuildRangeInfoKHR* ranges = &range;
  if (Status s = ctx.submitAndWait(
          [&](VkCommandBuffer cmd) {
            fn.vkCmdBuildAccelerationStructuresKHR(cmd, 1, &build, &ranges);
            barrierAfterBuild(fn, cmd);
          },
          refit ? "refit top-level structure" : "build top-level structure");
      !s)
    return s;

  auto snapshot = std::make_unique<VulkanRaySnapshot::Impl>();
  snapshot->context = context;
  snapshot->pipeline = pipeline;
  snapshot->tlas = tlas.value();
  snapshot->instances = std::move(instanceBuffer).value();
  snapshot->blases = std::move(blases);
  snapshot->instanceCount = count;
  snapshot->maxRaysPerLaunch =
      maxRaysPerLaunchOverride ? maxRaysPerLaunchOverride : pipeline->deviceMaxRaysPerLaunch();

  if (refit) {
    ++refits;
    ++consecutiveRefits;
  } else {
    ++builds;
    consecutiveRefits = 0;
    lastTlasSize = sizes.accelerationStructureSize;
  }
  lastTlas = tlas.value();
  lastTlasKey = std::move(key);
  return RaySnapshotPtr(std::make_shared<VulkanRaySnapshot>(std::move(snapshot)));
}

VulkanRayBackend::VulkanRayBackend(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VulkanRayBackend::~VulkanRayBackend() = default;

Result<std::unique_ptr<VulkanRayBackend>> VulkanRayBackend::create(
    std::shared_ptr<VulkanContext> context) {
  if (!context) return Status(StatusCode::InvalidArgument, "vulkan: no context");
  if (context->isDeviceLost()) return context->deviceLostStatus("create ray backend");
  auto pipeline = ClassifyPipeline::create(context);
  if (!pipeline) return pipeline.status();
  auto impl = std::make_unique<Impl>();
  impl->context = std::move(context);
  impl->pipeline = std::move(pipeline).value();
  return std::unique_ptr<VulkanRayBackend>(new VulkanRayBackend(std::move(impl)));
}

Status VulkanRayBackend::addMesh(MeshId id, MeshDataPtr mesh) {
  // Built now, once: a failure reaches the caller as this add's own Status.
  auto blas = buildBottomLevel(impl_->context, *mesh);
  if (!blas) return blas.status();
  impl_->meshes[id] = MeshEntry{std::move(mesh), std::move(blas).value()};
  impl_->dirty = true;
  return Status::ok();
}

void VulkanRayBackend::removeMesh(MeshId id) {
  // Snapshots that instance the mesh hold their own reference on its structure.
  impl_->meshes.erase(id);
  impl_->dirty = true;
}

Status VulkanRayBackend::addInstance(InstanceId id, MeshId mesh, const Mat4& transform,
                                     uint32_t flags) {
  if (impl_->meshes.find(mesh) == impl_->meshes.end())
    return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this backend");
  impl_->instances[id] = InstanceEntry{mesh, transform, flags};
  impl_->dirty = true;
  return Status::ok();
}

void VulkanRayBackend::setTransform(InstanceId id, const Mat4& transform) {
  auto it = impl_->instances.find(id);
  if (it == impl_->instances.end()) return;
  it->second.transform = transform;
  impl_->dirty = true;
}

void VulkanRayBackend::removeInstance(InstanceId id) {
  if (impl_->instances.erase(id)) impl_->dirty = true;
}

Result<RaySnapshotPtr> VulkanRayBackend::commit() {
  Impl& impl = *impl_;
  if (impl.context->isDeviceLost()) return impl.context->deviceLostStatus("commit");
  if (!impl.dirty && impl.lastSnapshot) return impl.lastSnapshot;
  auto snapshot = impl.buildSnapshot();
  if (!snapshot) return snapshot.status();
  impl.dirty = false;
  impl.lastSnapshot = snapshot.value();
  return snapshot;
}

const std::shared_ptr<VulkanContext>& VulkanRayBackend::context() const {
  return impl_->context;
}
uint64_t VulkanRayBackend::topLevelBuildCount() const {
  return impl_->builds;
}
uint64_t VulkanRayBackend::topLevelRefitCount() const {
  return impl_->refits;
}

void VulkanRayBackend::setMaxRaysPerLaunchForTesting(size_t rays) {
  impl_->maxRaysPerLaunchOverride = rays;
  impl_->dirty = true;
}

}  // namespace cinetrack
