/* SPDX-License-Identifier: MIT */
#pragma once
// The Vulkan ray-tracing ray backend: one bottom-level acceleration structure per mesh,
// the static instances split by the tie rule's marking (VulkanStaticOccluders.h), a
// top-level structure over the occluding instances rebuilt (or refitted, when only moving
// transforms changed) on commit, and classification through a ray-tracing pipeline
// (shaders/classify.rgen). Same interface and answers as EmbreeRayBackend; design notes
// in backends/vulkan_rt/README.md.

#include <cstddef>
#include <cstdint>
#include <memory>

#include "backends/vulkan_rt/VulkanContext.h"
#include "backends/vulkan_rt/VulkanPipelines.h"
#include "sdk/core/Status.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

// An immutable committed world: its own top-level structure, instance buffer and
// references on every bottom-level structure it instances, alive while anyone holds the
// snapshot (the backend may be gone).
class VulkanRaySnapshot final : public RaySnapshot {
 public:
  struct Impl;
  explicit VulkanRaySnapshot(std::unique_ptr<Impl> impl);
  ~VulkanRaySnapshot() override;

  // Uploads the rays, launches the classification pipeline and reads the classes back;
  // batches larger than one launch allows are split. Thread-safe. On a failure (device
  // lost, out of memory) every class of the batch is Occluded, the conservative answer,
  // and a lost context stays lost, so the next commit reports it too; classifyChecked
  // also returns the Status (DeviceLost, OutOfMemory). A snapshot without occluding
  // instances answers Visible without the GPU, and so answers OK even on a lost device.
  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override;
  Status classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                         RayClass* classes) const override;

  // The top-level structure over every occluder (none is a valid, empty one).
  VkAccelerationStructureKHR tlas() const;
  // tlas() and the buffer a shader tracing it binds as its tie-free edge heights
  // (CT_CLASSIFY_BINDING_TIE_FREE_EDGES in shaders/ShaderBindings.h; always a buffer).
  TracedScene tracedScene() const;
  VkDeviceAddress tlasDeviceAddress() const;
  // Instances in tlas(): the static occluders' parts (one or two per instance) and the
  // moving occluders; kInstanceNotOccluder ones are left out.
  uint32_t instanceCount() const;
  std::shared_ptr<VulkanContext> context() const;

 private:
  std::unique_ptr<Impl> impl_;
};

class VulkanRayBackend final : public RayBackend {
 public:
  // Builds the classification pipeline on the context's device. The tie-free marking of
  // static commits runs on pool's tasks when one is given, else on the committing thread.
  static Result<std::unique_ptr<VulkanRayBackend>> create(std::shared_ptr<VulkanContext> context,
                                                          WorkerPoolPtr pool = nullptr);
  ~VulkanRayBackend() override;

  VulkanRayBackend(const VulkanRayBackend&) = delete;
  VulkanRayBackend& operator=(const VulkanRayBackend&) = delete;

  const char* name() const override { return "vulkan_rt"; }

  Status addMesh(MeshId id, MeshDataPtr mesh) override;
  void removeMesh(MeshId id) override;
  Status addInstance(InstanceId id, MeshId mesh, const Mat4& transform, uint32_t flags) override;
  void setTransform(InstanceId id, const Mat4& transform) override;
  void removeInstance(InstanceId id) override;
  // DeviceLost once the device is lost; OutOfMemory when the GPU is full. A failed commit
  // leaves the previous snapshot current and the edits pending. A commit after an edit to
  // a static occluder marks every static occluder again (kInstanceDynamic, RayTypes.h).
  Result<RaySnapshotPtr> commit() override;

  const std::shared_ptr<VulkanContext>& context() const;

  // For tests and benchmarks: how many top-level builds and refits commits made.
  uint64_t topLevelBuildCount() const;
  uint64_t topLevelRefitCount() const;
  // How many commits split the static occluders, and how many triangles the last split
  // traces as tie-free.
  uint64_t staticBuildCount() const;
  size_t staticTieFreeTriangleCount() const;
  // Caps the rays per launch of snapshots committed from now on (0 = the device's
  // limits), so tests can exercise the splitting of large batches with small ones.
  void setMaxRaysPerLaunchForTesting(size_t rays);

 private:
  struct Impl;
  explicit VulkanRayBackend(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace cinetrack
