// SPDX-License-Identifier: MIT
// A lost or missing Vulkan device, seen through the C ABI. The C ABI is linked as static
// objects here (not the shared library) so that the test can reach the Vulkan context
// behind a scene and make its device "lost" with VulkanContext's fault-injection hook;
// everything else goes through the ct_* functions a host calls.
//
// What must hold: after a loss, ct_scene_classify_rays and ct_scene_commit return
// CT_ERROR_DEVICE_LOST with a message (the classify leaving its output alone); rays the
// planner casts are answered conservatively (occluded), never with garbage; a tracker's
// plans fail without a crash while its update keeps returning finite poses; and a context
// created afterwards gets a fresh device. Without a usable device, VULKAN_RT is
// CT_ERROR_BACKEND_UNAVAILABLE and AUTO falls back to Embree, saying why.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "tests/faults/FaultTestSupport.h"
#include "tests/faults/VulkanDeviceOf.h"

namespace {

using namespace cinetrack::faults;

ct_status vulkanContext(ct_context* out) {
  return createContext(CT_BACKEND_VULKAN_RT, out);
}

TEST(DeviceLoss, CommitReportsItRaysStayConservativeAndANewContextRecovers) {
  ct_context context = nullptr;
  if (vulkanContext(&context) != CT_OK)
    GTEST_SKIP() << "no Vulkan ray-tracing device here (" << ct_last_error_message()
                 << "); CI has lavapipe with ray tracing";
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK) << ct_last_error_message();
  buildFloorScene(scene, true);
  ct_tracker tracker = nullptr;
  ASSERT_EQ(
      ct_tracker_create(
          scene,
          R"({"threads": {"async": false}, "tracks": {"count": 32, "steps": 10}, "prediction": {"predictor": "constant_velocity"}})",
          &tracker),
      CT_OK)
      << ct_last_error_message();
  auto target = zeroedWithSize<ct_target_state>();
  auto pose = zeroedWithSize<ct_camera_pose>();
  ASSERT_EQ(ct_tracker_update(tracker, 1.0 / 60.0, &target, &pose), CT_OK)
      << ct_last_error_message();
  EXPECT_EQ(classDownAt(scene, 0), CT_RAY_OCCLUDED);
  // Clear of the floor's edge: visible while the device works.
  EXPECT_EQ(classDownAt(scene, 30), CT_RAY_VISIBLE);

  const auto device = deviceOf(scene);
  ASSERT_NE(device, nullptr) << "a VULKAN_RT scene's snapshot is not a Vulkan one";
  device->injectDeviceLossForTesting();

  // The host's own rays say so at once, and leave the output alone.
  ct_status classifyStatus = CT_OK;
  EXPECT_EQ(classDownAt(scene, 30, &classifyStatus), 0xFF) << "classes_out written on error";
  EXPECT_EQ(classifyStatus, CT_ERROR_DEVICE_LOST);
  EXPECT_NE(std::string(ct_last_error_message()).find("lost"), std::string::npos)
      << ct_last_error_message();
  // The planner's rays, through the snapshot interface, are answered without a crash and
  // conservatively: the ray that was visible is now occluded.
  const cinetrack::RayQuery clearRay{{30, 10, 0}, {30, -10, 0}};
  const auto& rays = *scene->scene->snapshot()->rays;
  cinetrack::RayClass c = cinetrack::RayClass::Visible;
  rays.classify(&clearRay, 1, 1e-4f, &c);
  EXPECT_EQ(c, cinetrack::RayClass::Occluded);
  c = cinetrack::RayClass::Visible;
  EXPECT_EQ(rays.classifyChecked(&clearRay, 1, 1e-4f, &c).code(),
            cinetrack::StatusCode::DeviceLost);
  EXPECT_EQ(c, cinetrack::RayClass::Occluded);

  // The commit says what happened.
  const double moved[16] = {1, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 3, 1.5, -4, 1};
  EXPECT_EQ(ct_scene_set_transform(scene, 2, moved), CT_OK) << ct_last_error_message();
  EXPECT_EQ(ct_scene_commit(scene), CT_ERROR_DEVICE_LOST);
  EXPECT_GT(std::strlen(ct_last_error_message()), 0u);

  // The tracker's plans fail; its updates do not, and the pose stays finite.
  for (int frame = 0; frame < 40; ++frame) {
    target.position[2] = -0.025 * frame;
    ASSERT_EQ(ct_tracker_update(tracker, 1.0 / 60.0, &target, &pose), CT_OK)
        << ct_last_error_message();
    for (double v : pose.position) ASSERT_TRUE(std::isfinite(v));
  }
  auto stats = zeroedWithSize<ct_tracker_stats>();
  ASSERT_EQ(ct_tracker_get_stats(tracker, &stats), CT_OK);
  EXPECT_GT(stats.failed_plans, 0u) << "plans on a lost device must fail, not pretend";

  // Destroy and recreate, as CT_ERROR_DEVICE_LOST asks: the new context has a new device.
  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  ASSERT_EQ(vulkanContext(&context), CT_OK) << ct_last_error_message();
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK) << ct_last_error_message();
  buildFloorScene(scene, true);
  EXPECT_EQ(classDownAt(scene, 0), CT_RAY_OCCLUDED);
  EXPECT_NE(deviceOf(scene), device);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
}

// The Vulkan loader finds no driver at all: what a machine without a GPU driver sees.
class NoVulkanDriver : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"VK_ICD_FILENAMES", "VK_DRIVER_FILES"}) {
      const char* value = std::getenv(name);
      saved_.emplace_back(name, value ? std::optional<std::string>(value) : std::nullopt);
      setenv(name, "/nonexistent/cinetrack-no-driver.json", 1);
    }
  }
  void TearDown() override {
    for (const auto& [name, value] : saved_) {
      if (value)
        setenv(name.c_str(), value->c_str(), 1);
      else
        unsetenv(name.c_str());
    }
  }
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_;
};

TEST_F(NoVulkanDriver, VulkanIsBackendUnavailableAndAutoFallsBackToEmbreeSayingWhy) {
  ct_context context = nullptr;
  EXPECT_EQ(vulkanContext(&context), CT_ERROR_BACKEND_UNAVAILABLE);
  EXPECT_NE(std::string(ct_last_error_message()).find("VULKAN_RT"), std::string::npos)
      << ct_last_error_message();
  EXPECT_EQ(context, nullptr);

  Log log;
  ASSERT_EQ(createContext(CT_BACKEND_AUTO, &context, &log), CT_OK) << ct_last_error_message();
  ct_backend_kind kind = CT_BACKEND_AUTO;
  ASSERT_EQ(ct_context_backend(context, &kind), CT_OK);
  EXPECT_EQ(kind, CT_BACKEND_EMBREE);
  const std::string chose = log.first(CT_LOG_INFO);
  ASSERT_FALSE(chose.empty()) << "AUTO must say what it chose";
  EXPECT_NE(chose.find("AUTO chose Embree: "), std::string::npos) << chose;
  EXPECT_GT(chose.size(), std::string("AUTO chose Embree: ").size() + 10) << "and why";
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);
  buildFloorScene(scene, true);
  EXPECT_EQ(classDownAt(scene, 0), CT_RAY_OCCLUDED);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
}

}  // namespace
