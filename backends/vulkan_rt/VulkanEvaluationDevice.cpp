// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanEvaluationDevice.h"

#include <algorithm>
#include <string>

namespace cinetrack {
namespace {

using shader::TrackEvaluationPushConstants;

constexpr uint32_t kBindingCount = CT_EVAL_BINDING_COUNT;
constexpr VkShaderStageFlags kEvaluationStages =
    VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_COMPUTE_BIT;

}  // namespace

VulkanTrackEvaluator::DeviceState::~DeviceState() {
  const VulkanFunctions& fn = context->fn();
  const VkDevice device = context->device();
  rayPipeline.reset();
  if (costPipeline) fn.vkDestroyPipeline(device, costPipeline, nullptr);
  if (pipelineLayout) fn.vkDestroyPipelineLayout(device, pipelineLayout, nullptr);
  if (descriptorPool) fn.vkDestroyDescriptorPool(device, descriptorPool, nullptr);
  if (setLayout) fn.vkDestroyDescriptorSetLayout(device, setLayout, nullptr);
}

Status VulkanTrackEvaluator::DeviceState::createPipelines() {
  if (context->limits().maxPerStageDescriptorStorageBuffers < kBindingCount - 1)
    return Status(StatusCode::BackendUnavailable, "the device binds fewer than " +
                                                      std::to_string(kBindingCount - 1) +
                                                      " storage buffers per shader stage");
  if (Status s = createDescriptorSets(); !s) return s;
  auto layout = createPipelineLayout(*context, setLayout, VK_SHADER_STAGE_RAYGEN_BIT_KHR,
                                     sizeof(TrackEvaluationPushConstants));
  if (!layout) return layout.status();
  pipelineLayout = layout.value();
  auto ray = VulkanRaygenPipeline::create(context, pipelineLayout, "evaluate_tracks.rgen",
                                          "track evaluation");
  if (!ray) return ray.status();
  rayPipeline = std::move(ray).value();
  return createCostPipeline();
}

Status VulkanTrackEvaluator::DeviceState::createDescriptorSets() {
  std::array<VkDescriptorSetLayoutBinding, kBindingCount> bindings{};
  for (uint32_t i = 0; i < kBindingCount; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = i == CT_EVAL_BINDING_TLAS
                                     ? VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR
                                     : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = kEvaluationStages;
  }
  auto layout = createDescriptorSetLayout(*context, bindings.data(), kBindingCount);
  if (!layout) return layout.status();
  setLayout = layout.value();
  const std::array<VkDescriptorPoolSize, 2> poolSizes{{
      {VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, kMaxEvaluationSceneSets},
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (kBindingCount - 1) * kMaxEvaluationSceneSets},
  }};
  auto pool = createDescriptorPool(*context, kMaxEvaluationSceneSets, poolSizes.data(),
                                   static_cast<uint32_t>(poolSizes.size()));
  if (!pool) return pool.status();
  descriptorPool = pool.value();
  return allocateDescriptorSets(*context, descriptorPool, setLayout, kMaxEvaluationSceneSets,
                                descriptorSets.data());
}

Status VulkanTrackEvaluator::DeviceState::createCostPipeline() {
  const VulkanFunctions& fn = context->fn();
  // The module is needed only while the pipeline is created.
  auto module = context->createShaderModule("track_costs.comp");
  if (!module) return module.status();
  auto info =
      vulkanStruct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
  info.stage = vulkanStruct<VkPipelineShaderStageCreateInfo>(
      VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
  info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  info.stage.module = module.value();
  info.stage.pName = "main";
  info.layout = pipelineLayout;
  const VkResult r = fn.vkCreateComputePipelines(context->device(), VK_NULL_HANDLE, 1, &info,
                                                 nullptr, &costPipeline);
  fn.vkDestroyShaderModule(context->device(), module.value(), nullptr);
  if (r != VK_SUCCESS) {
    costPipeline = VK_NULL_HANDLE;
    return context->statusOf(r, "create the track cost pipeline");
  }
  return Status::ok();
}

void VulkanTrackEvaluator::DeviceState::writeDescriptors(VkDescriptorSet set,
                                                         const TracedScene& scene) {
  std::array<VkDescriptorBufferInfo, kBindingCount> infos{};
  const VulkanBuffer* buffers[kBindingCount] = {};
  buffers[CT_EVAL_BINDING_CANONICAL] = canonicalBuffer.get();
  buffers[CT_EVAL_BINDING_START_TANGENTS] = startTangentBuffer.get();
  buffers[CT_EVAL_BINDING_BINS] = binBuffer.get();
  buffers[CT_EVAL_BINDING_STEPS] = stepBuffer.get();
  buffers[CT_EVAL_BINDING_TARGETS] = targetBuffer.get();
  buffers[CT_EVAL_BINDING_PLAN] = planBuffer.get();
  buffers[CT_EVAL_BINDING_TEXTURE] = textureBuffer.get();
  buffers[CT_EVAL_BINDING_COSTS] = costBuffer.get();
  buffers[CT_EVAL_BINDING_HISTOGRAMS] = histogramBuffer.get();

  auto tlasInfo = vulkanStruct<VkWriteDescriptorSetAccelerationStructureKHR>(
      VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR);
  tlasInfo.accelerationStructureCount = 1;
  tlasInfo.pAccelerationStructures = &scene.tlas;
  std::array<VkWriteDescriptorSet, kBindingCount> writes{};
  for (uint32_t i = 0; i < kBindingCount; ++i) {
    VkWriteDescriptorSet& w = writes[i];
    w = vulkanStruct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    w.dstSet = set;
    w.dstBinding = i;
    w.descriptorCount = 1;
    if (i == CT_EVAL_BINDING_TLAS) {
      w.descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
      w.pNext = &tlasInfo;
    } else {
      const VkBuffer buffer = i == CT_EVAL_BINDING_TIE_FREE_EDGES ? scene.tieFreeEdges
                              : i == CT_EVAL_BINDING_MOVER_BOUNDS ? scene.moverBounds
                                                                  : buffers[i]->handle();
      infos[i] = {buffer, 0, VK_WHOLE_SIZE};
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &infos[i];
    }
  }
  context->fn().vkUpdateDescriptorSets(context->device(), kBindingCount, writes.data(), 0, nullptr);
}

void VulkanTrackEvaluator::DeviceState::record(
    VkCommandBuffer cmd, uint32_t trackCount, uint32_t samples, uint32_t raysBeyondTargets,
    const std::vector<EvaluationRequest::SliceRun>& runs) const {
  const VulkanFunctions& fn = context->fn();
  clearOutputs(cmd, trackCount);
  traceRuns(cmd, trackCount, samples, raysBeyondTargets, runs);
  recordMemoryBarrier(fn, cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
                      VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                      VK_ACCESS_SHADER_READ_BIT);
  dispatchCosts(cmd, trackCount);
  // Everything written is read next by the host (mapped) or copied out (staged texture).
  recordMemoryBarrier(
      fn, cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_ACCESS_SHADER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
      VK_ACCESS_HOST_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT);
}

void VulkanTrackEvaluator::DeviceState::clearOutputs(VkCommandBuffer cmd,
                                                     uint32_t trackCount) const {
  const VulkanFunctions& fn = context->fn();
  const uint32_t stepCount = static_cast<uint32_t>(key.steps);
  fn.vkCmdFillBuffer(cmd, histogramBuffer->handle(), 0, VK_WHOLE_SIZE, 0);
  fn.vkCmdFillBuffer(cmd, textureBuffer->handle(), 0,
                     VkDeviceSize(trackCount) * stepCount * sizeof(uint32_t), 0);
  recordMemoryBarrier(
      fn, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
      VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT);
}

// The texture: one invocation per ray, a run of steps at a time against the run's scene or
// motion slice (the run's target rays, then its sweep rays, its inside probes and its
// clearance rays: raysBeyondTargets per track and step after the target rays), in
// launches of at most the device's limits (and kMaxLaunchDimension per dimension), each a
// 2D grid over a range of the run's rays; a launch may hold rays of every kind. Runs write
// disjoint texels, so their launches need no barrier between them.
void VulkanTrackEvaluator::DeviceState::traceRuns(
    VkCommandBuffer cmd, uint32_t trackCount, uint32_t samples, uint32_t raysBeyondTargets,
    const std::vector<EvaluationRequest::SliceRun>& runs) const {
  const VulkanFunctions& fn = context->fn();
  const VkPhysicalDeviceLimits& limits = context->limits();
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, rayPipeline->handle());
  const uint64_t maxWidth =
      std::min<uint64_t>(kMaxLaunchDimension, uint64_t(limits.maxComputeWorkGroupCount[0]) *
                                                  limits.maxComputeWorkGroupSize[0]);
  const uint64_t maxHeight =
      std::min<uint64_t>(kMaxLaunchDimension, uint64_t(limits.maxComputeWorkGroupCount[1]) *
                                                  limits.maxComputeWorkGroupSize[1]);
  const uint64_t maxInvocations = std::max<uint64_t>(
      std::min<uint64_t>(context->rayTracingProperties().maxRayDispatchInvocationCount,
                         maxWidth * maxHeight),
      1);
  for (const EvaluationRequest::SliceRun& run : runs) {
    fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, pipelineLayout, 0, 1,
                               &descriptorSets[static_cast<size_t>(run.slice)], 0, nullptr);
    const uint32_t runFirst = static_cast<uint32_t>(run.first);
    const uint32_t runSteps = static_cast<uint32_t>(run.last - run.first + 1);
    const uint64_t runTexels = uint64_t(trackCount) * runSteps;
    const uint64_t totalRays = runTexels * (uint64_t(samples) + raysBeyondTargets);
    const uint32_t width = static_cast<uint32_t>(std::min(totalRays, maxWidth));
    for (uint64_t first = 0; first < totalRays;) {
      const uint64_t count = std::min(totalRays - first, maxInvocations / width * width);
      const uint32_t height = static_cast<uint32_t>((count + width - 1) / width);
      const TrackEvaluationPushConstants push{static_cast<uint32_t>(first),
                                              static_cast<uint32_t>(count),
                                              width,
                                              runFirst,
                                              runSteps,
                                              0,
                                              0,
                                              0};
      fn.vkCmdPushConstants(cmd, pipelineLayout, VK_SHADER_STAGE_RAYGEN_BIT_KHR, 0, sizeof(push),
                            &push);
      rayPipeline->recordTrace(cmd, width, height);
      first += count;
    }
  }
}

// Costs and histograms: one invocation per track, the groups on a 2D grid.
void VulkanTrackEvaluator::DeviceState::dispatchCosts(VkCommandBuffer cmd,
                                                      uint32_t trackCount) const {
  const VulkanFunctions& fn = context->fn();
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, costPipeline);
  fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout, 0, 1,
                             &descriptorSets[0], 0, nullptr);
  const uint32_t groups =
      (trackCount + CT_EVAL_COSTS_WORKGROUP_SIZE - 1) / CT_EVAL_COSTS_WORKGROUP_SIZE;
  const uint32_t groupsX = std::min(
      groups, std::min(context->limits().maxComputeWorkGroupCount[0], kMaxLaunchDimension));
  const uint32_t groupsY = (groups + groupsX - 1) / groupsX;
  fn.vkCmdDispatch(cmd, groupsX, groupsY, 1);
}

}  // namespace cinetrack
