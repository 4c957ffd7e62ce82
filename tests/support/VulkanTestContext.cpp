// SPDX-License-Identifier: MIT
#include "tests/support/VulkanTestContext.h"

#if CINETRACK_HAS_VULKAN

namespace cinetrack::test {

std::shared_ptr<VulkanContext> testVulkanContext(std::string* whyNot) {
  // Weak: the device goes when the last test holding it ends, not in a static destructor
  // at exit, where the driver may already be unloading.
  static std::mutex mutex;
  static std::weak_ptr<VulkanContext> shared;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto existing = shared.lock(); existing && !existing->isDeviceLost()) return existing;
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  auto created = VulkanContext::create(options);
  if (!created) {
    if (whyNot) *whyNot = created.status().message();
    return nullptr;
  }
  shared = created.value();
  return created.value();
}

void ValidationLog::add(const VulkanValidationMessage& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (message.suppressed) {
    ++suppressed_;
    return;
  }
  std::string line = "[" + message.id + "] " + message.text;
  if (message.severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT)
    errors_.push_back(std::move(line));
  else
    warnings_.push_back(std::move(line));
}

std::vector<std::string> ValidationLog::errors() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return errors_;
}

std::vector<std::string> ValidationLog::warnings() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return warnings_;
}

size_t ValidationLog::suppressedCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return suppressed_;
}

const std::vector<std::string>& validationSuppressions() {
  static const std::vector<std::string> ids = {};
  return ids;
}

ValidatedVulkanContext createValidatedVulkanContext() {
  ValidatedVulkanContext out;
  out.log = std::make_shared<ValidationLog>();
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  options.enableValidation = true;
  options.suppressedMessageIds = validationSuppressions();
  std::weak_ptr<ValidationLog> log = out.log;
  options.onValidationMessage = [log](const VulkanValidationMessage& message) {
    if (auto l = log.lock()) l->add(message);
  };
  auto created = VulkanContext::create(options);
  if (!created) {
    out.whyNot = created.status().message();
    return out;
  }
  out.context = std::move(created).value();
  return out;
}

}  // namespace cinetrack::test

#endif  // CINETRACK_HAS_VULKAN
