// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanContext.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "backends/vulkan_rt/EmbeddedShaders.h"

namespace cinetrack {
namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr const char* kRequiredDeviceExtensions[] = {
    VK_KHR_RAY_TRACING_PIPELINE_EXTENSION_NAME,
    VK_KHR_ACCELERATION_STRUCTURE_EXTENSION_NAME,
    VK_KHR_DEFERRED_HOST_OPERATIONS_EXTENSION_NAME,
    // The tie rule's one-traversal query (shaders/surface_ties.glsl).
    VK_KHR_RAY_QUERY_EXTENSION_NAME,
};

// The loader's one exported entry point everything else is reached through. The library
// is never closed: drivers may keep threads running that still use it.
Result<PFN_vkGetInstanceProcAddr> openLoader(const std::string& library) {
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

template <typename Fn>
Fn instanceFunction(PFN_vkGetInstanceProcAddr get, VkInstance instance, const char* name) {
  return reinterpret_cast<Fn>(get(instance, name));
}

std::string versionString(uint32_t version) {
  return std::to_string(VK_API_VERSION_MAJOR(version)) + "." +
         std::to_string(VK_API_VERSION_MINOR(version)) + "." +
         std::to_string(VK_API_VERSION_PATCH(version));
}

// The instance-level functions the context needs, looked up once per instance.
struct InstanceFunctions {
  PFN_vkDestroyInstance destroyInstance = nullptr;
  PFN_vkEnumeratePhysicalDevices enumeratePhysicalDevices = nullptr;
  PFN_vkGetPhysicalDeviceProperties2 getProperties2 = nullptr;
  PFN_vkGetPhysicalDeviceFeatures2 getFeatures2 = nullptr;
  PFN_vkGetPhysicalDeviceQueueFamilyProperties getQueueFamilies = nullptr;
  PFN_vkGetPhysicalDeviceMemoryProperties getMemoryProperties = nullptr;
  PFN_vkEnumerateDeviceExtensionProperties enumerateDeviceExtensions = nullptr;
  PFN_vkCreateDevice createDevice = nullptr;
  PFN_vkGetDeviceProcAddr getDeviceProcAddr = nullptr;

  bool load(PFN_vkGetInstanceProcAddr get, VkInstance instance) {
    destroyInstance = instanceFunction<PFN_vkDestroyInstance>(get, instance, "vkDestroyInstance");
    enumeratePhysicalDevices = instanceFunction<PFN_vkEnumeratePhysicalDevices>(
        get, instance, "vkEnumeratePhysicalDevices");
    getProperties2 = instanceFunction<PFN_vkGetPhysicalDeviceProperties2>(
        get, instance, "vkGetPhysicalDeviceProperties2");
    getFeatures2 = instanceFunction<PFN_vkGetPhysicalDeviceFeatures2>(
        get, instance, "vkGetPhysicalDeviceFeatures2");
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
};

bool hasLayer(PFN_vkGetInstanceProcAddr get, const char* layer) {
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

Result<VkInstance> createInstance(PFN_vkGetInstanceProcAddr get, bool validation,
                                  const VkDebugUtilsMessengerCreateInfoEXT* messengerInfo) {
  auto enumerateVersion = instanceFunction<PFN_vkEnumerateInstanceVersion>(
      get, VK_NULL_HANDLE, "vkEnumerateInstanceVersion");
  uint32_t loaderVersion = VK_API_VERSION_1_0;
  if (enumerateVersion) enumerateVersion(&loaderVersion);
  if (loaderVersion < VK_API_VERSION_1_2)
    return Status(StatusCode::BackendUnavailable, "vulkan: the loader supports Vulkan " +
                                                      versionString(loaderVersion) +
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

// The feature structures this backend queries and enables, chained.
struct FeatureChain {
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

  FeatureChain() {
    features.pNext = &vulkan12;
    vulkan12.pNext = &accelerationStructure;
    accelerationStructure.pNext = &rayTracingPipeline;
    rayTracingPipeline.pNext = &rayQuery;
  }
  FeatureChain(const FeatureChain&) = delete;
  FeatureChain& operator=(const FeatureChain&) = delete;
};

struct Candidate {
  VkPhysicalDevice device = VK_NULL_HANDLE;
  VulkanDeviceInfo info;
  uint32_t queueFamily = 0;
};

Candidate inspect(const InstanceFunctions& f, VkPhysicalDevice device) {
  Candidate c;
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
    FeatureChain chain;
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

Result<std::vector<Candidate>> enumerate(const InstanceFunctions& f, VkInstance instance) {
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
  std::vector<Candidate> out;
  for (VkPhysicalDevice d : devices) out.push_back(inspect(f, d));
  return out;
}

}  // namespace

const char* vulkanDeviceTypeName(VkPhysicalDeviceType type) {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return "CPU";
    default:
      return "other device";
  }
}

const char* vulkanResultName(VkResult result) {
  switch (result) {
#define CINETRACK_RESULT_NAME(r) \
  case r:                        \
    return #r;
    CINETRACK_RESULT_NAME(VK_SUCCESS)
    CINETRACK_RESULT_NAME(VK_NOT_READY)
    CINETRACK_RESULT_NAME(VK_TIMEOUT)
    CINETRACK_RESULT_NAME(VK_INCOMPLETE)
    CINETRACK_RESULT_NAME(VK_ERROR_OUT_OF_HOST_MEMORY)
    CINETRACK_RESULT_NAME(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    CINETRACK_RESULT_NAME(VK_ERROR_INITIALIZATION_FAILED)
    CINETRACK_RESULT_NAME(VK_ERROR_DEVICE_LOST)
    CINETRACK_RESULT_NAME(VK_ERROR_MEMORY_MAP_FAILED)
    CINETRACK_RESULT_NAME(VK_ERROR_LAYER_NOT_PRESENT)
    CINETRACK_RESULT_NAME(VK_ERROR_EXTENSION_NOT_PRESENT)
    CINETRACK_RESULT_NAME(VK_ERROR_FEATURE_NOT_PRESENT)
    CINETRACK_RESULT_NAME(VK_ERROR_INCOMPATIBLE_DRIVER)
    CINETRACK_RESULT_NAME(VK_ERROR_TOO_MANY_OBJECTS)
    CINETRACK_RESULT_NAME(VK_ERROR_FORMAT_NOT_SUPPORTED)
    CINETRACK_RESULT_NAME(VK_ERROR_FRAGMENTED_POOL)
    CINETRACK_RESULT_NAME(VK_ERROR_OUT_OF_POOL_MEMORY)
    CINETRACK_RESULT_NAME(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    CINETRACK_RESULT_NAME(VK_ERROR_UNKNOWN)
#undef CINETRACK_RESULT_NAME
    default:
      return "an unrecognised VkResult";
  }
}

Result<std::vector<VulkanDeviceInfo>> VulkanContext::probeDevices(
    const std::string& loaderLibrary) {
  auto get = openLoader(loaderLibrary);
  if (!get) return get.status();
  auto instance = createInstance(get.value(), false, nullptr);
  if (!instance) return instance.status();
  InstanceFunctions f;
  if (!f.load(get.value(), instance.value())) {
    if (f.destroyInstance) f.destroyInstance(instance.value(), nullptr);
    return Status(StatusCode::BackendUnavailable, "vulkan: the loader lacks core 1.1 functions");
  }
  auto candidates = enumerate(f, instance.value());
  f.destroyInstance(instance.value(), nullptr);
  if (!candidates) return candidates.status();
  std::vector<VulkanDeviceInfo> out;
  for (const Candidate& c : candidates.value()) out.push_back(c.info);
  return out;
}

Result<std::shared_ptr<VulkanContext>> VulkanContext::create(const VulkanContextOptions& options) {
  std::shared_ptr<VulkanContext> context(new VulkanContext());
  if (Status s = context->initialise(options); !s) return s;
  return context;
}

Status VulkanContext::initialise(const VulkanContextOptions& options) {
  options_ = options;
  auto get = openLoader(options.loaderLibrary);
  if (!get) return get.status();
  getInstanceProcAddr_ = get.value();
  if (options.enableValidation && !hasLayer(getInstanceProcAddr_, kValidationLayer))
    return {StatusCode::BackendUnavailable,
            std::string("vulkan: the validation layer ") + kValidationLayer +
                " is not installed (Debian: vulkan-validationlayers)"};

  VkDebugUtilsMessengerCreateInfoEXT messengerInfo =
      vulkanStruct<VkDebugUtilsMessengerCreateInfoEXT>(
          VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                  VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messengerInfo.pfnUserCallback = &VulkanContext::onDebugMessage;
  messengerInfo.pUserData = this;

  auto instance = createInstance(getInstanceProcAddr_, options.enableValidation, &messengerInfo);
  if (!instance) return instance.status();
  instance_ = instance.value();
  InstanceFunctions f;
  if (!f.load(getInstanceProcAddr_, instance_)) {
    destroyInstance_ = f.destroyInstance;
    return {StatusCode::BackendUnavailable, "vulkan: the loader lacks core 1.1 functions"};
  }
  destroyInstance_ = f.destroyInstance;
  if (options.enableValidation) {
    auto createMessenger = instanceFunction<PFN_vkCreateDebugUtilsMessengerEXT>(
        getInstanceProcAddr_, instance_, "vkCreateDebugUtilsMessengerEXT");
    destroyMessenger_ = instanceFunction<PFN_vkDestroyDebugUtilsMessengerEXT>(
        getInstanceProcAddr_, instance_, "vkDestroyDebugUtilsMessengerEXT");
    if (!createMessenger || !destroyMessenger_ ||
        createMessenger(instance_, &messengerInfo, nullptr, &messenger_) != VK_SUCCESS)
      return {StatusCode::BackendUnavailable, "vulkan: cannot create a debug-utils messenger"};
  }

  auto candidates = enumerate(f, instance_);
  if (!candidates) return candidates.status();
  if (candidates.value().empty())
    return {StatusCode::BackendUnavailable, "vulkan: no Vulkan device (is a driver installed?)"};
  const Candidate* best = nullptr;
  std::string rejected;
  for (const Candidate& c : candidates.value()) {
    std::string why;
    if (!c.info.supportsRayTracing)
      why = "lacks " + c.info.missing;
    else if (c.info.isCpu() && !options.acceptCpuDevice)
      why = "is a CPU implementation, far slower than Embree";
    if (!why.empty()) {
      rejected += (rejected.empty() ? "" : "; ") + c.info.name + " " + why;
      continue;
    }
    if (!best || typeRank(c.info.type) < typeRank(best->info.type)) best = &c;
  }
  if (!best)
    return {StatusCode::BackendUnavailable,
            "vulkan: no suitable ray-tracing device (" + rejected + ")"};
  physicalDevice_ = best->device;
  queueFamily_ = best->queueFamily;

  properties_ = vulkanStruct<decltype(properties_)>(VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2);
  vulkan12Properties_ = vulkanStruct<decltype(vulkan12Properties_)>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_PROPERTIES);
  rayTracingProperties_ = vulkanStruct<decltype(rayTracingProperties_)>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_RAY_TRACING_PIPELINE_PROPERTIES_KHR);
  accelerationStructureProperties_ = vulkanStruct<decltype(accelerationStructureProperties_)>(
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_ACCELERATION_STRUCTURE_PROPERTIES_KHR);
  properties_.pNext = &vulkan12Properties_;
  vulkan12Properties_.pNext = &rayTracingProperties_;
  rayTracingProperties_.pNext = &accelerationStructureProperties_;
  f.getProperties2(physicalDevice_, &properties_);
  properties_.pNext = vulkan12Properties_.pNext = rayTracingProperties_.pNext = nullptr;
  f.getMemoryProperties(physicalDevice_, &memoryProperties_);

  FeatureChain supported;
  f.getFeatures2(physicalDevice_, &supported.features);
  FeatureChain enabled;
  enabled.vulkan12.bufferDeviceAddress = VK_TRUE;
  enabled.accelerationStructure.accelerationStructure = VK_TRUE;
  enabled.rayTracingPipeline.rayTracingPipeline = VK_TRUE;
  enabled.rayQuery.rayQuery = VK_TRUE;
  scalarBlockLayout_ = supported.vulkan12.scalarBlockLayout == VK_TRUE;
  shaderInt64_ = supported.features.features.shaderInt64 == VK_TRUE;
  enabled.vulkan12.scalarBlockLayout = supported.vulkan12.scalarBlockLayout;
  enabled.features.features.shaderInt64 = supported.features.features.shaderInt64;

  const float priority = 1.0f;
  auto queueInfo =
      vulkanStruct<VkDeviceQueueCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO);
  queueInfo.queueFamilyIndex = queueFamily_;
  queueInfo.queueCount = 1;
  queueInfo.pQueuePriorities = &priority;
  auto deviceInfo = vulkanStruct<VkDeviceCreateInfo>(VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO);
  deviceInfo.pNext = &enabled.features;
  deviceInfo.queueCreateInfoCount = 1;
  deviceInfo.pQueueCreateInfos = &queueInfo;
  deviceInfo.enabledExtensionCount = static_cast<uint32_t>(sizeof(kRequiredDeviceExtensions) /
                                                           sizeof(kRequiredDeviceExtensions[0]));
  deviceInfo.ppEnabledExtensionNames = kRequiredDeviceExtensions;
  if (VkResult r = f.createDevice(physicalDevice_, &deviceInfo, nullptr, &device_);
      r != VK_SUCCESS) {
    device_ = VK_NULL_HANDLE;
    return {StatusCode::BackendUnavailable,
            "vulkan: vkCreateDevice on " + best->info.name + " failed: " + vulkanResultName(r)};
  }

  std::string absent;
#define CINETRACK_LOAD_VULKAN_FUNCTION(name)                                    \
  fn_.name = reinterpret_cast<PFN_##name>(f.getDeviceProcAddr(device_, #name)); \
  if (!fn_.name) absent += std::string(absent.empty() ? "" : ", ") + #name;
  CINETRACK_VULKAN_DEVICE_FUNCTIONS(CINETRACK_LOAD_VULKAN_FUNCTION)
#undef CINETRACK_LOAD_VULKAN_FUNCTION
  if (!fn_.vkDestroyDevice) return {StatusCode::BackendUnavailable, "vulkan: no vkDestroyDevice"};
  if (!absent.empty())
    return {StatusCode::BackendUnavailable, "vulkan: the driver does not provide " + absent};
  fn_.vkGetDeviceQueue(device_, queueFamily_, 0, &queue_);

  auto poolInfo = vulkanStruct<VkCommandPoolCreateInfo>(VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO);
  poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  poolInfo.queueFamilyIndex = queueFamily_;
  if (VkResult r = fn_.vkCreateCommandPool(device_, &poolInfo, nullptr, &commandPool_);
      r != VK_SUCCESS)
    return statusOf(r, "create command pool");
  auto allocInfo =
      vulkanStruct<VkCommandBufferAllocateInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO);
  allocInfo.commandPool = commandPool_;
  allocInfo.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  allocInfo.commandBufferCount = 1;
  if (VkResult r = fn_.vkAllocateCommandBuffers(device_, &allocInfo, &commandBuffer_);
      r != VK_SUCCESS)
    return statusOf(r, "allocate command buffer");
  auto fenceInfo = vulkanStruct<VkFenceCreateInfo>(VK_STRUCTURE_TYPE_FENCE_CREATE_INFO);
  if (VkResult r = fn_.vkCreateFence(device_, &fenceInfo, nullptr, &fence_); r != VK_SUCCESS)
    return statusOf(r, "create fence");
  return Status::ok();
}

VulkanContext::~VulkanContext() {
  // A failed create() ends here too, with whatever it had made so far.
  if (device_ && fn_.vkDestroyDevice) {
    // A lost device may not finish anything; the wait returns at once then.
    if (fn_.vkDeviceWaitIdle) fn_.vkDeviceWaitIdle(device_);
    if (fence_) fn_.vkDestroyFence(device_, fence_, nullptr);
    if (commandPool_) fn_.vkDestroyCommandPool(device_, commandPool_, nullptr);
    fn_.vkDestroyDevice(device_, nullptr);
  }
  if (messenger_ && destroyMessenger_) destroyMessenger_(instance_, messenger_, nullptr);
  if (instance_ && destroyInstance_) destroyInstance_(instance_, nullptr);
}

std::string VulkanContext::describe() const {
  return deviceName() + " (" + vulkanDeviceTypeName(deviceType()) + ", " + driverName() + " " +
         driverInfo() + ", Vulkan " + versionString(apiVersion()) + ")";
}

int VulkanContext::findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags required,
                                  VkMemoryPropertyFlags preferred) const {
  int fallback = -1;
  for (uint32_t i = 0; i < memoryProperties_.memoryTypeCount; ++i) {
    if (!(typeBits & (1u << i))) continue;
    const VkMemoryPropertyFlags flags = memoryProperties_.memoryTypes[i].propertyFlags;
    if ((flags & required) != required) continue;
    if ((flags & preferred) == preferred) return static_cast<int>(i);
    if (fallback < 0) fallback = static_cast<int>(i);
  }
  return fallback;
}

void VulkanContext::markLost(std::string reason) const {
  std::lock_guard<std::mutex> lock(lostMutex_);
  if (!lost_.load()) {
    lostReason_ = std::move(reason);
    lost_.store(true);
  }
}

Status VulkanContext::deviceLostStatus(std::string_view what) const {
  std::lock_guard<std::mutex> lock(lostMutex_);
  return {StatusCode::DeviceLost, "vulkan: " + std::string(what) + ": the device " + deviceName() +
                                      " was lost (" + lostReason_ +
                                      "); destroy the context and create a new one"};
}

void VulkanContext::injectDeviceLossForTesting() {
  markLost("loss injected for testing");
}

Status VulkanContext::statusOf(VkResult result, std::string_view what) const {
  switch (result) {
    case VK_SUCCESS:
      return Status::ok();
    case VK_ERROR_DEVICE_LOST:
      markLost(std::string("VK_ERROR_DEVICE_LOST during ") + std::string(what));
      return deviceLostStatus(what);
    case VK_ERROR_OUT_OF_HOST_MEMORY:
    case VK_ERROR_OUT_OF_DEVICE_MEMORY:
    case VK_ERROR_OUT_OF_POOL_MEMORY:
    case VK_ERROR_TOO_MANY_OBJECTS:
      return {StatusCode::OutOfMemory,
              "vulkan: " + std::string(what) + ": " + vulkanResultName(result)};
    default:
      return {StatusCode::Internal,
              "vulkan: " + std::string(what) + ": " + vulkanResultName(result)};
  }
}

Status VulkanContext::submitAndWait(const std::function<void(VkCommandBuffer)>& record,
                                    std::string_view what) {
  std::lock_guard<std::mutex> lock(submitMutex_);
  if (lost_.load()) return deviceLostStatus(what);
  if (VkResult r = fn_.vkResetCommandBuffer(commandBuffer_, 0); r != VK_SUCCESS)
    return statusOf(r, what);
  auto begin = vulkanStruct<VkCommandBufferBeginInfo>(VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO);
  begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  if (VkResult r = fn_.vkBeginCommandBuffer(commandBuffer_, &begin); r != VK_SUCCESS)
    return statusOf(r, what);
  record(commandBuffer_);
  if (VkResult r = fn_.vkEndCommandBuffer(commandBuffer_); r != VK_SUCCESS)
    return statusOf(r, what);
  if (VkResult r = fn_.vkResetFences(device_, 1, &fence_); r != VK_SUCCESS)
    return statusOf(r, what);
  auto submit = vulkanStruct<VkSubmitInfo>(VK_STRUCTURE_TYPE_SUBMIT_INFO);
  submit.commandBufferCount = 1;
  submit.pCommandBuffers = &commandBuffer_;
  if (VkResult r = fn_.vkQueueSubmit(queue_, 1, &submit, fence_); r != VK_SUCCESS)
    return statusOf(r, what);
  const VkResult waited =
      fn_.vkWaitForFences(device_, 1, &fence_, VK_TRUE, options_.fenceTimeoutNs);
  if (waited == VK_TIMEOUT) {
    // The command buffer may still be pending, so nothing can safely reuse it.
    markLost("the GPU did not finish " + std::string(what) + " within " +
             std::to_string(options_.fenceTimeoutNs / 1000000) + " ms");
    return deviceLostStatus(what);
  }
  return statusOf(waited, what);
}

Result<VkShaderModule> VulkanContext::createShaderModule(std::string_view name) const {
  const EmbeddedShader* shader = findEmbeddedShader(name);
  if (!shader)
    return Status(StatusCode::Internal,
                  "vulkan: no embedded shader named " + std::string(name) + " in this build");
  auto info = vulkanStruct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
  info.codeSize = shader->wordCount * sizeof(uint32_t);
  info.pCode = shader->words;
  VkShaderModule module = VK_NULL_HANDLE;
  if (VkResult r = fn_.vkCreateShaderModule(device_, &info, nullptr, &module); r != VK_SUCCESS)
    return statusOf(r, "create shader module " + std::string(name));
  return module;
}

VKAPI_ATTR VkBool32 VKAPI_CALL VulkanContext::onDebugMessage(
    VkDebugUtilsMessageSeverityFlagBitsEXT severity, VkDebugUtilsMessageTypeFlagsEXT,
    const VkDebugUtilsMessengerCallbackDataEXT* data, void* self) {
  auto* context = static_cast<VulkanContext*>(self);
  VulkanValidationMessage message{severity,
                                  data && data->pMessageIdName ? data->pMessageIdName : "",
                                  data && data->pMessage ? data->pMessage : "", false};
  const auto& suppressed = context->options_.suppressedMessageIds;
  message.suppressed =
      std::find(suppressed.begin(), suppressed.end(), message.id) != suppressed.end();
  if (!message.suppressed) {
    if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)
      context->validationErrors_.fetch_add(1);
    else if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT)
      context->validationWarnings_.fetch_add(1);
  }
  if (context->options_.onValidationMessage) context->options_.onValidationMessage(message);
  return VK_FALSE;  // never abort the call that raised it
}

// ---- VulkanBuffer -------------------------------------------------------------------------

Result<std::unique_ptr<VulkanBuffer>> VulkanBuffer::create(std::shared_ptr<VulkanContext> context,
                                                           VkDeviceSize size,
                                                           VkBufferUsageFlags usage,
                                                           bool hostVisible) {
  std::unique_ptr<VulkanBuffer> buffer(new VulkanBuffer());
  buffer->context_ = std::move(context);
  VulkanContext& ctx = *buffer->context_;
  const VulkanFunctions& fn = ctx.fn();
  if (ctx.isDeviceLost()) return ctx.deviceLostStatus("create buffer");
  if (size == 0) size = 4;  // a zero-sized buffer is invalid; callers may have nothing yet
  if (!hostVisible) usage |= VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  buffer->size_ = size;

  auto info = vulkanStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  if (VkResult r = fn.vkCreateBuffer(ctx.device(), &info, nullptr, &buffer->buffer_);
      r != VK_SUCCESS) {
    buffer->buffer_ = VK_NULL_HANDLE;
    return ctx.statusOf(r, "create buffer of " + std::to_string(size) + " bytes");
  }
  VkMemoryRequirements requirements;
  fn.vkGetBufferMemoryRequirements(ctx.device(), buffer->buffer_, &requirements);
  const int type =
      hostVisible
          ? ctx.findMemoryType(
                requirements.memoryTypeBits,
                VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                VK_MEMORY_PROPERTY_HOST_CACHED_BIT)
          : ctx.findMemoryType(requirements.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
  if (type < 0)
    return Status(StatusCode::Internal, std::string("vulkan: no ") +
                                            (hostVisible ? "host-visible" : "device-local") +
                                            " memory type for a buffer");
  auto flags =
      vulkanStruct<VkMemoryAllocateFlagsInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO);
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  auto alloc = vulkanStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  const bool wantsAddress = (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) != 0;
  if (wantsAddress) alloc.pNext = &flags;
  alloc.allocationSize = requirements.size;
  alloc.memoryTypeIndex = static_cast<uint32_t>(type);
  if (VkResult r = fn.vkAllocateMemory(ctx.device(), &alloc, nullptr, &buffer->memory_);
      r != VK_SUCCESS) {
    buffer->memory_ = VK_NULL_HANDLE;
    return ctx.statusOf(r, "allocate " + std::to_string(requirements.size) + " bytes");
  }
  if (VkResult r = fn.vkBindBufferMemory(ctx.device(), buffer->buffer_, buffer->memory_, 0);
      r != VK_SUCCESS)
    return ctx.statusOf(r, "bind buffer memory");
  const bool mappable =
      (ctx.memoryProperties().memoryTypes[type].propertyFlags &
       (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT)) ==
      (VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT);
  if (mappable && (hostVisible || !ctx.stagingForced())) {
    if (VkResult r =
            fn.vkMapMemory(ctx.device(), buffer->memory_, 0, VK_WHOLE_SIZE, 0, &buffer->mapped_);
        r != VK_SUCCESS)
      return ctx.statusOf(r, "map buffer memory");
  }
  if (wantsAddress) {
    auto addressInfo =
        vulkanStruct<VkBufferDeviceAddressInfo>(VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO);
    addressInfo.buffer = buffer->buffer_;
    buffer->address_ = fn.vkGetBufferDeviceAddress(ctx.device(), &addressInfo);
  }
  return buffer;
}

VulkanBuffer::~VulkanBuffer() {
  if (!context_) return;
  const VulkanFunctions& fn = context_->fn();
  if (buffer_) fn.vkDestroyBuffer(context_->device(), buffer_, nullptr);
  if (memory_) fn.vkFreeMemory(context_->device(), memory_, nullptr);  // unmaps too
}

Status VulkanBuffer::upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset) {
  if (bytes == 0) return Status::ok();
  if (offset + bytes > size_)
    return {StatusCode::Internal, "vulkan: upload past the end of a buffer"};
  if (mapped_) {
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
    return Status::ok();
  }
  auto staging = create(context_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.status();
  std::memcpy(staging.value()->map(), data, bytes);
  const VulkanFunctions& fn = context_->fn();
  return context_->submitAndWait(
      [&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, offset, bytes};
        fn.vkCmdCopyBuffer(cmd, staging.value()->handle(), buffer_, 1, &region);
        auto barrier = vulkanStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        barrier.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        barrier.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
        fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                                VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 1, &barrier, 0, nullptr, 0,
                                nullptr);
      },
      "staged upload");
}

Status VulkanBuffer::download(void* data, VkDeviceSize bytes, VkDeviceSize offset) const {
  if (bytes == 0) return Status::ok();
  if (offset + bytes > size_)
    return {StatusCode::Internal, "vulkan: download past the end of a buffer"};
  if (mapped_) {
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return Status::ok();
  }
  auto staging = create(context_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  if (!staging) return staging.status();
  const VulkanFunctions& fn = context_->fn();
  Status s = context_->submitAndWait(
      [&](VkCommandBuffer cmd) {
        auto before = vulkanStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        before.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
        before.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
        fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                                VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 1, &before, 0, nullptr, 0,
                                nullptr);
        VkBufferCopy region{offset, 0, bytes};
        fn.vkCmdCopyBuffer(cmd, buffer_, staging.value()->handle(), 1, &region);
        auto after = vulkanStruct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
        after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        after.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
        fn.vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0,
                                1, &after, 0, nullptr, 0, nullptr);
      },
      "staged download");
  if (!s) return s;
  std::memcpy(data, staging.value()->map(), bytes);
  return Status::ok();
}

}  // namespace cinetrack
