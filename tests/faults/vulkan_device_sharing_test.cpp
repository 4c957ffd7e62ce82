// SPDX-License-Identifier: MIT
// The Vulkan device is shared by every VULKAN_RT context alive at the same time, held by
// each context from its creation, and freed with the last of them (hosts expect destroy
// to give the GPU back); contexts created from two threads at once still get one device.
// Linked with the C ABI as static objects, like the device-loss test, to see which
// device a scene's snapshot runs on. Skipped, with a message, where no Vulkan
// ray-tracing device exists.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <memory>
#include <thread>

#include "cinetrack/cinetrack.h"
#include "tests/faults/FaultTestSupport.h"
#include "tests/faults/VulkanDeviceOf.h"

namespace {

using namespace cinetrack::faults;

#define CINETRACK_SKIP_WITHOUT_VULKAN_CONTEXT()                                        \
  do {                                                                                 \
    ct_context probe = nullptr;                                                        \
    if (createContext(CT_BACKEND_VULKAN_RT, &probe) != CT_OK)                          \
      GTEST_SKIP() << "no Vulkan ray-tracing device here (" << ct_last_error_message() \
                   << "); CI has lavapipe with ray tracing";                           \
    ct_context_destroy(probe);                                                         \
  } while (false)

TEST(VulkanDeviceSharing, ContextsAliveAtOnceShareOneDeviceUntilTheLastIsDestroyed) {
  CINETRACK_SKIP_WITHOUT_VULKAN_CONTEXT();
  ct_context first = nullptr, second = nullptr;
  ASSERT_EQ(createContext(CT_BACKEND_VULKAN_RT, &first), CT_OK) << ct_last_error_message();
  ASSERT_EQ(createContext(CT_BACKEND_VULKAN_RT, &second), CT_OK) << ct_last_error_message();
  ct_scene a = nullptr, b = nullptr;
  ASSERT_EQ(ct_scene_create(first, &a), CT_OK) << ct_last_error_message();
  ASSERT_EQ(ct_scene_create(second, &b), CT_OK) << ct_last_error_message();
  buildFloorScene(a);
  buildFloorScene(b);
  EXPECT_EQ(classDownAt(a, 0), CT_RAY_OCCLUDED);
  EXPECT_EQ(classDownAt(b, 0), CT_RAY_OCCLUDED);
  std::weak_ptr<cinetrack::VulkanContext> device = deviceOf(a);
  ASSERT_FALSE(device.expired()) << "a VULKAN_RT scene's snapshot is not a Vulkan one";
  EXPECT_EQ(deviceOf(b), device.lock()) << "two contexts alive at once created two devices";

  // The contexts hold the device, not only their scenes: a scene made after the others
  // are gone still finds it.
  ct_scene_destroy(a);
  ct_scene_destroy(b);
  EXPECT_FALSE(device.expired()) << "the device went while its contexts were alive";
  ASSERT_EQ(ct_scene_create(second, &b), CT_OK) << ct_last_error_message();
  buildFloorScene(b);
  EXPECT_EQ(deviceOf(b), device.lock());
  ct_scene_destroy(b);

  ct_context_destroy(first);
  EXPECT_FALSE(device.expired()) << "the second context still uses the device";
  ct_context_destroy(second);
  EXPECT_TRUE(device.expired()) << "destroying every context left the device alive";
}

TEST(VulkanDeviceSharing, ContextsCreatedFromTwoThreadsAtOnceGetOneDevice) {
  CINETRACK_SKIP_WITHOUT_VULKAN_CONTEXT();
  // Several rounds, each from nothing: every round races the creation of a device.
  for (int round = 0; round < 3; ++round) {
    struct Host {
      ct_context context = nullptr;
      ct_scene scene = nullptr;
      ct_status contextStatus = CT_ERROR_INTERNAL, sceneStatus = CT_ERROR_INTERNAL;
      ct_status classifyStatus = CT_ERROR_INTERNAL;
      uint8_t rayClass = 0xFF;
    };
    std::array<Host, 2> hosts;
    std::atomic<int> ready{0};
    auto run = [&ready](Host& host) {
      ready.fetch_add(1);
      while (ready.load() < 2) std::this_thread::yield();  // start together
      host.contextStatus = createContext(CT_BACKEND_VULKAN_RT, &host.context);
      if (host.contextStatus != CT_OK) return;
      host.sceneStatus = ct_scene_create(host.context, &host.scene);
      if (host.sceneStatus != CT_OK) return;
      uint32_t cube = 0, id = 0;
      if (ct_scene_add_mesh(host.scene, kCube, 8, kCubeTriangles, 12, &cube) != CT_OK ||
          ct_scene_add_instance(host.scene, cube, kFloor, 0, &id) != CT_OK ||
          ct_scene_commit(host.scene) != CT_OK)
        return;
      const float origin[3] = {0, 10, 0}, target[3] = {0, -10, 0};
      host.classifyStatus = ct_scene_classify_rays(host.scene, origin, target, 1, &host.rayClass);
    };
    std::thread other(run, std::ref(hosts[1]));
    run(hosts[0]);
    other.join();

    for (const Host& host : hosts) {
      EXPECT_EQ(host.contextStatus, CT_OK) << "round " << round;
      EXPECT_EQ(host.sceneStatus, CT_OK) << "round " << round;
      EXPECT_EQ(host.classifyStatus, CT_OK) << "round " << round;
      EXPECT_EQ(host.rayClass, CT_RAY_OCCLUDED) << "round " << round;
    }
    if (hosts[0].scene && hosts[1].scene) {
      const auto device = deviceOf(hosts[0].scene);
      EXPECT_NE(device, nullptr);
      EXPECT_EQ(deviceOf(hosts[1].scene), device) << "round " << round << ": two devices";
    }
    for (Host& host : hosts) {
      ct_scene_destroy(host.scene);
      ct_context_destroy(host.context);
    }
  }
}

}  // namespace
