/* SPDX-License-Identifier: MIT */
#pragma once
// The pipeline objects both GPU passes make alike: the classification of the ray backend
// (VulkanClassifyPipeline) and the track evaluator's ray pass (VulkanEvaluationDevice).
//
// Their ray-generation shaders trace through inline ray queries (shaders/surface_ties.glsl)
// and call no traceRayEXT, so a ray-tracing pipeline here is one ray-generation shader
// without miss or hit groups, and its shader binding table has only a ray-generation
// region: the miss, hit and callable regions are empty, which is valid while no shader
// traces.

#include <cstdint>
#include <memory>
#include <string_view>

#include "backends/vulkan_rt/VulkanContext.h"
#include "sdk/core/Status.h"

namespace cinetrack {

// Invocations per launch dimension at most: the Vulkan minimum of
// maxComputeWorkGroupCount, so within the per-dimension launch limit of every device.
constexpr uint32_t kMaxLaunchDimension = 65535;

// What a ray pass traces (shaders/surface_ties.glsl): a snapshot's top-level structure
// and the buffers of its tie-free edge heights and its mover bounds.
struct TracedScene {
  VkAccelerationStructureKHR tlas = VK_NULL_HANDLE;
  VkBuffer tieFreeEdges = VK_NULL_HANDLE;
  VkBuffer moverBounds = VK_NULL_HANDLE;
};

// The descriptor set layout of `count` bindings; the caller destroys it.
Result<VkDescriptorSetLayout> createDescriptorSetLayout(
    VulkanContext& context, const VkDescriptorSetLayoutBinding* bindings, uint32_t count);

// A pipeline layout of one descriptor set and one push-constant range at offset 0; the
// caller destroys it.
Result<VkPipelineLayout> createPipelineLayout(VulkanContext& context, VkDescriptorSetLayout set,
                                              VkShaderStageFlags pushStages, uint32_t pushBytes);

// A descriptor pool for maxSets sets of the given sizes, and its sets allocated, all of
// one layout; the caller destroys the pool (which frees the sets).
Result<VkDescriptorPool> createDescriptorPool(VulkanContext& context, uint32_t maxSets,
                                              const VkDescriptorPoolSize* sizes,
                                              uint32_t sizeCount);
Status allocateDescriptorSets(VulkanContext& context, VkDescriptorPool pool,
                              VkDescriptorSetLayout layout, uint32_t count, VkDescriptorSet* sets);

// A ray-tracing pipeline of one embedded ray-generation shader and its shader binding
// table. Holds its context alive; destroys the pipeline on destruction.
class VulkanRaygenPipeline {
 public:
  // shaderName: an embedded shader, e.g. "classify.rgen"; what: names the pipeline in
  // error messages.
  static Result<std::unique_ptr<VulkanRaygenPipeline>> create(
      std::shared_ptr<VulkanContext> context, VkPipelineLayout layout, std::string_view shaderName,
      std::string_view what);
  ~VulkanRaygenPipeline();
  VulkanRaygenPipeline(const VulkanRaygenPipeline&) = delete;
  VulkanRaygenPipeline& operator=(const VulkanRaygenPipeline&) = delete;

  VkPipeline handle() const { return pipeline_; }
  // Records a width x height launch of the bound pipeline's ray-generation shader.
  void recordTrace(VkCommandBuffer cmd, uint32_t width, uint32_t height) const;

 private:
  VulkanRaygenPipeline() = default;
  Status createPipeline(VkPipelineLayout layout, std::string_view shaderName,
                        std::string_view what);
  Status createBindingTable();

  std::shared_ptr<VulkanContext> context_;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
  std::unique_ptr<VulkanBuffer> bindingTable_;
  VkStridedDeviceAddressRegionKHR raygenRegion_{};
};

}  // namespace cinetrack
