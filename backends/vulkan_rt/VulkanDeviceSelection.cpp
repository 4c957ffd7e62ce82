// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanDeviceSelection.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstring>

namespace cinetrack {

Result<PFN_vkGetInstanceProcAddr> openVulkanLoader(const std::string& library) {
  void* handle = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    return Status(StatusCode::BackendUnavailable,
                  "vulkan: cannot open the Vulkan loader " + library + " (" +
                      (why ? why : "unknown reason") + "); install a Vulkan driver");
  }
  auto getProcAddr =
      reinterpret_cast<PFN_vkGetInstanceProcAddr>(dlsym(handle, "vkGetInstanceProcAddr"));
  if (!getProcAddr)
    return Status(StatusCode::BackendUnavailable,
                  "vulkan: " + library + " does not export vkGetInstanceProcAddr");
  return getProcAddr;
}

std::string vulkanVersionString(uint32_t version) {
  return std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
         std::to_string(VK_API_VERSION_MINOR(version)) + "." +
         std::to_string(VK_API_VERSION_PATCH(version));
}

bool VulkanInstanceFunctions::load(PFN_vkGetInstanceProcAddr get, VkInstance instance) {
  destroyInstance = instanceFunction<PFN_vkDestroyInstance>(get, instance, "vkDestroyInstance");
  enumeratePhysicalDevices =
      instanceFunction<PFN_vkEnumeratePhysicalDevices>(get, instance, "vkEnumeratePhysicalDevices");
  getProperties2 = instanceFunction<PFN_vkGetPhysicalDeviceProperties2>(
      get, instance, "vkGetPhysicalDeviceProperties2");
  getFeatures2 = instanceFunction<PFN_vkGetPhysicalDeviceFeatures2>(get, instance,
                                                                    "vkGetPhysicalDeviceFeatures2");
  getQueueFamilies = instanceFunction<PFN_vkGetPhysicalDeviceQueueFamilyProperties>(
      get, instance, "vkGetPhysicalDeviceQueueFamilyProperties");
  getMemoryProperties = instanceFunction<PFN_vkGetPhysicalDeviceMemoryProperties>(
      get, instance, "vkGetPhysicalDeviceMemoryProperties");
  enumerateDeviceExtensions = instanceFunction<PFN_vkEnumerateDeviceExtensionProperties>(
      get, instance, "vkEnumerateDeviceExtensionProperties");
  createDevice = instanceFunction<PFN_vkCreateDevice>(get, instance, "vkCreateDevice");
  getDeviceProcAddr =
      instanceFunction<PFN_vkGetDeviceProcAddr>(get, instance, "vkGetDeviceProcAddr");
  return destroyInstance && enumeratePhysicalDevices && getProperties2 && getFeatures2 &&
         getQueueFamilies && getMemoryProperties && enumerateDeviceExtensions && createDevice &&
         getDeviceProcAddr;
}

bool hasInstanceLayer(PFN_vkGetInstanceProcAddr get, const char* layer) {
  auto enumerate = instanceFunction<PFN_vkEnumerateInstanceLayerProperties>(
      get, VK_NULL_HANDLE, "vkEnumerateInstanceLayerProperties");
  if (!enumerate) return false;
  uint32_t count = 0;
  if (enumerate(&count, nullptr) != VK_SUCCESS) return false;
  std::vector<VkLayerProperties> layers(count);
  if (enumerate(&count, layers.data()) != VK_SUCCESS) return false;
  return std::any_of(layers.begin(), layers.end(), [&](const VkLayerProperties& l) {
    return std::strcmp(l.layerName, layer) == 0;
  });
}

Result<VkInstance> createVulkanInstance(PFN_vkGetInstanceProcAddr get, bool validation,
                                        const VkDebugUtilsMessengerCreateInfoEXT* messengerInfo) {
  auto enumerateVersion = instanceFunction<PFN_vkEnumerateInstanceVersion>(
      get, VK_NULL_HANDLE, "vkEnumerateInstanceVersion");
  uint32_t loaderVersion = VK_API_VERSION_1_0;
  if (enumerateVersion) enumerateVersion(&loaderVersion);
  if (loaderVersion < VK_API_VERSION_1_2)
    return Status(StatusCode::BackendUnavailable, "vulkan: the loader supports Vulkan " +
                                                      vulkanVersionString(loaderVersion) +
                                                      "; ray tracing needs 1.2 or later");
  auto create = instanceFunction<PFN_vkCreateInstance>(get, VK_NULL_HANDLE, "vkCreateInstance");
  if (!create) return Status(StatusCode::BackendUnavailable, "vulkan: no vkCreateInstance");

  auto app = vulkanStruct<VkApplicationInfo>(VK_STRUCTURE_TYPE_APPLICATION_INFO);
  app.pApplicationName = "cinetrack";
  app.pEngineName = "cinetrack";
  app.apiVersion = VK_API_VERSION_1_2;
  auto info = vulkanStruct<VkInstanceCreateInfo>(VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO);
  info.pApplicationInfo = &app;
  const char* layers[] = {kValidationLayer};
  const char* extensions[] = {VK_EXT_DEBUG_UTILS_EXTENSION_NAME};
  if (validation) {
    info.enabledLayerCount = 1;
    info.ppEnabledLayerNames = layers;
    info.enabledExtensionCount = 1;
    info.ppEnabledExtensionNames = extensions;
    // Chained here too, so instance creation and destruction are validated as well.
    info.pNext = messengerInfo;
  }
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = create(&info, nullptr, &instance);
  if (r != VK_SUCCESS)
    return Status(
        StatusCode::BackendUnavailable,
        std::string("vulkan: vkCreateInstance failed: ") + vulkanResultName(r) +
            (r == VK_ERROR_INCOMPATIBLE_DRIVER ? " (no Vulkan driver is installed)" : ""));
  return instance;
}

namespace {

VulkanDeviceCandidate inspectDevice(const VulkanInstanceFunctions& f, VkPhysicalDevice device) {
  VulkanDeviceCandidate c;
  c.device = device;
  auto properties =
      vulkanStruct<VkPhysicalDeviceProperties2>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
  f.getProperties2(device, &properties);
  c.info.name = properties.properties.deviceName;
  c.info.type = properties.properties.deviceType;
  c.info.apiVersion = properties.properties.apiVersion;

  std::vector<std::string> missing;
  if (c.info.apiVersion < VK_API_VERSION_1_2) missing.push_back("Vulkan 1.2");
  uint32_t count = 0;
  f.enumerateDeviceExtensions(device, nullptr, &count, nullptr);
  std::vector<VkExtensionProperties> extensions(count);
  f.enumerateDeviceExtensions(device, nullptr, &count, extensions.data());
  for (const char* required : kRequiredDeviceExtensions) {
    const bool present =
        std::any_of(extensions.begin(), extensions.end(), [&](const VkExtensionProperties& e) {
          return std::strcmp(e.extensionName, required) == 0;
        });
    if (!present) missing.push_back(required);
  }
  if (missing.empty()) {
    VulkanFeatureChain chain;
    f.getFeatures2(device, &chain.features);
    if (!chain.vulkan12.bufferDeviceAddress) missing.push_back("bufferDeviceAddress");
    if (!chain.accelerationStructure.accelerationStructure)
      missing.push_back("accelerationStructure");
    if (!chain.rayTracingPipeline.rayTracingPipeline) missing.push_back("rayTracingPipeline");
    if (!chain.rayQuery.rayQuery) missing.push_back("rayQuery");
  }
  f.getQueueFamilies(device, &count, nullptr);
  std::vector<VkQueueFamilyProperties> families(count);
  f.getQueueFamilies(device, &count, families.data());
  bool queueFound = false;
  for (uint32_t i = 0; i < count && !queueFound; ++i)
    if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
      c.queueFamily = i;
      queueFound = true;
    }
  if (!queueFound) missing.push_back("a compute queue");

  c.info.supportsRayTracing = missing.empty();
  for (size_t i = 0; i < missing.size(); ++i) c.info.missing += (i ? ", " : "") + missing[i];
  return c;
}

int typeRank(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return 2;
    case VK_PHYSICAL_DEVICE_TYPE_OTHER:
      return 3;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return 4;
    default:
      return 5;
  }
}

}  // namespace

Result<std::vector<VulkanDeviceCandidate>> enumerateDeviceCandidates(
    const VulkanInstanceFunctions& f, VkInstance instance) {
  uint32_t count = 0;
  VkResult r = f.enumeratePhysicalDevices(instance, &count, nullptr);
  if (r != VK_SUCCESS && r != VK_INCOMPLETE)
    return Status(StatusCode::BackendUnavailable,
                  std::string("vulkan: vkEnumeratePhysicalDevices failed: ") + vulkanResultName(r));
  std::vector<VkPhysicalDevice> devices(count);
  r = f.enumeratePhysicalDevices(instance, &count, devices.data());
  if (r != VK_SUCCESS && r != VK_INCOMPLETE)
    return Status(StatusCode::BackendUnavailable,
                  std::string("vulkan: vkEnumeratePhysicalDevices failed: ") + vulkanResultName(r));
  devices.resize(count);
  std::vector<VulkanDeviceCandidate> out;
  for (VkPhysicalDevice d : devices) out.push_back(inspectDevice(f, d));
  return out;
}

Result<const VulkanDeviceCandidate*> pickDevice(
    const std::vector<VulkanDeviceCandidate>& candidates, bool acceptCpuDevice) {
  if (candidates.empty())
    return Status(StatusCode::BackendUnavailable,
                  "vulkan: no Vulkan device (is a driver installed?)");
  const VulkanDeviceCandidate* best = nullptr;
  std::string rejected;
  for (const VulkanDeviceCandidate& c : candidates) {
    std::string why;
    if (!c.info.supportsRayTracing)
      why = "lacks " + c.info.missing;
    else if (c.info.isCpu() && !acceptCpuDevice)
      why = "is a CPU implementation, far slower than Embree";
    if (!why.empty()) {
      rejected += (rejected.empty() ? "" : "; ") + c.info.name + " " + why;
      continue;
    }
    if (!best || typeRank(c.info.type) < typeRank(best->info.type)) best = &c;
  }
  if (!best)
    return Status(StatusCode::BackendUnavailable,
                  "vulkan: no suitable ray-tracing device (" + rejected + ")");
  return best;
}

}  // namespace cinetrack
