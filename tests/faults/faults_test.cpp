// SPDX-License-Identifier: MIT
// Faults a host can meet, through the C ABI: every one gives a documented status or log
// message and leaves the library usable.
//   - the scene memory limit of ct_context_desc: a mesh or a scene beyond it is
//     CT_ERROR_OUT_OF_MEMORY, never a crash, and the refused add changes nothing;
//   - a context destroyed while it still owns scenes and trackers reports them;
//   - backend choice: AUTO says what it chose and why (an unusable Vulkan is in
//     no_vulkan_driver_test.cpp, a process of its own).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "tests/faults/FaultTestSupport.h"

namespace {

using namespace cinetrack::faults;

constexpr uint64_t kCubeBytes = 8 * 12 + 12 * 12;  // as the limit counts a mesh
constexpr uint64_t kInstanceBytes = 128;
const double kIdentity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

ct_context makeContext(uint64_t limit, Log* log = nullptr) {
  ct_context_desc desc = contextDesc(CT_BACKEND_EMBREE, log);
  desc.worker_threads = 1;
  desc.scene_memory_limit_bytes = limit;
  ct_context context = nullptr;
  EXPECT_EQ(ct_context_create(&desc, &context), CT_OK) << ct_last_error_message();
  return context;
}

TEST(SceneMemoryLimit, AMeshBeyondTheLimitIsOutOfMemoryAndChangesNothing) {
  ct_context context = makeContext(kCubeBytes + kInstanceBytes + 100);
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);

  // A mesh alone larger than the limit: refused before its buffers are read.
  std::vector<float> xyz(3 * 1000, 0.0f);
  std::vector<uint32_t> indices(3 * 1000, 0);
  uint32_t id = 12345;
  EXPECT_EQ(ct_scene_add_mesh(scene, xyz.data(), 1000, indices.data(), 1000, &id),
            CT_ERROR_OUT_OF_MEMORY);
  EXPECT_NE(std::string(ct_last_error_message()).find("scene_memory_limit_bytes"),
            std::string::npos)
      << ct_last_error_message();
  EXPECT_EQ(id, 12345u) << "out_mesh_id written on error";

  // What fits still goes in, and works.
  uint32_t cube = 0, instance = 0;
  ASSERT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK)
      << ct_last_error_message();
  ASSERT_EQ(ct_scene_add_instance(scene, cube, kIdentity, 0, &instance), CT_OK)
      << ct_last_error_message();
  ASSERT_EQ(ct_scene_commit(scene), CT_OK);
  EXPECT_EQ(classDownAt(scene, 0), CT_RAY_OCCLUDED);

  // The limit is now reached: a second mesh and a second instance are refused ...
  uint32_t second = 777;
  EXPECT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &second),
            CT_ERROR_OUT_OF_MEMORY);
  EXPECT_EQ(second, 777u);
  EXPECT_EQ(ct_scene_add_instance(scene, cube, kIdentity, CT_INSTANCE_DYNAMIC, &second),
            CT_ERROR_OUT_OF_MEMORY);
  EXPECT_EQ(second, 777u);
  // ... and have changed nothing: the scene commits and traces as before.
  ASSERT_EQ(ct_scene_commit(scene), CT_OK);
  EXPECT_EQ(classDownAt(scene, 0), CT_RAY_OCCLUDED);
  EXPECT_EQ(classDownAt(scene, 3), CT_RAY_VISIBLE);

  // Removing gives the room back.
  ASSERT_EQ(ct_scene_remove_instance(scene, instance), CT_OK);
  ASSERT_EQ(ct_scene_remove_mesh(scene, cube), CT_OK);
  ASSERT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK)
      << ct_last_error_message();
  ASSERT_EQ(ct_scene_add_instance(scene, cube, kIdentity, 0, &instance), CT_OK)
      << ct_last_error_message();

  ct_scene_destroy(scene);
  ct_context_destroy(context);
}

TEST(SceneMemoryLimit, ASceneGrowingPastTheLimitIsRefusedAtTheAddThatPassesIt) {
  constexpr int kFits = 5;
  ct_context context = makeContext(kCubeBytes + kFits * kInstanceBytes);
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);
  uint32_t cube = 0, id = 0;
  ASSERT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK);
  double t[16];
  std::memcpy(t, kIdentity, sizeof t);
  for (int i = 0; i < kFits; ++i) {
    t[12] = 2.0 * i;
    ASSERT_EQ(ct_scene_add_instance(scene, cube, t, 0, &id), CT_OK)
        << "instance " << i << ": " << ct_last_error_message();
  }
  t[12] = 2.0 * kFits;
  EXPECT_EQ(ct_scene_add_instance(scene, cube, t, 0, &id), CT_ERROR_OUT_OF_MEMORY);
  // Each scene has its own budget.
  ct_scene other = nullptr;
  ASSERT_EQ(ct_scene_create(context, &other), CT_OK);
  EXPECT_EQ(ct_scene_add_mesh(other, kCube, 8, kCubeTriangles, 12, &id), CT_OK)
      << ct_last_error_message();
  ct_scene_destroy(other);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
}

TEST(SceneMemoryLimit, ZeroAndOlderCallersMeanNoLimit) {
  // A caller of the 0.1.0 header passes 32 bytes: the limit field it does not know is not
  // read, even if memory behind the struct holds garbage.
  ct_context_desc desc = contextDesc(CT_BACKEND_EMBREE);
  desc.struct_size = 32;
  desc.scene_memory_limit_bytes = 1;  // beyond the caller's struct_size: must be ignored
  ct_context context = nullptr;
  ASSERT_EQ(ct_context_create(&desc, &context), CT_OK) << ct_last_error_message();
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);
  uint32_t cube = 0;
  EXPECT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK)
      << ct_last_error_message();
  ct_scene_destroy(scene);
  ct_context_destroy(context);

  // A size that ends inside the field is no version of the struct.
  desc.struct_size = 36;
  context = nullptr;
  EXPECT_EQ(ct_context_create(&desc, &context), CT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(ct_last_error_message()).find("struct_size"), std::string::npos);
  EXPECT_EQ(context, nullptr);
}

TEST(ContextDestroy, ReportsTheScenesAndTrackersItStillOwns) {
  Log log;
  ct_context context = makeContext(0, &log);
  ct_scene scene = nullptr;
  ct_tracker tracker = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);
  buildFloorScene(scene);
  ASSERT_EQ(ct_tracker_create(
                scene, R"({"threads": {"async": false}, "tracks": {"count": 32, "steps": 10}})",
                &tracker),
            CT_OK)
      << ct_last_error_message();
  ct_scene_destroy(scene);  // the tracker keeps the scene alive

  log.messages.clear();
  ct_context_destroy(context);
  EXPECT_TRUE(log.has(CT_LOG_WARNING, "1 scene(s) and 1 tracker(s)"))
      << "no report of what is still alive";

  // What was reported keeps working, and logs through the destroyed context's callback.
  auto target = zeroedWithSize<ct_target_state>();
  auto pose = zeroedWithSize<ct_camera_pose>();
  for (int frame = 0; frame < 30; ++frame) {
    target.position[2] = -0.025 * frame;
    ASSERT_EQ(ct_tracker_update(tracker, 1.0 / 60.0, &target, &pose), CT_OK)
        << ct_last_error_message();
  }
  EXPECT_TRUE(std::isfinite(pose.position[0]) && std::isfinite(pose.position[1]) &&
              std::isfinite(pose.position[2]));
  ct_tracker_destroy(tracker);  // frees the scene, then the context
}

TEST(ContextDestroy, SaysNothingWhenEverythingWasDestroyed) {
  Log log;
  ct_context context = makeContext(0, &log);
  ct_scene scene = nullptr;
  ASSERT_EQ(ct_scene_create(context, &scene), CT_OK);
  ct_scene_destroy(scene);
  log.messages.clear();
  ct_context_destroy(context);
  EXPECT_FALSE(log.has(CT_LOG_WARNING, "still owns"));
}

TEST(BackendChoice, AutoSaysWhatItChoseAndWhy) {
  Log log;
  ct_context context = nullptr;
  ASSERT_EQ(createContext(CT_BACKEND_AUTO, &context, &log), CT_OK) << ct_last_error_message();
  ct_backend_kind kind = CT_BACKEND_AUTO;
  ASSERT_EQ(ct_context_backend(context, &kind), CT_OK);
  ASSERT_TRUE(kind == CT_BACKEND_EMBREE || kind == CT_BACKEND_VULKAN_RT);
  EXPECT_TRUE(
      log.has(CT_LOG_INFO, kind == CT_BACKEND_EMBREE ? "AUTO chose Embree" : "AUTO chose Vulkan"))
      << "AUTO must say which backend it chose";
  ct_context_destroy(context);
}

}  // namespace
