/* SPDX-License-Identifier: MIT */
#pragma once
// One headless Vulkan device with ray-tracing pipelines, shared (shared_ptr) by the ray
// backend, its snapshots and the GPU track evaluator. Everything Vulkan that cinetrack
// creates holds a reference on its context, so the device is destroyed last.
//
// The loader (libvulkan.so.1) is opened at run time, not linked: a machine without
// Vulkan still loads the library, and create() reports BackendUnavailable. Every entry
// point is therefore a pointer: instance-level ones stay inside the .cpp, device-level
// ones (core and extension) are in fn(). VK_NO_PROTOTYPES keeps the prototypes out, so a
// direct vkCmdFoo call does not link by accident.
//
// Thread safety: everything here may be called from any thread. The queue and the one
// command pool are used only inside submitAndWait(), which serialises its callers.

#ifndef VK_NO_PROTOTYPES
#define VK_NO_PROTOTYPES
#endif
#include <vulkan/vulkan.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "sdk/core/Status.h"

namespace cinetrack {

struct VulkanInstanceFunctions;  // VulkanDeviceSelection.h

// Device-level entry points, loaded with vkGetDeviceProcAddr. Add a name to the list and
// it is loaded (a missing one is an error at create()).
#define CINETRACK_VULKAN_DEVICE_FUNCTIONS(X)    \
  X(vkDestroyDevice)                            \
  X(vkGetDeviceQueue)                           \
  X(vkDeviceWaitIdle)                           \
  X(vkQueueSubmit)                              \
  X(vkCreateCommandPool)                        \
  X(vkDestroyCommandPool)                       \
  X(vkAllocateCommandBuffers)                   \
  X(vkFreeCommandBuffers)                       \
  X(vkBeginCommandBuffer)                       \
  X(vkEndCommandBuffer)                         \
  X(vkResetCommandBuffer)                       \
  X(vkCreateFence)                              \
  X(vkDestroyFence)                             \
  X(vkWaitForFences)                            \
  X(vkResetFences)                              \
  X(vkCreateBuffer)                             \
  X(vkDestroyBuffer)                            \
  X(vkGetBufferMemoryRequirements)              \
  X(vkAllocateMemory)                           \
  X(vkFreeMemory)                               \
  X(vkBindBufferMemory)                         \
  X(vkMapMemory)                                \
  X(vkUnmapMemory)                              \
  X(vkGetBufferDeviceAddress)                   \
  X(vkCreateShaderModule)                       \
  X(vkDestroyShaderModule)                      \
  X(vkCreateDescriptorSetLayout)                \
  X(vkDestroyDescriptorSetLayout)               \
  X(vkCreatePipelineLayout)                     \
  X(vkDestroyPipelineLayout)                    \
  X(vkCreateComputePipelines)                   \
  X(vkDestroyPipeline)                          \
  X(vkCreateDescriptorPool)                     \
  X(vkDestroyDescriptorPool)                    \
  X(vkResetDescriptorPool)                      \
  X(vkAllocateDescriptorSets)                   \
  X(vkFreeDescriptorSets)                       \
  X(vkUpdateDescriptorSets)                     \
  X(vkCmdBindPipeline)                          \
  X(vkCmdBindDescriptorSets)                    \
  X(vkCmdPushConstants)                         \
  X(vkCmdDispatch)                              \
  X(vkCmdPipelineBarrier)                       \
  X(vkCmdCopyBuffer)                            \
  X(vkCmdFillBuffer)                            \
  X(vkCmdUpdateBuffer)                          \
  X(vkCreateQueryPool)                          \
  X(vkDestroyQueryPool)                         \
  X(vkCmdResetQueryPool)                        \
  X(vkCmdWriteTimestamp)                        \
  X(vkGetQueryPoolResults)                      \
  X(vkCreateAccelerationStructureKHR)           \
  X(vkDestroyAccelerationStructureKHR)          \
  X(vkGetAccelerationStructureBuildSizesKHR)    \
  X(vkCmdBuildAccelerationStructuresKHR)        \
  X(vkGetAccelerationStructureDeviceAddressKHR) \
  X(vkCreateRayTracingPipelinesKHR)             \
  X(vkGetRayTracingShaderGroupHandlesKHR)       \
  X(vkCmdTraceRaysKHR)

struct VulkanFunctions {
#define CINETRACK_DECLARE_VULKAN_FUNCTION(name) PFN_##name name = nullptr;
  CINETRACK_VULKAN_DEVICE_FUNCTIONS(CINETRACK_DECLARE_VULKAN_FUNCTION)
#undef CINETRACK_DECLARE_VULKAN_FUNCTION
};

// One message of the validation layer (or another debug-utils source).
struct VulkanValidationMessage {
  VkDebugUtilsMessageSeverityFlagBitsEXT severity;
  std::string id;  // the message id name, e.g. "VUID-vkCmdTraceRaysKHR-..."
  std::string text;
  bool suppressed;  // its id is in VulkanContextOptions::suppressedMessageIds
};

struct VulkanContextOptions {
  // lavapipe and other CPU implementations are far slower than Embree: only an explicit
  // choice of the Vulkan backend (and the tests) accept them.
  bool acceptCpuDevice = false;
  // Enables VK_LAYER_KHRONOS_validation and a debug-utils messenger. create() fails with
  // BackendUnavailable when the layer is not installed.
  bool enableValidation = false;
  // Called for each validation message of warning or error severity, from whichever
  // thread made the Vulkan call; may be empty. Errors are also counted
  // (validationErrorCount) whether or not a callback is set.
  std::function<void(const VulkanValidationMessage&)> onValidationMessage;
  // Message id names counted as suppressed instead of as errors or warnings: for
  // messages an older layer raises wrongly against a newer driver. Keep each with its
  // reason where the list is written.
  std::vector<std::string> suppressedMessageIds;
  // How long submitAndWait waits for the GPU before calling the device lost.
  uint64_t fenceTimeoutNs = 120'000'000'000ull;
  // Device-local buffers are never mapped, even where the memory is host-visible
  // (lavapipe, resizable BAR), so tests exercise the staging path real GPUs take.
  bool forceStagingUploads = false;
  // The loader to open; tests name a missing one to reach the "no Vulkan" path.
  std::string loaderLibrary = "libvulkan.so.1";
};

// What the probe saw of one physical device.
struct VulkanDeviceInfo {
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  uint32_t apiVersion = 0;
  bool supportsRayTracing = false;  // every extension and feature this backend needs
  std::string missing;              // what it lacks, when it does not

  bool isCpu() const { return type == VK_PHYSICAL_DEVICE_TYPE_CPU; }
};

// "discrete GPU", "CPU", ...
const char* vulkanDeviceTypeName(VkPhysicalDeviceType type);
// "VK_ERROR_DEVICE_LOST", ...
const char* vulkanResultName(VkResult result);

class VulkanContext : public std::enable_shared_from_this<VulkanContext> {
 public:
  // Picks the best device with ray-tracing pipelines, acceleration structures, deferred
  // host operations and buffer device addresses (Vulkan 1.2 or later): discrete GPU,
  // then integrated, virtual, other; a CPU device only with acceptCpuDevice.
  // BackendUnavailable (with the reason) when there is no loader, no driver or no
  // suitable device.
  static Result<std::shared_ptr<VulkanContext>> create(const VulkanContextOptions& options);

  // Lists the devices the loader reports, without creating one. BackendUnavailable when
  // there is no loader or no driver.
  static Result<std::vector<VulkanDeviceInfo>> probeDevices(
      const std::string& loaderLibrary = "libvulkan.so.1");

  ~VulkanContext();
  VulkanContext(const VulkanContext&) = delete;
  VulkanContext& operator=(const VulkanContext&) = delete;

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physicalDevice_; }
  VkDevice device() const { return device_; }
  // Submit only through submitAndWait: the queue is externally synchronised.
  VkQueue queue() const { return queue_; }
  uint32_t queueFamily() const { return queueFamily_; }
  const VulkanFunctions& fn() const { return fn_; }

  VkPhysicalDeviceType deviceType() const { return properties_.properties.deviceType; }
  bool isCpuDevice() const { return deviceType() == VK_PHYSICAL_DEVICE_TYPE_CPU; }
  std::string deviceName() const { return properties_.properties.deviceName; }
  std::string driverName() const { return vulkan12Properties_.driverName; }
  std::string driverInfo() const { return vulkan12Properties_.driverInfo; }
  uint32_t apiVersion() const { return properties_.properties.apiVersion; }
  // One line for logs: "NVIDIA H100 (discrete GPU, NVIDIA 550.54, Vulkan 1.3.277)".
  std::string describe() const;

  const VkPhysicalDeviceLimits& limits() const { return properties_.properties.limits; }
  const VkPhysicalDeviceRayTracingPipelinePropertiesKHR& rayTracingProperties() const {
    return rayTracingProperties_;
  }
  const VkPhysicalDeviceAccelerationStructurePropertiesKHR& accelerationStructureProperties()
      const {
    return accelerationStructureProperties_;
  }
  const VkPhysicalDeviceMemoryProperties& memoryProperties() const { return memoryProperties_; }
  // Optional features, enabled when the device has them.
  bool hasScalarBlockLayout() const { return scalarBlockLayout_; }
  bool hasShaderInt64() const { return shaderInt64_; }
  bool stagingForced() const { return options_.forceStagingUploads; }

  // A memory type index among typeBits with every required flag, preferring one that
  // also has the preferred flags; -1 when none.
  int findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                     VkMemoryPropertyFlags preferred) const;

  // Records commands with `record` into a one-shot command buffer, submits it and waits
  // (fenceTimeoutNs). Serialised: `record` must not call submitAndWait (or anything that
  // uploads through staging) itself. `what` names the operation in error messages.
  // DeviceLost when the device is (or was earlier) lost; every later call fails the same.
  Status submitAndWait(const std::function<void(VkCommandBuffer)>& record,
                       std::string_view what = "submit");

  // A module of an embedded shader (shaders/<name>, e.g. "classify.rgen"); the caller
  // destroys it with fn().vkDestroyShaderModule.
  Result<VkShaderModule> createShaderModule(std::string_view name) const;

  // A Status for a failed Vulkan call: OutOfMemory for the out-of-memory results,
  // DeviceLost for VK_ERROR_DEVICE_LOST (which also marks the context lost), Internal
  // otherwise.
  Status statusOf(VkResult result, std::string_view what) const;

  bool isDeviceLost() const { return lost_.load(); }
  // The device-lost Status every call returns once the device is lost.
  Status deviceLostStatus(std::string_view what) const;
  // From now on every submit fails as if the GPU had been lost (for tests).
  void injectDeviceLossForTesting();

  // Validation messages of error severity seen so far, suppressed ones excluded.
  uint64_t validationErrorCount() const { return validationErrors_.load(); }
  uint64_t validationWarningCount() const { return validationWarnings_.load(); }
  bool validationEnabled() const { return options_.enableValidation; }

 private:
  VulkanContext() = default;
  // The steps of create(), in order; each leaves what it made for the destructor.
  Status initialise(const VulkanContextOptions& options);
  Status createInstance(VulkanInstanceFunctions& f);  // the loader, instance, messenger
  void readDeviceProperties(const VulkanInstanceFunctions& f);
  Status createDevice(const VulkanInstanceFunctions& f, const std::string& name);
  Status loadDeviceFunctions(const VulkanInstanceFunctions& f);
  Status createSubmitObjects();  // the queue, command pool, command buffer and fence
  void markLost(std::string reason) const;
  static VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(
      VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT types,
      const VkDebugUtilsMessengerCallbackDataEXT* data, void* self);

  VulkanContextOptions options_;
  PFN_vkGetInstanceProcAddr getInstanceProcAddr_ = nullptr;
  PFN_vkDestroyInstance destroyInstance_ = nullptr;
  PFN_vkDestroyDebugUtilsMessengerEXT destroyMessenger_ = nullptr;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  uint32_t queueFamily_ = 0;
  VulkanFunctions fn_;

  VkPhysicalDeviceProperties2 properties_{};
  VkPhysicalDeviceVulkan12Properties vulkan12Properties_{};
  VkPhysicalDeviceRayTracingPipelinePropertiesKHR rayTracingProperties_{};
  VkPhysicalDeviceAccelerationStructurePropertiesKHR accelerationStructureProperties_{};
  VkPhysicalDeviceMemoryProperties memoryProperties_{};
  bool scalarBlockLayout_ = false;
  bool shaderInt64_ = false;

  std::mutex submitMutex_;
  VkCommandPool commandPool_ = VK_NULL_HANDLE;
  VkCommandBuffer commandBuffer_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;

  mutable std::atomic<bool> lost_{false};
  mutable std::mutex lostMutex_;
  mutable std::string lostReason_;

  std::atomic<uint64_t> validationErrors_{0};
  std::atomic<uint64_t> validationWarnings_{0};
};

// A buffer and its own memory allocation, freed on destruction. Host-visible buffers are
// mapped for their whole life. Holds its context alive.
class VulkanBuffer {
 public:
  // usage: what the buffer is for. Device-local buffers get TRANSFER_SRC and TRANSFER_DST
  // added (for the staging path); SHADER_DEVICE_ADDRESS usage allocates the memory with
  // the device-address flag. hostVisible: host-visible, coherent memory (preferring
  // cached), mapped; otherwise device-local memory, mapped only where it happens to be
  // host-visible and staging is not forced.
  static Result<std::unique_ptr<VulkanBuffer>> create(std::shared_ptr<VulkanContext> context,
                                                      VkDeviceSize size, VkBufferUsageFlags usage,
                                                      bool hostVisible);
  ~VulkanBuffer();
  VulkanBuffer(const VulkanBuffer&) = delete;
  VulkanBuffer& operator=(const VulkanBuffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  // 0 unless created with SHADER_DEVICE_ADDRESS usage.
  VkDeviceAddress deviceAddress() const { return address_; }
  // The persistent mapping; null when the memory is not mapped (use upload/download).
  void* map() const { return mapped_; }

  // Copies bytes in or out, through a mapped pointer when there is one, else through a
  // temporary staging buffer and a transfer on the queue (submitAndWait: not from inside
  // a recording callback). The staged upload ends with a barrier that makes the data
  // visible to every later command.
  Status upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset = 0);
  Status download(void* data, VkDeviceSize bytes, VkDeviceSize offset = 0) const;

 private:
  VulkanBuffer() = default;
  // Allocates, binds and (where create() says so) maps the memory of buffer_.
  Status allocateMemory(VkBufferUsageFlags usage, bool hostVisible);
  std::shared_ptr<VulkanContext> context_;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  VkDeviceAddress address_ = 0;
  void* mapped_ = nullptr;
};

// A zeroed Vulkan struct with its sType set (brace-initialising only sType would trip
// -Wmissing-field-initializers).
template <typename T>
T vulkanStruct(VkStructureType type) {
  T value{};
  value.sType = type;
  return value;
}

// Records one global memory barrier: what srcStages wrote with srcAccess becomes visible
// to dstAccess in dstStages.
inline void recordMemoryBarrier(const VulkanFunctions& fn, VkCommandBuffer cmd,
                                VkPipelineStageFlags srcStages, VkAccessFlags srcAccess,
                                VkPipelineStageFlags dstStages, VkAccessFlags dstAccess) {
  auto barrier = vulkanStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
  barrier.srcAccessMask = srcAccess;
  barrier.dstAccessMask = dstAccess;
  fn.vkCmdPipelineBarrier(cmd, srcStages, dstStages, 0, 1, &barrier, 0, nullptr, 0, nullptr);
}

inline VkDeviceSize alignUp(VkDeviceSize value, VkDeviceSize alignment) {
  return alignment ? (value + alignment - 1) / alignment * alignment : value;
}

}  // namespace cinetrack
