/* SPDX-License-Identifier: MIT */
#pragma once
// Vulkan devices for the tests: the shared one every Vulkan test runs on (lavapipe in
// CI, accepted although it is a CPU implementation) and validated ones, with the
// Khronos validation layer and a record of its messages. Tests that need a device and
// find none skip with the reason (CINETRACK_SKIP_WITHOUT_VULKAN).

#if CINETRACK_HAS_VULKAN

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "backends/vulkan_rt/VulkanContext.h"

namespace cinetrack::test {

// The process's test device, created on first use and kept while any test holds it;
// null when there is none, with the reason in *whyNot.
std::shared_ptr<VulkanContext> testVulkanContext(std::string* whyNot);

// Every validation message one validated context raised, as "[id] text".
class ValidationLog {
 public:
  void add(const VulkanValidationMessage& message);
  std::vector<std::string> errors() const;
  std::vector<std::string> warnings() const;
  size_t suppressedCount() const;

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> errors_;
  std::vector<std::string> warnings_;
  size_t suppressed_ = 0;
};

struct ValidatedVulkanContext {
  std::shared_ptr<VulkanContext> context;  // null when the device or the layer is missing
  std::shared_ptr<ValidationLog> log;
  std::string whyNot;
};

// A fresh context with VK_LAYER_KHRONOS_validation and the suppressions below. Tests of
// new GPU code run their work on it and expect context->validationErrorCount() == 0.
ValidatedVulkanContext createValidatedVulkanContext();

// Message ids of the installed (older) layer that are wrong for the newer driver, each
// listed with its reason in VulkanTestContext.cpp.
const std::vector<std::string>& validationSuppressions();

}  // namespace cinetrack::test

#define CINETRACK_SKIP_WITHOUT_VULKAN(context)                           \
  std::string context##WhyNot;                                           \
  auto context = ::cinetrack::test::testVulkanContext(&context##WhyNot); \
  if (!context)                                                          \
  GTEST_SKIP() << "no Vulkan ray-tracing device (" << context##WhyNot    \
               << "); install mesa-vulkan-drivers >= 24.1 for lavapipe"

#endif  // CINETRACK_HAS_VULKAN
