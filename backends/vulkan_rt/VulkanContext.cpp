// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanContext.h"

#include <algorithm>
#include <utility>

#include "backends/vulkan_rt/EmbeddedShaders.h"
#include "backends/vulkan_rt/VulkanDeviceSelection.h"

namespace cinetrack {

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
  auto get = openVulkanLoader(loaderLibrary);
  if (!get) return get.status();
  auto instance = createVulkanInstance(get.value(), false, nullptr);
  if (!instance) return instance.status();
  VulkanInstanceFunctions f;
  if (!f.load(get.value(), instance.value())) {
    if (f.destroyInstance) f.destroyInstance(instance.value(), nullptr);
    return Status(StatusCode::BackendUnavailable, "vulkan: the loader lacks core 1.1 functions");
  }
  auto candidates = enumerateDeviceCandidates(f, instance.value());
  f.destroyInstance(instance.value(), nullptr);
  if (!candidates) return candidates.status();
  std::vector<VulkanDeviceInfo> out;
  for (const VulkanDeviceCandidate& c : candidates.value()) out.push_back(c.info);
  return out;
}

Result<std::shared_ptr<VulkanContext>> VulkanContext::create(const VulkanContextOptions& options) {
  std::shared_ptr<VulkanContext> context(new VulkanContext());
  if (Status s = context->initialise(options); !s) return s;
  return context;
}

Status VulkanContext::initialise(const VulkanContextOptions& options) {
  options_ = options;
  VulkanInstanceFunctions f;
  if (Status s = createInstance(f); !s) return s;
  auto candidates = enumerateDeviceCandidates(f, instance_);
  if (!candidates) return candidates.status();
  auto best = pickDevice(candidates.value(), options.acceptCpuDevice);
  if (!best) return best.status();
  physicalDevice_ = best.value()->device;
  queueFamily_ = best.value()->queueFamily;
  readDeviceProperties(f);
  if (Status s = createDevice(f, best.value()->info.name); !s) return s;
  if (Status s = loadDeviceFunctions(f); !s) return s;
  return createSubmitObjects();
}

Status VulkanContext::createInstance(VulkanInstanceFunctions& f) {
  auto get = openVulkanLoader(options_.loaderLibrary);
  if (!get) return get.status();
  getInstanceProcAddr_ = get.value();
  if (options_.enableValidation && !hasInstanceLayer(getInstanceProcAddr_, kValidationLayer))
    return {StatusCode::BackendUnavailable,
            std::string("vulkan: the validation layer ") + kValidationLayer +
                " is not installed (Debian: vulkan-validationlayers)"};

  auto messengerInfo = vulkanStruct<VkDebugUtilsMessengerCreateInfoEXT>(
      VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT);
  messengerInfo.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                                  VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  messengerInfo.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                              VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  messengerInfo.pfnUserCallback = &VulkanContext::onDebugMessage;
  messengerInfo.pUserData = this;

  auto instance =
      createVulkanInstance(getInstanceProcAddr_, options_.enableValidation, &messengerInfo);
  if (!instance) return instance.status();
  instance_ = instance.value();
  const bool loaded = f.load(getInstanceProcAddr_, instance_);
  destroyInstance_ = f.destroyInstance;
  if (!loaded)
    return {StatusCode::BackendUnavailable, "vulkan: the loader lacks core 1.1 functions"};
  if (!options_.enableValidation) return Status::ok();
  auto createMessenger = instanceFunction<PFN_vkCreateDebugUtilsMessengerEXT>(
      getInstanceProcAddr_, instance_, "vkCreateDebugUtilsMessengerEXT");
  destroyMessenger_ = instanceFunction<PFN_vkDestroyDebugUtilsMessengerEXT>(
      getInstanceProcAddr_, instance_, "vkDestroyDebugUtilsMessengerEXT");
  if (!createMessenger || !destroyMessenger_ ||
      createMessenger(instance_, &messengerInfo, nullptr, &messenger_) != VK_SUCCESS)
    return {StatusCode::BackendUnavailable, "vulkan: cannot create a debug-utils messenger"};
  return Status::ok();
}

void VulkanContext::readDeviceProperties(const VulkanInstanceFunctions& f) {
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
}

Status VulkanContext::createDevice(const VulkanInstanceFunctions& f, const std::string& name) {
  VulkanFeatureChain supported;
  f.getFeatures2(physicalDevice_, &supported.features);
  VulkanFeatureChain enabled;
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
            "vulkan: vkCreateDevice on " + name + " failed: " + vulkanResultName(r)};
  }
  return Status::ok();
}

Status VulkanContext::loadDeviceFunctions(const VulkanInstanceFunctions& f) {
  std::string absent;
#define CINETRACK_LOAD_VULKAN_FUNCTION(name)                                    \
  fn_.name = reinterpret_cast<PFN_##name>(f.getDeviceProcAddr(device_, #name)); \
  if (!fn_.name) absent += std::string(absent.empty() ? "" : ", ") + #name;
  CINETRACK_VULKAN_DEVICE_FUNCTIONS(CINETRACK_LOAD_VULKAN_FUNCTION)
#undef CINETRACK_LOAD_VULKAN_FUNCTION
  if (!fn_.vkDestroyDevice) return {StatusCode::BackendUnavailable, "vulkan: no vkDestroyDevice"};
  if (!absent.empty())
    return {StatusCode::BackendUnavailable, "vulkan: the driver does not provide " + absent};
  return Status::ok();
}

Status VulkanContext::createSubmitObjects() {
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
         driverInfo() + ", Vulkan " + vulkanVersionString(apiVersion()) + ")";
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

}  // namespace cinetrack
