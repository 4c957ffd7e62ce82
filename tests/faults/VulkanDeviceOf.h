/* SPDX-License-Identifier: MIT */
#pragma once
// The Vulkan device behind a scene handle, reached the way only a test may: through the
// handle's internals and the snapshot's Vulkan type. For the programs that link the C
// ABI as static objects (cinetrack_device_loss_tests).
#include <memory>

#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "capi/src/Handles.h"

namespace cinetrack::faults {

// Null when the scene's rays are not Vulkan's.
inline std::shared_ptr<VulkanContext> deviceOf(ct_scene scene) {
  const auto snapshot = scene->scene->snapshot();
  const auto* vulkan = dynamic_cast<const VulkanRaySnapshot*>(&snapshot->rays->traced());
  return vulkan ? vulkan->context() : nullptr;
}

}  // namespace cinetrack::faults
