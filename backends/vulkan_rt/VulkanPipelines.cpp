// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanPipelines.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace cinetrack {

Result<VkDescriptorSetLayout> createDescriptorSetLayout(
    VulkanContext& context, const VkDescriptorSetLayoutBinding* bindings, uint32_t count) {
  auto info = vulkanStruct<VkDescriptorSetLayoutCreateInfo>(
      VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
  info.bindingCount = count;
  info.pBindings = bindings;
  VkDescriptorSetLayout layout = VK_NULL_HANDLE;
  if (VkResult r =
          context.fn().vkCreateDescriptorSetLayout(context.device(), &info, nullptr, &layout);
      r != VK_SUCCESS)
    return context.statusOf(r, "create descriptor set layout");
  return layout;
}

Result<VkPipelineLayout> createPipelineLayout(VulkanContext& context, VkDescriptorSetLayout set,
                                              VkShaderStageFlags pushStages, uint32_t pushBytes) {
  const VkPushConstantRange push{pushStages, 0, pushBytes};
  auto info =
      vulkanStruct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
  info.setLayoutCount = 1;
  info.pSetLayouts = &set;
  info.pushConstantRangeCount = 1;
  info.pPushConstantRanges = &push;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  if (VkResult r = context.fn().vkCreatePipelineLayout(context.device(), &info, nullptr, &layout);
      r != VK_SUCCESS)
    return context.statusOf(r, "create pipeline layout");
  return layout;
}

Result<VkDescriptorPool> createDescriptorPool(VulkanContext& context, uint32_t maxSets,
                                              const VkDescriptorPoolSize* sizes,
                                              uint32_t sizeCount) {
  auto info =
      vulkanStruct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
  info.maxSets = maxSets;
  info.poolSizeCount = sizeCount;
  info.pPoolSizes = sizes;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  if (VkResult r = context.fn().vkCreateDescriptorPool(context.device(), &info, nullptr, &pool);
      r != VK_SUCCESS)
    return context.statusOf(r, "create descriptor pool");
  return pool;
}

Status allocateDescriptorSets(VulkanContext& context, VkDescriptorPool pool,
                              VkDescriptorSetLayout layout, uint32_t count, VkDescriptorSet* sets) {
  const std::vector<VkDescriptorSetLayout> layouts(count, layout);
  auto info =
      vulkanStruct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
  info.descriptorPool = pool;
  info.descriptorSetCount = count;
  info.pSetLayouts = layouts.data();
  if (VkResult r = context.fn().vkAllocateDescriptorSets(context.device(), &info, sets);
      r != VK_SUCCESS)
    return context.statusOf(r, "allocate descriptor sets");
  return Status::ok();
}

// ---- VulkanRaygenPipeline ---------------------------------------------------------------

Result<std::unique_ptr<VulkanRaygenPipeline>> VulkanRaygenPipeline::create(
    std::shared_ptr<VulkanContext> context, VkPipelineLayout layout, std::string_view shaderName,
    std::string_view what) {
  std::unique_ptr<VulkanRaygenPipeline> pipeline(new VulkanRaygenPipeline());
  pipeline->context_ = std::move(context);
  if (Status s = pipeline->createPipeline(layout, shaderName, what); !s) return s;
  if (Status s = pipeline->createBindingTable(); !s) return s;
  return pipeline;
}

VulkanRaygenPipeline::~VulkanRaygenPipeline() {
  if (pipeline_) context_->fn().vkDestroyPipeline(context_->device(), pipeline_, nullptr);
}

Status VulkanRaygenPipeline::createPipeline(VkPipelineLayout layout, std::string_view shaderName,
                                            std::string_view what) {
  const VulkanFunctions& fn = context_->fn();
  // The module is needed only while the pipeline is created.
  auto module = context_->createShaderModule(shaderName);
  if (!module) return module.status();
  auto stage = vulkanStruct<VkPipelineShaderStageCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
  stage.stage = VK_SHADER_STAGE_RAYGEN_BIT_KHR;
  stage.module = module.value();
  stage.pName = "main";
  auto group = vulkanStruct<VkRayTracingShaderGroupCreateInfoKHR>(
      VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR);
  group.type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
  group.generalShader = 0;
  group.closestHitShader = group.anyHitShader = group.intersectionShader = VK_SHADER_UNUSED_KHR;
  auto info = vulkanStruct<VkRayTracingPipelineCreateInfoKHR>(
      VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR);
  info.stageCount = 1;
  info.pStages = &stage;
  info.groupCount = 1;
  info.pGroups = &group;
  info.maxPipelineRayRecursionDepth = 1;
  info.layout = layout;
  const VkResult r = fn.vkCreateRayTracingPipelinesKHR(
      context_->device(), VK_NULL_HANDLE, VK_NULL_HANDLE, 1, &info, nullptr, &pipeline_);
  fn.vkDestroyShaderModule(context_->device(), module.value(), nullptr);
  if (r != VK_SUCCESS) {
    pipeline_ = VK_NULL_HANDLE;
    return context_->statusOf(r, "create the " + std::string(what) + " pipeline");
  }
  return Status::ok();
}

Status VulkanRaygenPipeline::createBindingTable() {
  // The ray-generation region's size must equal its stride, and it starts on the base
  // alignment.
  const auto& rt = context_->rayTracingProperties();
  const VkDeviceSize handleSize = rt.shaderGroupHandleSize;
  const VkDeviceSize baseAlignment = std::max<VkDeviceSize>(1, rt.shaderGroupBaseAlignment);
  const VkDeviceSize regionSize = alignUp(
      alignUp(handleSize, std::max<VkDeviceSize>(1, rt.shaderGroupHandleAlignment)), baseAlignment);
  std::vector<uint8_t> table(regionSize, 0);
  if (VkResult r = context_->fn().vkGetRayTracingShaderGroupHandlesKHR(
          context_->device(), pipeline_, 0, 1, handleSize, table.data());
      r != VK_SUCCESS)
    return context_->statusOf(r, "get shader group handles");
  // One base alignment of slack, so the table can start aligned whatever the buffer's own
  // address is.
  auto buffer = VulkanBuffer::create(
      context_, regionSize + baseAlignment,
      VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
      false);
  if (!buffer) return buffer.status();
  bindingTable_ = std::move(buffer).value();
  const VkDeviceAddress base = alignUp(bindingTable_->deviceAddress(), baseAlignment);
  if (Status s =
          bindingTable_->upload(table.data(), regionSize, base - bindingTable_->deviceAddress());
      !s)
    return s;
  raygenRegion_ = {base, regionSize, regionSize};
  return Status::ok();
}

void VulkanRaygenPipeline::recordTrace(VkCommandBuffer cmd, uint32_t width, uint32_t height) const {
  // No shader traces: the miss, hit and callable regions stay empty.
  const VkStridedDeviceAddressRegionKHR empty{0, 0, 0};
  context_->fn().vkCmdTraceRaysKHR(cmd, &raygenRegion_, &empty, &empty, &empty, width, height, 1);
}

}  // namespace cinetrack
