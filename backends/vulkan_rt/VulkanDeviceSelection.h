/* SPDX-License-Identifier: MIT */
#pragma once
// What VulkanContext does before it has a device: opens the loader, creates the instance,
// inspects every physical device for what the backend needs (README.md, "Device
// choice") and picks one.

#include <string>
#include <vector>

#include "backends/vulkan_rt/VulkanContext.h"
#include "sdk/core/Status.h"

namespace cinetrack {

inline constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
inline constexpr const char* kRequiredDeviceExtensions[] = {
    VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME,
    VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME,
    VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME,
    // The tie rule's one-traversal query (shaders/surface_ties.glsl).
    VK_KHR_RAY_QUERY_EXTENSION_NAME,
};

// The loader's one exported entry point everything else is reached through. The library
// is never closed: drivers may keep threads running that still use it.
Result<PFN_vkGetInstanceProcAddr> openVulkanLoader(const std::string& library);

template <typename Fn>
Fn instanceFunction(PFN_vkGetInstanceProcAddr get, VkInstance instance, const char* name) {
  return reinterpret_cast<Fn>(get(instance, name));
}

// "1.3.277"
std::string vulkanVersionString(uint32_t version);

// The instance-level functions the context needs, looked up once per instance.
struct VulkanInstanceFunctions {
  PFN_vkDestroyInstance destroyInstance = nullptr;
  PFN_vkEnumeratePhysicalDevices enumeratePhysicalDevices = nullptr;
  PFN_vkGetPhysicalDeviceProperties2 getProperties2 = nullptr;
  PFN_vkGetPhysicalDeviceFeatures2 getFeatures2 = nullptr;
  PFN_vkGetPhysicalDeviceQueueFamilyProperties getQueueFamilies = nullptr;
  PFN_vkGetPhysicalDeviceMemoryProperties getMemoryProperties = nullptr;
  PFN_vkEnumerateDeviceExtensionProperties enumerateDeviceExtensions = nullptr;
  PFN_vkCreateDevice createDevice = nullptr;
  PFN_vkGetDeviceProcAddr getDeviceProcAddr = nullptr;

  // False when any is missing.
  bool load(PFN_vkGetInstanceProcAddr get, VkInstance instance);
};

bool hasInstanceLayer(PFN_vkGetInstanceProcAddr get, const char* layer);

// A Vulkan 1.2 instance; with validation, the validation layer and debug utils enabled
// and messengerInfo chained, so instance creation and destruction are validated too.
Result<VkInstance> createVulkanInstance(PFN_vkGetInstanceProcAddr get, bool validation,
                                        const VkDebugUtilsMessengerCreateInfoEXT* messengerInfo);

// The feature structures this backend queries and enables, chained.
struct VulkanFeatureChain {
  VkPhysicalDeviceFeatures2 features =
      vulkanStruct<VkPhysicalDeviceFeatures2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2);
  VkPhysicalDeviceVulkan12Features vulkan12 = vulkanStruct<VkPhysicalDeviceVulkan12Features>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES);
  VkPhysicalDeviceAccelerationStructureFeaturesKHR accelerationStructure =
      vulkanStruct<VkPhysicalDeviceAccelerationStructureFeaturesKHR>(
          VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_FEATURES_KHR);
  VkPhysicalDeviceRayTracingPipelineFeaturesKHR rayTracingPipeline =
      vulkanStruct<VkPhysicalDeviceRayTracingPipelineFeaturesKHR>(
          VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_FEATURES_KHR);
  VkPhysicalDeviceRayQueryFeaturesKHR rayQuery = vulkanStruct<VkPhysicalDeviceRayQueryFeaturesKHR>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_QUERY_FEATURES_KHR);

  VulkanFeatureChain() {
    features.pNext = &vulkan12;
    vulkan12.pNext = &accelerationStructure;
    accelerationStructure.pNext = &rayTracingPipeline;
    rayTracingPipeline.pNext = &rayQuery;
  }
  VulkanFeatureChain(const VulkanFeatureChain&) = delete;
  VulkanFeatureChain& operator=(const VulkanFeatureChain&) = delete;
};

struct VulkanDeviceCandidate {
  VkPhysicalDevice device = VK_NULL_HANDLE;
  VulkanDeviceInfo info;
  uint32_t queueFamily = 0;  // a queue family with compute, when info.supportsRayTracing
};

// Every physical device the instance reports, inspected.
Result<std::vector<VulkanDeviceCandidate>> enumerateDeviceCandidates(
    const VulkanInstanceFunctions& f, VkInstance instance);

// The best candidate that qualifies: discrete, integrated, virtual, other; a CPU device
// only with acceptCpuDevice. BackendUnavailable naming why each was rejected otherwise.
Result<const VulkanDeviceCandidate*> pickDevice(
    const std::vector<VulkanDeviceCandidate>& candidates, bool acceptCpuDevice);

}  // namespace cinetrack
