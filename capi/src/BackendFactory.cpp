// SPDX-License-Identifier: MIT
#include "capi/src/BackendFactory.h"

#include <mutex>

#include "sdk/evaluator/CpuTrackEvaluator.h"

#if CINETRACK_HAS_EMBREE
#include "backends/embree_cpu/EmbreeRayBackend.h"
#endif
#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanContext.h"
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"
#endif

namespace cinetrack::capi {
namespace {

#if CINETRACK_HAS_VULKAN
// One Vulkan device for the process while anything uses it: every VULKAN_RT context
// holds it (BackendChoice::device), and so do its scenes, snapshots and evaluators. It
// is shared by weak reference only, so the device goes when the last of them does and
// a host that destroys everything gets its GPU back; the price is that a context
// created after every earlier one was destroyed creates the device again (its cost is in
// backends/vulkan_rt/README.md). A lost device is replaced by a fresh one
// for whoever asks next. The mutex makes look-up and creation one step: two threads
// creating contexts at once get one device, never two.
std::mutex vulkanMutex;
std::weak_ptr<VulkanContext> sharedVulkan;

Result<std::shared_ptr<VulkanContext>> vulkanContext() {
  std::lock_guard<std::mutex> lock(vulkanMutex);
  if (auto existing = sharedVulkan.lock(); existing && !existing->isDeviceLost()) return existing;
  VulkanContextOptions options;
  options.acceptCpuDevice = true;  // reached only by an explicit VULKAN_RT choice
  auto created = VulkanContext::create(options);
  if (!created) return created.status();
  sharedVulkan = created.value();
  return created;
}

// AUTO's decision: Vulkan only for a hardware device with ray-tracing pipelines. The
// reason names what was found, so a host can tell why its GPU was not used.
Result<BackendChoice> chooseAutomatically() {
  auto devices = VulkanContext::probeDevices();
  std::string why;
  if (!devices) {
    why = devices.status().message();
  } else {
    std::string cpuDevices, lacking;
    bool hardware = false;
    for (const VulkanDeviceInfo& d : devices.value()) {
      if (!d.supportsRayTracing)
        lacking += (lacking.empty() ? "" : "; ") + d.name + " lacks " + d.missing;
      else if (d.isCpu())
        cpuDevices += (cpuDevices.empty() ? "" : ", ") + d.name;
      else
        hardware = true;
    }
    if (hardware) {
      // The shared device: device choice ranks hardware before any CPU implementation.
      auto context = vulkanContext();
      if (context && !context.value()->isCpuDevice())
        return BackendChoice{CT_BACKEND_VULKAN_RT,
                             "AUTO chose Vulkan ray tracing on " + context.value()->describe(),
                             context.value()};
      why = context ? "the Vulkan device that could be created is " + context.value()->describe() +
                          ", a CPU implementation"
                    : context.status().message();
    } else if (!cpuDevices.empty()) {
      why = "the only Vulkan ray-tracing device is " + cpuDevices +
            ", a CPU implementation (slower than Embree; ask for VULKAN_RT to use it anyway)";
    } else if (!lacking.empty()) {
      why = "no Vulkan device has ray-tracing pipelines (" + lacking + ")";
    } else {
      why = "no Vulkan device was found";
    }
  }
#if CINETRACK_HAS_EMBREE
  return BackendChoice{CT_BACKEND_EMBREE, "AUTO chose Embree: " + why, nullptr};
#else
  return Status{StatusCode::BackendUnavailable, "backend: AUTO found no usable backend: " + why};
#endif
}
#endif

}  // namespace

Result<BackendChoice> chooseBackend(int32_t requested) {
  switch (requested) {
    case CT_BACKEND_AUTO:
#if CINETRACK_HAS_VULKAN
      return chooseAutomatically();
#elif CINETRACK_HAS_EMBREE
      return BackendChoice{CT_BACKEND_EMBREE,
                           "AUTO chose Embree: this build has no Vulkan ray-tracing backend",
                           nullptr};
#else
      return Status{StatusCode::BackendUnavailable, "backend: no ray backend was built in"};
#endif
    case CT_BACKEND_EMBREE:
#if CINETRACK_HAS_EMBREE
      return BackendChoice{CT_BACKEND_EMBREE, "Embree chosen explicitly", nullptr};
#else
      return Status{StatusCode::BackendUnavailable,
                    "backend: EMBREE was not built in (configure with CINETRACK_WITH_EMBREE=ON)"};
#endif
    case CT_BACKEND_VULKAN_RT: {
#if CINETRACK_HAS_VULKAN
      // Checked now, so a machine without a usable device fails at context creation.
      auto context = vulkanContext();
      if (!context)
        return Status{StatusCode::BackendUnavailable,
                      "backend: VULKAN_RT cannot run here: " + context.status().message()};
      return BackendChoice{
          CT_BACKEND_VULKAN_RT,
          "Vulkan ray tracing chosen explicitly, on " + context.value()->describe(),
          context.value()};
#else
      return Status{
          StatusCode::BackendUnavailable,
          "backend: VULKAN_RT was not built in (configure with CINETRACK_WITH_VULKAN=ON)"};
#endif
    }
    default:
      break;
  }
  return invalidArgument("backend: " + std::to_string(requested) + " is not a ct_backend_kind");
}

Result<std::unique_ptr<RayBackend>> createRayBackend(ct_backend_kind kind,
                                                     const WorkerPoolPtr& pool) {
#if CINETRACK_HAS_EMBREE
  if (kind == CT_BACKEND_EMBREE) {
    auto backend = EmbreeRayBackend::create(pool);
    if (!backend) return backend.status();
    return std::unique_ptr<RayBackend>(std::move(backend).value());
  }
#endif
#if CINETRACK_HAS_VULKAN
  if (kind == CT_BACKEND_VULKAN_RT) {
    auto context = vulkanContext();
    if (!context) return context.status();
    auto backend = VulkanRayBackend::create(std::move(context).value(), pool);
    if (!backend) return backend.status();
    return std::unique_ptr<RayBackend>(std::move(backend).value());
  }
#endif
  (void)pool;
  return Status{StatusCode::BackendUnavailable,
                "backend " + std::to_string(static_cast<int>(kind)) + " is not built in"};
}

Result<std::shared_ptr<TrackEvaluator>> createTrackEvaluator(ct_backend_kind kind,
                                                             const WorkerPoolPtr& pool) {
  if (kind == CT_BACKEND_EMBREE)
    return std::shared_ptr<TrackEvaluator>(std::make_shared<CpuTrackEvaluator>(pool));
#if CINETRACK_HAS_VULKAN
  if (kind == CT_BACKEND_VULKAN_RT) {
    // ---- GPU track evaluator: plugs in here -------------------------------------------
    // The whole plan on the GPU. It binds to the device of the first snapshot it traces
    // (every VULKAN_RT scene shares the process's one context), so it needs none here.
    return std::shared_ptr<TrackEvaluator>(std::make_shared<VulkanTrackEvaluator>());
    // ---- end of the GPU track evaluator's place ------------------------------------------
  }
#endif
  return Status{StatusCode::BackendUnavailable, "backend " +
                                                    std::to_string(static_cast<int>(kind)) +
                                                    " has no track evaluator in this build"};
}

}  // namespace cinetrack::capi
