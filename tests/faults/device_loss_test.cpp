// A lost or missing Vulkan device, seen through the C ABI. The C ABI is linked as static
// objects here (not the shared library) so that the test can reach the Vulkan context
// behind a scene and make its device "lost" with VulkanContext's fault-injection hook;
// everything else goes through the ct_* functions a host calls.
//
// What must hold: after a loss, ct_scene_commit returns CT_ERROR_DEVICE_LOST with a
// message; rays are answered conservatively (occluded), never with garbage; a tracker's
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

#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "capi/src/Handles.h"
#include "cinetrack/cinetrack.h"

namespace {

const float kCube[24] = {-0.5f, -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, 0.5f, 0.5f,
                         -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f,
                         -0.5f, 0.5f,  0.5f,  0.5f,  0.5f,  -0.5f, 0.5f, 0.5f};
const uint32_t kCubeTriangles[36] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                     3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};

ct_status vulkanContext(ct_context* out) {
  ct_context_desc desc;
  std::memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_VULKAN_RT;
  return ct_context_create(&desc, out);
}

// A floor and a pillar, committed.
void buildScene(ct_scene scene) {
  uint32_t cube = 0, id = 0;
  ASSERT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK)
      << ct_last_error_message();
  const double floor[16] = {40, 0, 0, 0, 0, 1, 0, 0, 0, 0, 40, 0, 0, -0.5, 0, 1};
  const double pillar[16] = {1, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 2, 1.5, -4, 1};
  ASSERT_EQ(ct_scene_add_instance(scene, cube, floor, 0, &id), CT_OK);
  ASSERT_EQ(ct_scene_add_instance(scene, cube, pillar, CT_INSTANCE_DYNAMIC, &id), CT_OK);
  ASSERT_EQ(ct_scene_commit(scene), CT_OK) << ct_last_error_message();
}

uint8_t classOfRayDown(ct_scene scene, ct_status* status = nullptr) {
  const float origin[3] = {0, 5, 0}, target[3] = {0, -5, 0};
  uint8_t c = 0xFF;
  const ct_status s = ct_scene_classify_rays(scene, origin, target, 1, &c);
  if (status) *status = s;
  return c;
}

// The device under a scene, reached the way only a test may: through the handle's
// internals and the snapshot's Vulkan type.
std::shared_ptr<cinetrack::VulkanContext> deviceOf(ct_scene scene) {
  const auto snapshot = scene->scene->snapshot();
  const auto* vulkan = dynamic_cast<const cinetrack::VulkanRaySnapshot*>(snapshot->rays.get());
  return vulkan ? vulkan->context() : nullptr;
}

TEST(DeviceLoss, CommitReportsItRaysStayConservativeAndANewContextRecovers) {
  ct_context context = nullptr;
  if (vulkanContext(&context) != CT_OK)
    GTEST_SKIP() << "no Vulkan ray-tracing device here (" << ct_last_error_message()
                 << "); CI has lavapipe with ray tracing";
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK) << ct_last_error_message();
  buildScene(scene);
  ct_tracker tracker = nullptr;
  ASSERT_EQ(
      ct_tracker_create(
          scene, R"({"async": false, "tracks": 32, "steps": 10, "predictor": "constant_velocity"})",
          &tracker),
      CT_OK)
      << ct_last_error_message();
  ct_target_state target;
  std::memset(&target, 0, sizeof target);
  target.struct_size = sizeof target;
  ct_camera_pose pose;
  std::memset(&pose, 0, sizeof pose);
  pose.struct_size = sizeof pose;
  ASSERT_EQ(ct_tracker_update(tracker, 1.0 / 60.0, &target, &pose), CT_OK)
      << ct_last_error_message();
  EXPECT_EQ(classOfRayDown(scene), CT_RAY_OCCLUDED);

  const auto device = deviceOf(scene);
  ASSERT_NE(device, nullptr) << "a VULKAN_RT scene's snapshot is not a Vulkan one";
  device->injectDeviceLossForTesting();

  // Rays are answered without a crash and conservatively.
  ct_status classifyStatus = CT_OK;
  const uint8_t afterLoss = classOfRayDown(scene, &classifyStatus);
  if (classifyStatus == CT_OK)
    EXPECT_EQ(afterLoss, CT_RAY_OCCLUDED);
  else
    EXPECT_EQ(classifyStatus, CT_ERROR_DEVICE_LOST);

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
  ct_tracker_stats stats;
  std::memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  ASSERT_EQ(ct_tracker_get_stats(tracker, &stats), CT_OK);
  EXPECT_GT(stats.failed_plans, 0u) << "plans on a lost device must fail, not pretend";

  // Destroy and recreate, as CT_ERROR_DEVICE_LOST asks: the new context has a new device.
  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  ASSERT_EQ(vulkanContext(&context), CT_OK) << ct_last_error_message();
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK) << ct_last_error_message();
  buildScene(scene);
  EXPECT_EQ(classOfRayDown(scene), CT_RAY_OCCLUDED);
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

struct Log {
  std::vector<std::string> info;
  static void capture(void* self, ct_log_level level, const char* message) {
    if (level == CT_LOG_INFO) static_cast<Log*>(self)->info.emplace_back(message);
  }
};

TEST_F(NoVulkanDriver, VulkanIsBackendUnavailableAndAutoFallsBackToEmbreeSayingWhy) {
  ct_context context = nullptr;
  EXPECT_EQ(vulkanContext(&context), CT_ERROR_BACKEND_UNAVAILABLE);
  EXPECT_NE(std::string(ct_last_error_message()).find("VULKAN_RT"), std::string::npos)
      << ct_last_error_message();
  EXPECT_EQ(context, nullptr);

  Log log;
  ct_context_desc desc;
  std::memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_AUTO;
  desc.log_callback = &Log::capture;
  desc.log_user_data = &log;
  ASSERT_EQ(ct_context_create(&desc, &context), CT_OK) << ct_last_error_message();
  ct_backend_kind kind = CT_BACKEND_AUTO;
  ASSERT_EQ(ct_context_backend(context, &kind), CT_OK);
  EXPECT_EQ(kind, CT_BACKEND_EMBREE);
  ASSERT_FALSE(log.info.empty()) << "AUTO must say what it chose";
  EXPECT_NE(log.info.front().find("AUTO chose Embree: "), std::string::npos) << log.info.front();
  EXPECT_GT(log.info.front().size(), std::string("AUTO chose Embree: ").size() + 10) << "and why";
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);
  buildScene(scene);
  EXPECT_EQ(classOfRayDown(scene), CT_RAY_OCCLUDED);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
}

}  // namespace
