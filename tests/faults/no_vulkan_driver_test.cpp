// SPDX-License-Identifier: MIT
// An explicitly requested Vulkan backend that cannot run is CT_ERROR_BACKEND_UNAVAILABLE
// with a message, and AUTO then falls back to Embree. To make that true on every machine,
// GPU or not, this program points the Vulkan loader at a driver manifest that does not
// exist before anything in the process loads Vulkan: the loader then finds no driver at
// all. It is its own executable because the loader reads these variables when the
// library first opens it, once per process.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "cinetrack/cinetrack.h"
#include "tests/faults/FaultTestSupport.h"

namespace {

using namespace cinetrack::faults;

constexpr const char* kMissingManifest = "/nonexistent/cinetrack-no-such-driver.json";

TEST(BackendChoice, AnUnusableVulkanIsBackendUnavailableWithAMessage) {
  ASSERT_STREQ(std::getenv("VK_ICD_FILENAMES"), kMissingManifest)
      << "main() must point the loader at the missing manifest before the first Vulkan load";
  ct_context context = nullptr;
  const ct_status status = createContext(CT_BACKEND_VULKAN_RT, &context);
  EXPECT_EQ(status, CT_ERROR_BACKEND_UNAVAILABLE) << ct_status_name(status);
  if (status == CT_OK) {
    ct_context_destroy(context);
    return;
  }
  EXPECT_GT(std::strlen(ct_last_error_message()), 0u);
  EXPECT_EQ(context, nullptr) << "the handle was written on error";
}

TEST(BackendChoice, AutoWithoutAVulkanDriverRunsOnEmbree) {
  ct_context context = nullptr;
  ASSERT_EQ(createContext(CT_BACKEND_AUTO, &context), CT_OK) << ct_last_error_message();
  ct_backend_kind kind = CT_BACKEND_AUTO;
  EXPECT_EQ(ct_context_backend(context, &kind), CT_OK);
  EXPECT_EQ(kind, CT_BACKEND_EMBREE);
  ct_context_destroy(context);
}

}  // namespace

int main(int argc, char** argv) {
  // Both names: VK_DRIVER_FILES is the newer one and wins over VK_ICD_FILENAMES in loaders
  // from 1.3.207 on; VK_ADD_DRIVER_FILES would add drivers back.
  setenv("VK_ICD_FILENAMES", kMissingManifest, 1);
  setenv("VK_DRIVER_FILES", kMissingManifest, 1);
  unsetenv("VK_ADD_DRIVER_FILES");
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
