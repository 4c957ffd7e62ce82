/* SPDX-License-Identifier: MIT */
#pragma once
// What VulkanTrackEvaluator keeps on one device, and the steps of one evaluation on it:
// the pipelines and descriptor sets (VulkanEvaluationDevice.cpp), the track-set and
// per-plan uploads and the read-back (VulkanEvaluationData.cpp). Internal to the
// evaluator; its mutex serialises every call.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "backends/vulkan_rt/VulkanContext.h"
#include "backends/vulkan_rt/VulkanPipelines.h"
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"
#include "sdk/evaluator/PreparedTrackSetKey.h"
#include "sdk/ray/RayTypes.h"
#include "shaders/ShaderBindings.h"

namespace cinetrack {

// Descriptor sets: one for the scene and one per motion slice a request may carry, each
// binding its own TLAS with the same buffers.
constexpr uint32_t kMaxEvaluationSceneSets = 1 + kMaxMotionSlices;

struct VulkanTrackEvaluator::DeviceState {
  std::shared_ptr<VulkanContext> context;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout pipelineLayout = VK_NULL_HANDLE;
  std::unique_ptr<VulkanRaygenPipeline> rayPipeline;
  VkPipeline costPipeline = VK_NULL_HANDLE;
  VkDescriptorPool descriptorPool = VK_NULL_HANDLE;
  std::array<VkDescriptorSet, kMaxEvaluationSceneSets> descriptorSets{};

  // The prepared track set: what it is valid for, and the host's double-precision copy
  // of the canonical positions for the distance-range recomputation.
  bool prepared = false;
  PreparedTrackSetKey key;
  std::unique_ptr<VulkanBuffer> canonicalBuffer, startTangentBuffer, binBuffer;
  std::unique_ptr<VulkanBuffer> textureBuffer, costBuffer;

  std::unique_ptr<VulkanBuffer> stepBuffer, targetBuffer, planBuffer, histogramBuffer;

  // Per plan, on the host; kept to reuse their capacity.
  std::vector<shader::TrackEvaluationStep> stepData;
  std::vector<float> targets;
  std::vector<double> weightDt;
  std::vector<float> costs;
  std::vector<uint32_t> texels;

  explicit DeviceState(std::shared_ptr<VulkanContext> c) : context(std::move(c)) {}
  ~DeviceState();
  DeviceState(const DeviceState&) = delete;
  DeviceState& operator=(const DeviceState&) = delete;

  // VulkanEvaluationDevice.cpp
  Status createPipelines();
  void writeDescriptors(VkDescriptorSet set, const TracedScene& scene);
  // Each run's steps are traced with descriptorSets[run.slice].
  void record(VkCommandBuffer cmd, uint32_t trackCount, uint32_t samples,
              uint32_t raysBeyondTargets,
              const std::vector<EvaluationRequest::SliceRun>& runs) const;

  // VulkanEvaluationData.cpp
  bool matches(const EvaluationRequest& r) const { return prepared && key.matches(r); }
  Status prepare(const EvaluationRequest& r);
  // probeTopY: where the plan's inside probes end (above the scene and every slice).
  Status uploadPlan(const EvaluationRequest& r, float probeTopY);
  Result<EvaluationResult> collect(const EvaluationRequest& r);

 private:
  Status createDescriptorSets();
  Status createCostPipeline();
  void clearOutputs(VkCommandBuffer cmd, uint32_t trackCount) const;
  void traceRuns(VkCommandBuffer cmd, uint32_t trackCount, uint32_t samples,
                 uint32_t raysBeyondTargets,
                 const std::vector<EvaluationRequest::SliceRun>& runs) const;
  void dispatchCosts(VkCommandBuffer cmd, uint32_t trackCount) const;
  // Grows a buffer to at least bytes (never shrinks: plans of one tracker keep their size).
  Status ensureBuffer(std::unique_ptr<VulkanBuffer>& buffer, VkDeviceSize bytes,
                      VkBufferUsageFlags usage, bool hostVisible);
  Status uploadStepsAndTargets();
  Status downloadTexels(const EvaluationRequest& r);  // into texels
  // From texels, already downloaded.
  Status readVisibilityTexture(const EvaluationRequest& r, EvaluationResult& result);
  double exactDistanceRange(const EvaluationRequest& r, size_t track) const;
  double exactOcclusion(const EvaluationRequest& r, size_t track) const;  // from texels
};

}  // namespace cinetrack
