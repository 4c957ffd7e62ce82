// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "backends/vulkan_rt/VulkanContext.h"
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/costs/CostTerms.h"
#include "sdk/costs/TimeWeight.h"
#include "sdk/evaluator/PreparedTrackSetKey.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/ray/InsideProbe.h"
#include "shaders/ShaderBindings.h"

static_assert(CT_MAX_RAY_COORDINATE == cinetrack::kMaxRayCoordinate,
              "the shaders' ray bound is the ray guard's");

namespace cinetrack {

namespace {

using shader::TrackEvaluationPushConstants;
using shader::TrackEvaluationStep;
using shader::TrackPlanParameters;

constexpr uint32_t kBindingCount = CT_EVAL_BINDING_COUNT;
static_assert(CT_EVAL_PROBE_CLEARANCE == kInsideProbeClearanceM,
              "the shader's inside probes must end where the CPU evaluator's do");
static_assert(static_cast<float>(CT_EVAL_PROBE_LEAN_X) == kInsideProbeLeanX &&
                  static_cast<float>(CT_EVAL_PROBE_LEAN_Z) == kInsideProbeLeanZ,
              "the shader's probe leans as InsideProbe.h does");
static_assert(CT_EVAL_MAX_HISTOGRAM_BINS == 4 * kMaxHistogramResolution,
              "the shader's histogram buffer holds four half-axes at the largest resolution");
static_assert(CT_EVAL_COST_DISTANCE_RANGE_AMBIGUOUS + 1 == CT_EVAL_COSTS_PER_TRACK,
              "every cost slot of a track is named");
// Descriptor sets: one for the scene and one per motion slice a request may carry, each
// binding its own TLAS with the same buffers.
constexpr uint32_t kMaxSceneSets = 1 + kMaxMotionSlices;
constexpr VkShaderStageFlags kEvaluationStages =
    VK_SHADER_STAGE_RAYGEN_BIT_KHR | VK_SHADER_STAGE_COMPUTE_BIT;

Status errorIn(const Status& s, const char* what) {
  return Status(s.code(), std::string("vulkan track evaluator: ") + what + ": " + s.message());
}

// Grows a buffer to at least bytes (never shrinks: plans of one tracker keep their size).
Status ensureBuffer(const std::shared_ptr<VulkanContext>& context,
                    std::unique_ptr<VulkanBuffer>& buffer, VkDeviceSize bytes,
                    VkBufferUsageFlags usage, bool hostVisible) {
  bytes = std::max<VkDeviceSize>(bytes, 16);
  if (buffer && buffer->size() >= bytes) return Status::ok();
  buffer.reset();
  auto created = VulkanBuffer::create(context, bytes, usage, hostVisible);
  if (!created) return created.status();
  buffer = std::move(created).value();
  return Status::ok();
}

}  // namespace

// Everything the evaluator keeps on one device: pipelines, the shader binding table,
// the descriptor set, the prepared track set and the per-plan buffers.
struct VulkanTrackEvaluator::DeviceState {
  std::shared_ptr<VulkanContext> context;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
  VkPipeline rayPipeline = VK_NULL_HANDLE;
  VkPipeline costPipeline = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
  std::array<VkDescriptorSet, kMaxSceneSets> descriptorSets{};
  std::unique_ptr<VulkanBuffer> bindingTable;
  VkStridedDeviceAddressRegionKHR raygenRegion{}, missRegion{}, hitRegion{}, callableRegion{};

  // The prepared track set: what it is valid for, and the host's double-precision copy
  // of the canonical positions for the distance-range recomputation.
  bool prepared = false;
  PreparedTrackSetKey key;
  std::unique_ptr<VulkanBuffer> canonicalBuffer, startTangentBuffer, binBuffer;
  std::unique_ptr<VulkanBuffer> textureBuffer, costBuffer;

  std::unique_ptr<VulkanBuffer> stepBuffer, targetBuffer, planBuffer, histogramBuffer;

  // Per plan, on the host; kept to reuse their capacity.
  std::vector<TrackEvaluationStep> stepData;
  std::vector<float> targets;
  std::vector<double> weightDt;
  std::vector<float> costs;
  std::vector<uint32_t> texels;

  explicit DeviceState(std::shared_ptr<VulkanContext> c) : context(std::move(c)) {}
  ~DeviceState() {
    const VulkanFunctions& fn = context->fn();
    const VkDevice device = context->device();
    if (rayPipeline) fn.vkDestroyPipeline(device, rayPipeline, nullptr);
    if (costPipeline) fn.vkDestroyPipeline(device, costPipeline, nullptr);
    if (pipelineLayout) fn.vkDestroyPipelineLayout(device, pipelineLayout, nullptr);
    if (descriptorPool) fn.vkDestroyDescriptorPool(device, descriptorPool, nullptr);
    if (setLayout) fn.vkDestroyDescriptorSetLayout(device, setLayout, nullptr);
  }
  DeviceState(const DeviceState&) = delete;
  DeviceState& operator=(const DeviceState&) = delete;

  Status createPipelines();
  Status createBindingTable();
  bool matches(const EvaluationRequest& r) const;
  Status prepare(const EvaluationRequest& r);
  // probeTopY: where the plan's inside probes end (above the scene and every slice).
  Status uploadPlan(const EvaluationRequest& r, float probeTopY);
  void writeDescriptors(VkDescriptorSet set, VkAccelerationStructureKHR tlas);
  // Each run's steps are traced with descriptorSets[run.slice].
  void record(VkCommandBuffer cmd, uint32_t trackCount, uint32_t samples, bool swept,
              const std::vector<EvaluationRequest::SliceRun>& runs) const;
  Result<EvaluationResult> collect(const EvaluationRequest& r);
};

Status VulkanTrackEvaluator::DeviceState::createPipelines() {
  const VulkanFunctions& fn = context->fn();
  const VkDevice device = context->device();
  if (context->limits().maxPerStageDescriptorStorageBuffers < kBindingCount - 1)
    return Status(StatusCode::BackendUnavailable, "the device binds fewer than " +
                                                      std::to_string(kBindingCount - 1) +
                                                      " storage buffers per shader stage");

  std::array<VkDescriptorSetLayoutBinding, kBindingCount> bindings{};
  for (uint32_t i = 0; i < kBindingCount; ++i) {
    bindings[i].binding = i;
    bindings[i].descriptorType = i == CT_EVAL_BINDING_TLAS
                                     ? VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR
                                     : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = kEvaluationStages;
  }
  VkDescriptorSetLayoutCreateInfo setInfo{};
  setInfo.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
  setInfo.bindingCount = kBindingCount;
  setInfo.pBindings = bindings.data();
  if (VkResult r = fn.vkCreateDescriptorSetLayout(device, &setInfo, nullptr, &setLayout);
      r != VK_SUCCESS)
    return context->statusOf(r, "vkCreateDescriptorSetLayout");

  VkPushConstantRange push{};
  push.stageFlags = VK_SHADER_STAGE_RAYGEN_BIT_KHR;
  push.size = sizeof(TrackEvaluationPushConstants);
  VkPipelineLayoutCreateInfo layoutInfo{};
  layoutInfo.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
  layoutInfo.setLayoutCount = 1;
  layoutInfo.pSetLayouts = &setLayout;
  layoutInfo.pushConstantRangeCount = 1;
  layoutInfo.pPushConstantRanges = &push;
  if (VkResult r = fn.vkCreatePipelineLayout(device, &layoutInfo, nullptr, &pipelineLayout);
      r != VK_SUCCESS)
    return context->statusOf(r, "vkCreatePipelineLayout");

  const std::array<VkDescriptorPoolSize, 2> poolSizes{{
      {VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR, kMaxSceneSets},
      {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, (kBindingCount - 1) * kMaxSceneSets},
  }};
  VkDescriptorPoolCreateInfo poolInfo{};
  poolInfo.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
  poolInfo.maxSets = kMaxSceneSets;
  poolInfo.poolSizeCount = static_cast<uint32_t>(poolSizes.size());
  poolInfo.pPoolSizes = poolSizes.data();
  if (VkResult r = fn.vkCreateDescriptorPool(device, &poolInfo, nullptr, &descriptorPool);
      r != VK_SUCCESS)
    return context->statusOf(r, "vkCreateDescriptorPool");
  std::array<VkDescriptorSetLayout, kMaxSceneSets> layouts;
  layouts.fill(setLayout);
  VkDescriptorSetAllocateInfo allocInfo{};
  allocInfo.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
  allocInfo.descriptorPool = descriptorPool;
  allocInfo.descriptorSetCount = kMaxSceneSets;
  allocInfo.pSetLayouts = layouts.data();
  if (VkResult r = fn.vkAllocateDescriptorSets(device, &allocInfo, descriptorSets.data());
      r != VK_SUCCESS)
    return context->statusOf(r, "vkAllocateDescriptorSets");

  // Modules are needed only while the pipelines are created.
  std::array<VkShaderModule, 4> modules{};
  const std::array<const char*, 4> names{"evaluate_tracks.rgen", "evaluate_tracks.rmiss",
                                         "evaluate_tracks.rchit", "track_costs.comp"};
  Status status = Status::ok();
  for (size_t i = 0; i < modules.size() && status; ++i) {
    auto module = context->createShaderModule(names[i]);
    if (module)
      modules[i] = module.value();
    else
      status = module.status();
  }

  if (status) {
    std::array<VkPipelineShaderStageCreateInfo, 3> stages{};
    const std::array<VkShaderStageFlagBits, 3> stageBits{VK_SHADER_STAGE_RAYGEN_BIT_KHR,
                                                         VK_SHADER_STAGE_MISS_BIT_KHR,
                                                         VK_SHADER_STAGE_CLOSEST_HIT_BIT_KHR};
    for (size_t i = 0; i < stages.size(); ++i) {
      stages[i].sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
      stages[i].stage = stageBits[i];
      stages[i].module = modules[i];
      stages[i].pName = "main";
    }
    std::array<VkRayTracingShaderGroupCreateInfoKHR, 3> groups{};
    for (auto& g : groups) {
      g.sType = VK_STRUCTURE_TYPE_RAY_TRACING_SHADER_GROUP_CREATE_INFO_KHR;
      g.generalShader = g.closestHitShader = g.anyHitShader = g.intersectionShader =
          VK_SHADER_UNUSED_KHR;
    }
    groups[0].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
    groups[0].generalShader = 0;
    groups[1].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_GENERAL_KHR;
    groups[1].generalShader = 1;
    groups[2].type = VK_RAY_TRACING_SHADER_GROUP_TYPE_TRIANGLES_HIT_GROUP_KHR;
    groups[2].closestHitShader = 2;
    VkRayTracingPipelineCreateInfoKHR rayInfo{};
    rayInfo.sType = VK_STRUCTURE_TYPE_RAY_TRACING_PIPELINE_CREATE_INFO_KHR;
    rayInfo.stageCount = static_cast<uint32_t>(stages.size());
    rayInfo.pStages = stages.data();
    rayInfo.groupCount = static_cast<uint32_t>(groups.size());
    rayInfo.pGroups = groups.data();
    rayInfo.maxPipelineRayRecursionDepth = 1;
    rayInfo.layout = pipelineLayout;
    if (VkResult r = fn.vkCreateRayTracingPipelinesKHR(device, VK_NULL_HANDLE, VK_NULL_HANDLE, 1,
                                                       &rayInfo, nullptr, &rayPipeline);
        r != VK_SUCCESS) {
      rayPipeline = VK_NULL_HANDLE;
      status = context->statusOf(r, "vkCreateRayTracingPipelinesKHR");
    }
  }
  if (status) {
    VkComputePipelineCreateInfo computeInfo{};
    computeInfo.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    computeInfo.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    computeInfo.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    computeInfo.stage.module = modules[3];
    computeInfo.stage.pName = "main";
    computeInfo.layout = pipelineLayout;
    if (VkResult r = fn.vkCreateComputePipelines(device, VK_NULL_HANDLE, 1, &computeInfo, nullptr,
                                                 &costPipeline);
        r != VK_SUCCESS) {
      costPipeline = VK_NULL_HANDLE;
      status = context->statusOf(r, "vkCreateComputePipelines");
    }
  }
  for (VkShaderModule m : modules)
    if (m) fn.vkDestroyShaderModule(device, m, nullptr);
  if (!status) return status;
  return createBindingTable();
}

Status VulkanTrackEvaluator::DeviceState::createBindingTable() {
  const VkPhysicalDeviceRayTracingPipelinePropertiesKHR& p = context->rayTracingProperties();
  const VkDeviceSize handleSize = p.shaderGroupHandleSize;
  const VkDeviceSize handleStride = alignUp(handleSize, p.shaderGroupHandleAlignment);
  const VkDeviceSize base = std::max<VkDeviceSize>(p.shaderGroupBaseAlignment, 1);
  // The raygen region's size must equal its stride; every region starts on the base
  // alignment.
  const VkDeviceSize raygenSize = alignUp(handleStride, base);
  const VkDeviceSize missSize = alignUp(handleStride, base);
  const VkDeviceSize hitSize = alignUp(handleStride, base);
  const VkDeviceSize tableSize = raygenSize + missSize + hitSize;

  std::vector<uint8_t> handles(3 * handleSize);
  if (VkResult r = context->fn().vkGetRayTracingShaderGroupHandlesKHR(
          context->device(), rayPipeline, 0, 3, handles.size(), handles.data());
      r != VK_SUCCESS)
    return context->statusOf(r, "vkGetRayTracingShaderGroupHandlesKHR");

  // Room to move the start onto the base alignment, whatever the allocation's address.
  if (Status s = ensureBuffer(
          context, bindingTable, tableSize + base,
          VK_BUFFER_USAGE_SHADER_BINDING_TABLE_BIT_KHR | VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT,
          true);
      !s)
    return s;
  const VkDeviceAddress address = bindingTable->deviceAddress();
  const VkDeviceSize start = alignUp(address, base) - address;
  std::vector<uint8_t> table(tableSize, 0);
  std::memcpy(table.data(), handles.data(), handleSize);
  std::memcpy(table.data() + raygenSize, handles.data() + handleSize, handleSize);
  std::memcpy(table.data() + raygenSize + missSize, handles.data() + 2 * handleSize, handleSize);
  if (Status s = bindingTable->upload(table.data(), tableSize, start); !s) return s;

  raygenRegion = {address + start, raygenSize, raygenSize};
  missRegion = {address + start + raygenSize, handleStride, missSize};
  hitRegion = {address + start + raygenSize + missSize, handleStride, hitSize};
  callableRegion = {0, 0, 0};
  return Status::ok();
}

bool VulkanTrackEvaluator::DeviceState::matches(const EvaluationRequest& r) const {
  return prepared && key.matches(r);
}

Status VulkanTrackEvaluator::DeviceState::prepare(const EvaluationRequest& r) {
  prepared = false;
  key = PreparedTrackSetKey::of(r);
  const std::vector<CanonicalTrack>& tracks = key.tracks;
  const int steps = key.steps;
  const int resolution = key.resolution;
  const TrackSet::HalfAxisExtents& extents = key.extents;
  const size_t trackCount = tracks.size();
  const size_t points = static_cast<size_t>(steps) + 1;

  std::vector<float> canonical(trackCount * points * 4, 0.0f);
  // Per track its start tangent, then its start curvature d^2p/du^2 (blend continuity).
  std::vector<float> startTangents(trackCount * 8, 0.0f);
  std::vector<int32_t> bins(trackCount * steps * 2);
  for (size_t j = 0; j < trackCount; ++j) {
    const Vec3 curvature = tracks[j].curvature(0.0);
    for (int a = 0; a < 3; ++a) {
      startTangents[8 * j + a] = static_cast<float>(tracks[j].startTangent[a]);
      startTangents[8 * j + 4 + a] = static_cast<float>(curvature[a]);
    }
    for (int k = 0; k <= steps; ++k) {
      // The same expression as CpuTrackEvaluator's preparation, and so the same bins.
      const Vec3 p = tracks[j].position(static_cast<double>(k) / steps);
      for (int a = 0; a < 3; ++a) canonical[4 * (j * points + k) + a] = static_cast<float>(p[a]);
      if (k == 0) continue;
      const size_t texel = j * steps + (k - 1);
      bins[2 * texel] = HalfAxisHistograms::xBinIndex(p, extents, resolution);
      bins[2 * texel + 1] = HalfAxisHistograms::yBinIndex(p, extents, resolution);
    }
  }

  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  const VkDeviceSize texels = static_cast<VkDeviceSize>(trackCount) * steps;
  // The largest buffer a shader binds: one canonical position per track and step.
  const VkDeviceSize largest = canonical.size() * sizeof(float);
  if (largest > context->limits().maxStorageBufferRange)
    return invalidArgument(std::to_string(trackCount) + " tracks x " + std::to_string(steps + 1) +
                           " steps need a " + std::to_string(largest >> 20) +
                           " MiB storage buffer, more than this device binds (" +
                           std::to_string(context->limits().maxStorageBufferRange >> 20) + " MiB)");
  struct Upload {
    std::unique_ptr<VulkanBuffer>& buffer;
    const void* data;
    VkDeviceSize bytes;
  };
  const Upload uploads[] = {
      {canonicalBuffer, canonical.data(), canonical.size() * sizeof(float)},
      {startTangentBuffer, startTangents.data(), startTangents.size() * sizeof(float)},
      {binBuffer, bins.data(), bins.size() * sizeof(int32_t)},
  };
  for (const Upload& u : uploads) {
    if (Status s = ensureBuffer(context, u.buffer, u.bytes, storage, false); !s) return s;
    if (Status s = u.buffer->upload(u.data, u.bytes); !s) return s;
  }
  if (Status s = ensureBuffer(context, textureBuffer, texels * sizeof(uint32_t), storage, false);
      !s)
    return s;
  // Read back every plan: host-visible, so no staging copy on a discrete GPU either.
  if (Status s = ensureBuffer(context, costBuffer,
                              trackCount * CT_EVAL_COSTS_PER_TRACK * sizeof(float), storage, true);
      !s)
    return s;
  prepared = true;
  return Status::ok();
}

Status VulkanTrackEvaluator::DeviceState::uploadPlan(const EvaluationRequest& r, float probeTopY) {
  const int samples = r.targetSamples();
  const AnimationTransform& m = r.transform;
  const Vec3& origin = m.origin();

  TrackPlanParameters plan{};
  plan.originX = static_cast<float>(origin.x());
  plan.originY = static_cast<float>(origin.y());
  plan.originZ = static_cast<float>(origin.z());
  plan.rayEpsilon = r.rayEpsilon;
  plan.axisZX = static_cast<float>(m.axisZ().x());
  plan.axisZY = static_cast<float>(m.axisZ().y());
  plan.axisZZ = static_cast<float>(m.axisZ().z());
  plan.unitXX = static_cast<float>(m.unitX().x());
  plan.unitXY = static_cast<float>(m.unitX().y());
  plan.unitXZ = static_cast<float>(m.unitX().z());
  plan.unitYX = static_cast<float>(m.unitY().x());
  plan.unitYY = static_cast<float>(m.unitY().y());
  plan.unitYZ = static_cast<float>(m.unitY().z());
  plan.distanceMin = static_cast<float>(r.costs.distanceMin);
  plan.distanceMax = static_cast<float>(r.costs.distanceMax);
  plan.distanceChangeLambda = static_cast<float>(r.costs.distanceChangeLambda);
  const auto& scales = m.scales().value;
  plan.extentPlusX = static_cast<float>(m.baseLength() * scales[kPlusX]);
  plan.extentMinusX = static_cast<float>(m.baseLength() * scales[kMinusX]);
  plan.extentPlusY = static_cast<float>(m.baseLength() * scales[kPlusY]);
  plan.extentMinusY = static_cast<float>(m.baseLength() * scales[kMinusY]);
  const StartContinuity continuity = r.startContinuity();
  const Vec3 playedTangent = r.horizon() * r.playedVelocity;
  plan.playedTangentX = static_cast<float>(playedTangent.x());
  plan.playedTangentY = static_cast<float>(playedTangent.y());
  plan.playedTangentZ = static_cast<float>(playedTangent.z());
  const Vec3 playedCurvature = r.horizon() * r.horizon() * r.playedAcceleration;
  plan.playedCurvatureX = static_cast<float>(playedCurvature.x());
  plan.playedCurvatureY = static_cast<float>(playedCurvature.y());
  plan.playedCurvatureZ = static_cast<float>(playedCurvature.z());
  plan.probeTopY = probeTopY;
  plan.inverseSamples = static_cast<float>(1.0 / samples);
  plan.trackCount = static_cast<uint32_t>(r.tracks->size());
  plan.steps = static_cast<uint32_t>(r.steps);
  plan.samples = static_cast<uint32_t>(samples);
  plan.flags = (continuity.corrects() ? CT_EVAL_FLAG_START_CONTINUITY : 0u) |
               (continuity.matchesAcceleration() ? CT_EVAL_FLAG_MATCH_START_ACCELERATION : 0u) |
               (r.sweptCollision ? CT_EVAL_FLAG_SWEPT_COLLISION : 0u);

  r.weightDtInto(weightDt);
  stepData.assign(r.steps + 1, TrackEvaluationStep{});
  for (int k = 0; k <= r.steps; ++k) {
    const Vec3 centre = r.sphereCentres[k] - origin;
    TrackEvaluationStep& s = stepData[k];
    s.centreX = static_cast<float>(centre.x());
    s.centreY = static_cast<float>(centre.y());
    s.centreZ = static_cast<float>(centre.z());
    s.weightDt = static_cast<float>(weightDt[k]);
    const StartContinuityWeights w = continuity.weights(static_cast<double>(k) / r.steps);
    s.velocityWeight = static_cast<float>(w.velocity);
    s.accelerationWeight = static_cast<float>(w.acceleration);
  }
  r.floatTargetsInto(targets);

  const VkBufferUsageFlags storage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  const VkDeviceSize stepBytes = stepData.size() * sizeof(TrackEvaluationStep);
  const VkDeviceSize targetBytes = targets.size() * sizeof(float);
  if (Status s = ensureBuffer(context, stepBuffer, stepBytes, storage, true); !s) return s;
  if (Status s = ensureBuffer(context, targetBuffer, targetBytes, storage, true); !s) return s;
  if (Status s = ensureBuffer(context, planBuffer, sizeof(plan), storage, true); !s) return s;
  if (Status s = ensureBuffer(context, histogramBuffer, CT_EVAL_HISTOGRAM_WORDS * sizeof(uint32_t),
                              storage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
      !s)
    return s;
  if (Status s = stepBuffer->upload(stepData.data(), stepBytes); !s) return s;
  if (Status s = targetBuffer->upload(targets.data(), targetBytes); !s) return s;
  return planBuffer->upload(&plan, sizeof(plan));
}

void VulkanTrackEvaluator::DeviceState::writeDescriptors(VkDescriptorSet set,
                                                         VkAccelerationStructureKHR tlas) {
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

  VkWriteDescriptorSetAccelerationStructureKHR tlasInfo{};

  tlasInfo.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET_ACCELERATION_STRUCTURE_KHR;
  tlasInfo.accelerationStructureCount = 1;
  tlasInfo.pAccelerationStructures = &tlas;
  std::array<VkWriteDescriptorSet, kBindingCount> writes{};
  for (uint32_t i = 0; i < kBindingCount; ++i) {
    VkWriteDescriptorSet& w = writes[i];
    w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
    w.dstSet = set;
    w.dstBinding = i;
    w.descriptorCount = 1;
    if (i == CT_EVAL_BINDING_TLAS) {
      w.descriptorType = VK_DESCRIPTOR_TYPE_ACCELERATION_STRUCTURE_KHR;
      w.pNext = &tlasInfo;
    } else {
      infos[i] = {buffers[i]->handle(), 0, VK_WHOLE_SIZE};
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &infos[i];
    }
  }
  context->fn().vkUpdateDescriptorSets(context->device(), kBindingCount, writes.data(), 0, nullptr);
}

void VulkanTrackEvaluator::DeviceState::record(
    VkCommandBuffer cmd, uint32_t trackCount, uint32_t samples, bool swept,
    const std::vector<EvaluationRequest::SliceRun>& runs) const {
  const VulkanFunctions& fn = context->fn();
  const VkPhysicalDeviceLimits& limits = context->limits();

  const uint32_t stepCount = static_cast<uint32_t>(key.steps);
  fn.vkCmdFillBuffer(cmd, histogramBuffer->handle(), 0, VK_WHOLE_SIZE, 0);
  fn.vkCmdFillBuffer(cmd, textureBuffer->handle(), 0,
                     VkDeviceSize(trackCount) * stepCount * sizeof(uint32_t), 0);
  VkMemoryBarrier barrier{};
  barrier.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
  barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;
  fn.vkCmdPipelineBarrier(
      cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
      VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1,
      &barrier, 0, nullptr, 0, nullptr);

  // The texture: one invocation per ray, a run of steps at a time against the run's
  // scene or motion slice (the run's target rays, then its sweep rays, then its inside
  // probes), in launches of at most the device's limits (and 65535 per dimension), each a
  // 2D grid over a range of the run's rays; a launch may hold rays of every kind. Runs
  // write disjoint texels, so their launches need no barrier between them.
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_RAY_TRACING_KHR, rayPipeline);
  const uint64_t maxWidth = std::min<uint64_t>(
      65535u, uint64_t(limits.maxComputeWorkGroupCount[0]) * limits.maxComputeWorkGroupSize[0]);
  const uint64_t maxHeight = std::min<uint64_t>(
      65535u, uint64_t(limits.maxComputeWorkGroupCount[1]) * limits.maxComputeWorkGroupSize[1]);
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
    const uint64_t totalRays = runTexels * samples + (swept ? runTexels : 0) + runTexels;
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
      fn.vkCmdTraceRaysKHR(cmd, &raygenRegion, &missRegion, &hitRegion, &callableRegion, width,
                           height, 1);
      first += count;
    }
  }
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
  fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR,
                          VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &barrier, 0, nullptr, 0,
                          nullptr);

  // Costs and histograms: one invocation per track, the groups on a 2D grid.
  fn.vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, costPipeline);
  fn.vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipelineLayout, 0, 1,
                             &descriptorSets[0], 0, nullptr);
  const uint32_t groups =
      (trackCount + CT_EVAL_COSTS_WORKGROUP_SIZE - 1) / CT_EVAL_COSTS_WORKGROUP_SIZE;
  const uint32_t groupsX = std::min(groups, std::min(limits.maxComputeWorkGroupCount[0], 65535u));
  const uint32_t groupsY = (groups + groupsX - 1) / groupsX;
  fn.vkCmdDispatch(cmd, groupsX, groupsY, 1);

  // Everything written is read next by the host (mapped) or copied out (staged texture).
  barrier.srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT;
  barrier.dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT;
  fn.vkCmdPipelineBarrier(
      cmd, VK_PIPELINE_STAGE_RAY_TRACING_SHADER_BIT_KHR | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
      VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &barrier, 0, nullptr, 0,
      nullptr);
}

Result<EvaluationResult> VulkanTrackEvaluator::DeviceState::collect(const EvaluationRequest& r) {
  const size_t trackCount = r.tracks->size();
  const int R = r.histogramResolution;

  costs.resize(trackCount * CT_EVAL_COSTS_PER_TRACK);
  if (Status s = costBuffer->download(costs.data(), costs.size() * sizeof(float)); !s) return s;
  std::array<uint32_t, CT_EVAL_HISTOGRAM_WORDS> words{};
  if (Status s = histogramBuffer->download(words.data(), sizeof(words)); !s) return s;

  EvaluationResult result;
  result.histograms = HalfAxisHistograms::zeros(R);
  for (int i = 0; i < 4 * R; ++i) {
    result.histograms.fail[i] = words[i];
    result.histograms.success[i] = words[CT_EVAL_HISTOGRAM_SUCCESS_OFFSET + i];
  }
  result.occludedRays = words[CT_EVAL_OCCLUDED_COUNT_OFFSET];
  result.collidedRays = words[CT_EVAL_COLLIDED_COUNT_OFFSET];
  result.crossedSteps = words[CT_EVAL_CROSSED_COUNT_OFFSET];
  result.rayCount = static_cast<uint64_t>(trackCount) * r.steps * r.raysPerStep();

  if (r.wantVisibilityTexture) {
    texels.resize(trackCount * r.steps);
    if (Status s = textureBuffer->download(texels.data(), texels.size() * sizeof(uint32_t)); !s)
      return s;
    VisibilityTexture& t = result.visibilityTexture;
    t.tracks = static_cast<int>(trackCount);
    t.steps = r.steps;
    t.occluded.resize(texels.size());
    t.collided.resize(texels.size());
    t.crossed.resize(texels.size());
    for (size_t i = 0; i < texels.size(); ++i) {
      t.occluded[i] = static_cast<uint8_t>(texels[i] & 0xFFu);
      t.collided[i] = static_cast<uint8_t>((texels[i] >> 8) & 0xFFu);
      t.crossed[i] = (texels[i] & CT_EVAL_TEXEL_CROSSED) != 0u ? 1 : 0;
    }
  }

  const CostWeights& w = r.costs.weights;
  const bool scoreTransition = r.scoresTransition();
  const double horizon = r.horizon();
  result.costs.resize(trackCount);
  for (size_t j = 0; j < trackCount; ++j) {
    const float* raw = &costs[j * CT_EVAL_COSTS_PER_TRACK];
    double distanceRange = raw[CT_EVAL_COST_DISTANCE_RANGE];
    const Vec3 sampledTangent = WorldTrack::sampledStartTangent(key.tracks[j], r.transform);
    if (raw[CT_EVAL_COST_DISTANCE_RANGE_AMBIGUOUS] != 0.0f) {
      // A camera point within the margin of a bound: the CPU evaluator's arithmetic.
      const WorldTrack track = WorldTrack::fromRequest(r, j);
      distanceRange = 0;
      for (int k = 1; k <= r.steps; ++k) {
        const Vec3 position = track.position(static_cast<double>(k) / r.steps);
        distanceRange += distanceRangeCost((r.sphereCentres[k] - position).norm(),
                                           r.costs.distanceMin, r.costs.distanceMax) *
                         weightDt[k];
      }
    }
    CostBreakdown& c = result.costs[j];
    c.occlusion = w.occlusion * raw[CT_EVAL_COST_OCCLUSION];
    c.collision = w.collision * raw[CT_EVAL_COST_COLLISION];
    c.distanceRange = w.distanceRange * distanceRange;
    c.viewAngle = w.viewAngle * raw[CT_EVAL_COST_VIEW_ANGLE];
    c.distanceChange = w.distanceChange * raw[CT_EVAL_COST_DISTANCE_CHANGE];
    c.transition = scoreTransition
                       ? transitionCost(r.playedVelocity, sampledTangent / horizon, w.transition)
                       : 0.0;
    c.total = c.sum();
  }
  result.bestTrack = lowestCostTrack(result.costs);
  return result;
}

VulkanTrackEvaluator::VulkanTrackEvaluator() = default;
VulkanTrackEvaluator::~VulkanTrackEvaluator() = default;

uint64_t VulkanTrackEvaluator::preparationCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return preparationCount_;
}

Result<EvaluationResult> VulkanTrackEvaluator::evaluate(const RaySnapshot& scene,
                                                        const EvaluationRequest& request) {
  if (Status s = request.validate(); !s) return s;
  const auto* snapshot = dynamic_cast<const VulkanRaySnapshot*>(&scene.traced());
  if (!snapshot)
    return invalidArgument(
        "vulkan track evaluator: the scene snapshot is not a VulkanRaySnapshot; the GPU "
        "evaluator traces only scenes on the Vulkan ray backend (use the CPU evaluator for "
        "any other)");
  const std::shared_ptr<VulkanContext>& context = snapshot->context();
  if (!context) return invalidArgument("vulkan track evaluator: the snapshot has no context");
  // The TLAS of the scene (set 0) and of each motion slice (set s), and the runs of
  // consecutive steps that trace the same one (EvaluationRequest::motionSliceOfStep).
  std::array<VkAccelerationStructureKHR, kMaxSceneSets> tlases{};
  tlases[0] = snapshot->tlas();
  for (size_t i = 0; i < request.motionSlices.size(); ++i) {
    const auto* slice = dynamic_cast<const VulkanRaySnapshot*>(&request.motionSlices[i]->traced());
    if (!slice || slice->context() != context)
      return invalidArgument("motionSlices: slice " + std::to_string(i + 1) +
                             " is not a VulkanRaySnapshot of the scene's device");
    tlases[i + 1] = slice->tlas();
  }
  const std::vector<EvaluationRequest::SliceRun> runs = request.motionSliceRuns();
  // One end for every probe of the plan, as the CPU evaluator takes it.
  float probeTopY = insideProbeTopY(scene);
  for (const RaySnapshotPtr& slice : request.motionSlices)
    probeTopY = std::max(probeTopY, insideProbeTopY(*slice));

  std::lock_guard<std::mutex> lock(mutex_);
  try {
    if (context->isDeviceLost()) return context->deviceLostStatus("vulkan track evaluator");
    if (!device_ || device_->context != context) {
      // A scene on another device (or the first plan): pipelines for that one.
      device_.reset();
      auto state = std::make_unique<DeviceState>(context);
      if (Status s = state->createPipelines(); !s) return errorIn(s, "pipelines");
      device_ = std::move(state);
    }
    DeviceState& d = *device_;
    if (!d.matches(request)) {
      if (Status s = d.prepare(request); !s) return errorIn(s, "track set upload");
      ++preparationCount_;
    }
    if (Status s = d.uploadPlan(request, probeTopY); !s) return errorIn(s, "plan upload");
    for (size_t set = 0; set <= request.motionSlices.size(); ++set)
      d.writeDescriptors(d.descriptorSets[set], tlases[set]);
    const uint32_t trackCount = static_cast<uint32_t>(request.tracks->size());
    const uint32_t samples = static_cast<uint32_t>(request.targetSamples());
    const bool swept = request.sweptCollision;
    if (Status s = context->submitAndWait(
            [&](VkCommandBuffer cmd) { d.record(cmd, trackCount, samples, swept, runs); },
            "track evaluation");
        !s)
      return errorIn(s, "evaluation");
    Result<EvaluationResult> result = d.collect(request);
    if (!result) return errorIn(result.status(), "read-back");
    return result;
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::OutOfMemory, "vulkan track evaluator: out of memory");
  } catch (const std::exception& e) {
    return Status(StatusCode::Internal, std::string("vulkan track evaluator: ") + e.what());
  }
}

}  // namespace cinetrack
