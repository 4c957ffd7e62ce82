/* SPDX-License-Identifier: MIT */
#pragma once
// The ray backend's classification (shaders/classify.rgen): rays in, one class per ray
// out, through reusable workspaces so concurrent callers never share buffers.

#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

#include "backends/vulkan_rt/VulkanContext.h"
#include "backends/vulkan_rt/VulkanPipelines.h"
#include "sdk/core/Status.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack {

// Buffers and a descriptor set for one classify launch at a time; reused across calls.
struct ClassifyWorkspace {
  std::shared_ptr<VulkanContext> context;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::unique_ptr<VulkanBuffer> rays;
  std::unique_ptr<VulkanBuffer> classes;
  size_t capacity = 0;

  ~ClassifyWorkspace() {
    if (pool) context->fn().vkDestroyDescriptorPool(context->device(), pool, nullptr);
  }
};

// Thread-safe: classify() takes an idle workspace (or makes one) and submits through
// VulkanContext::submitAndWait.
class ClassifyPipeline {
 public:
  static Result<std::shared_ptr<ClassifyPipeline>> create(std::shared_ptr<VulkanContext> context);
  ~ClassifyPipeline();
  ClassifyPipeline(const ClassifyPipeline&) = delete;
  ClassifyPipeline& operator=(const ClassifyPipeline&) = delete;

  // Classifies count rays against scene in launches of at most maxRaysPerLaunch rays.
  Status classify(const TracedScene& scene, const RayQuery* rays, size_t count, float epsilon,
                  RayClass* classes, size_t maxRaysPerLaunch) const;
  // The most rays one launch may hold on this device (at most 2 M).
  size_t deviceMaxRaysPerLaunch() const;

 private:
  ClassifyPipeline() = default;
  Status initialise();
  Result<std::unique_ptr<ClassifyWorkspace>> acquire(size_t rays) const;
  Result<std::unique_ptr<ClassifyWorkspace>> createWorkspace() const;
  Status growWorkspace(ClassifyWorkspace& workspace, size_t rays) const;
  void release(std::unique_ptr<ClassifyWorkspace> workspace) const;
  void writeDescriptors(const ClassifyWorkspace& workspace, const TracedScene& scene,
                        size_t count) const;
  Status launch(ClassifyWorkspace& workspace, const TracedScene& scene, const RayQuery* rays,
                size_t count, float epsilon, RayClass* classes) const;

  std::shared_ptr<VulkanContext> context_;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  std::unique_ptr<VulkanRaygenPipeline> pipeline_;

  mutable std::mutex idleMutex_;
  mutable std::vector<std::unique_ptr<ClassifyWorkspace>> idle_;
};

}  // namespace cinetrack
