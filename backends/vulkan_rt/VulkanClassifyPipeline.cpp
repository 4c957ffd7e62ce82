// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanClassifyPipeline.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <utility>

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

}  // namespace

Result<std::shared_ptr<ClassifyPipeline>> ClassifyPipeline::create(
    std::shared_ptr<VulkanContext> context) {
  std::shared_ptr<ClassifyPipeline> pipeline(new ClassifyPipeline());
  pipeline->context_ = std::move(context);
  if (Status s = pipeline->initialise(); !s) return s;
  return pipeline;
}

ClassifyPipeline::~ClassifyPipeline() {
  idle_.clear();
  pipeline_.reset();
  const VulkanFunctions& fn = context_->fn();
  if (layout_) fn.vkDestroyPipelineLayout(context_->device(), layout_, nullptr);
  if (setLayout_) fn.vkDestroyDescriptorSetLayout(context_->device(), setLayout_, nullptr);
}

Status ClassifyPipeline::initialise() {
  const std::array<VkDescriptorSetLayoutBinding, 5> bindings{{
      {CT_CLASSIFY_BINDING_TLAS, VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1,
       VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr},
      {CT_CLASSIFY_BINDING_RAYS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
       VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr},
      {CT_CLASSIFY_BINDING_CLASSES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
       VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr},
      {CT_CLASSIFY_BINDING_TIE_FREE_EDGES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
       VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr},
      {CT_CLASSIFY_BINDING_MOVER_BOUNDS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1,
       VK_SHADER_STAGE_RAYGEN_BIT_KHR, nullptr},
  }};
  auto setLayout =
      createDescriptorSetLayout(*context_, bindings.data(), static_cast<uint32_t>(bindings.size()));
  if (!setLayout) return setLayout.status();
  setLayout_ = setLayout.value();
  auto layout = createPipelineLayout(*context_, setLayout_, VK_SHADER_STAGE_RAYGEN_BIT_KHR,
                                     sizeof(shader::ClassifyPushConstants));
  if (!layout) return layout.status();
  layout_ = layout.value();
  auto pipeline =
      VulkanRaygenPipeline::create(context_, layout_, "classify.rgen", "classification");
  if (!pipeline) return pipeline.status();
  pipeline_ = std::move(pipeline).value();
  return Status::ok();
}

size_t ClassifyPipeline::deviceMaxRaysPerLaunch() const {
  const VkDeviceSize range = context_->limits().maxStorageBufferRange;
  size_t rays = std::min<size_t>(kDefaultMaxRaysPerLaunch, range / sizeof(RayQuery));
  rays = std::min<size_t>(rays, context_->rayTracingProperties().maxRayDispatchInvocationCount);
  return std::max<size_t>(rays, 1);
}

Result<std::unique_ptr<ClassifyWorkspace>> ClassifyPipeline::createWorkspace() const {
  auto workspace = std::make_unique<ClassifyWorkspace>();
  workspace->context = context_;
  const std::array<VkDescriptorPoolSize, 2> sizes{
      VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, 1},
      VkDescriptorPoolSize{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 4}};
  auto pool = createDescriptorPool(*context_, 1, sizes.data(), static_cast<uint32_t>(sizes.size()));
  if (!pool) return pool.status();
  workspace->pool = pool.value();
  if (Status s = allocateDescriptorSets(*context_, workspace->pool, setLayout_, 1, &workspace->set);
      !s)
    return s;
  return workspace;
}

Status ClassifyPipeline::growWorkspace(ClassifyWorkspace& workspace, size_t rays) const {
  if (workspace.capacity >= rays) return Status::ok();
  // Grow to what was asked, at least double, so a stream of growing batches settles.
  const size_t capacity = std::max(rays, 2 * workspace.capacity);
  workspace.rays.reset();
  workspace.classes.reset();
  workspace.capacity = 0;
  auto rayBuffer = VulkanBuffer::create(context_, capacity * sizeof(RayQuery),
                                        VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  if (!rayBuffer) return rayBuffer.status();
  auto classBuffer = VulkanBuffer::create(context_, capacity * sizeof(uint32_t),
                                          VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, true);
  if (!classBuffer) return classBuffer.status();
  workspace.rays = std::move(rayBuffer).value();
  workspace.classes = std::move(classBuffer).value();
  workspace.capacity = capacity;
  return Status::ok();
}

Result<std::unique_ptr<ClassifyWorkspace>> ClassifyPipeline::acquire(size_t rays) const {
  std::unique_ptr<ClassifyWorkspace> workspace;
  {
    std::lock_guard<std::mutex> lock(idleMutex_);
    if (!idle_.empty()) {
      workspace = std::move(idle_.back());
      idle_.pop_back();
    }
  }
  if (!workspace) {
    auto created = createWorkspace();
    if (!created) return created.status();
    workspace = std::move(created).value();
  }
  if (Status s = growWorkspace(*workspace, rays); !s) return s;
  return workspace;
}

void ClassifyPipeline::release(std::unique_ptr<ClassifyWorkspace> workspace) const {
  std::lock_guard<std::mutex> lock(idleMutex_);
  idle_.push_back(std::move(workspace));
}

void ClassifyPipeline::writeDescriptors(const ClassifyWorkspace& workspace,
                                        const TracedScene& scene, size_t count) const {
  auto tlasWrite = vulkanStruct<VkWriteDescriptorSetAccelerationStructureKHR>(
      VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR);
  tlasWrite.accelerationStructureCount = 1;
  tlasWrite.pAccelerationStructures = &scene.tlas;
  // Every binding but the structure is a storage buffer.
  const std::array<std::pair<uint32_t, VkDescriptorBufferInfo>, 4> buffers{{
      {CT_CLASSIFY_BINDING_RAYS, {workspace.rays->handle(), 0, count * sizeof(RayQuery)}},
      {CT_CLASSIFY_BINDING_CLASSES, {workspace.classes->handle(), 0, count * sizeof(uint32_t)}},
      {CT_CLASSIFY_BINDING_TIE_FREE_EDGES, {scene.tieFreeEdges, 0, VK_WHOLE_SIZE}},
      {CT_CLASSIFY_BINDING_MOVER_BOUNDS, {scene.moverBounds, 0, VK_WHOLE_SIZE}},
  }};
  std::array<VkWriteDescriptorSet, 1 + buffers.size()> writes{};
  for (auto& w : writes) {
    w = vulkanStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = workspace.set;
    w.descriptorCount = 1;
  }
  writes[0].pNext = &tlasWrite;
  writes[0].dstBinding = CT_CLASSIFY_BINDING_TLAS;
  writes[0].descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
  for (size_t i = 0; i < buffers.size(); ++i) {
    writes[i + 1].dstBinding = buffers[i].first;
    writes[i + 1].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i + 1].pBufferInfo = &buffers[i].second;
  }
  context_->fn().vkUpdateDescriptorSets(context_->device(), static_cast<uint32_t>(writes.size()),
                                        writes.data(), 0, nullptr);
}

Status ClassifyPipeline::launch(ClassifyWorkspace& workspace, const TracedScene& scene,
                                const RayQuery* rays, size_t count, float epsilon,
                                RayClass* classes) const {
  VulkanContext& ctx = *context_;
  const VulkanFunctions& fn = ctx.fn();
  std::memcpy(workspace.rays->map(), rays, count * sizeof(RayQuery));
  writeDescriptors(workspace, scene, count);

  // As square as the per-dimension limit allows: height rows of width rays, the last row
  // partly idle.
  const uint32_t height =
      static_cast<uint32_t>((count + kMaxLaunchDimension - 1) / kMaxLaunchDimension);
  const uint32_t width = static_cast<uint32_t>((count + height - 1) / height);
  shader::ClassifyPushConstants push{static_cast<uint32_t>(count), width, epsilon, 0};

  Status s = ctx.submitAndWait(
      [&](VkCommandBuffer cmd) {
        fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipeline_->handle());
        fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, layout_, 0, 1,
                                   &workspace.set, 0, nullptr);
        fn.vkCmdPushConstants(cmd, layout_, VK_SHADER_STAGE_RAYGEN_BIT_KHR, 0, sizeof push, &push);
        pipeline_->recordTrace(cmd, width, height);
        recordMemoryBarrier(fn, cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
                            VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                            VK_ACCESS_HOST_READ_BIT);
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

Status ClassifyPipeline::classify(const TracedScene& scene, const RayQuery* rays, size_t count,
                                  float epsilon, RayClass* classes, size_t maxRaysPerLaunch) const {
  const size_t perLaunch = std::min(count, maxRaysPerLaunch);
  auto workspace = acquire(perLaunch);
  if (!workspace) return workspace.status();
  Status status;
  for (size_t first = 0; first < count && status; first += perLaunch) {
    const size_t n = std::min(perLaunch, count - first);
    status = launch(*workspace.value(), scene, rays + first, n, epsilon, classes + first);
  }
  release(std::move(workspace).value());
  return status;
}

}  // namespace cinetrack
