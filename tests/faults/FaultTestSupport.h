/* SPDX-License-Identifier: MIT */
#pragma once
// What the fault tests share: a unit cube mesh, contexts made through ct_context_desc,
// a recorder of log messages, a committed floor (and a pillar) and a ray straight down
// onto it. Header-only: the fault programs link the C ABI differently (the shared
// library, or static objects to reach the Vulkan context).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "cinetrack/cinetrack.h"

namespace cinetrack::faults {

// Centred on the origin, counter-clockwise seen from outside.
inline const float kCube[24] = {-0.5f, -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, 0.5f, 0.5f,
                                -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f,
                                -0.5f, 0.5f,  0.5f,  0.5f,  0.5f,  -0.5f, 0.5f, 0.5f};
inline const uint32_t kCubeTriangles[36] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                            3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
// The cube stretched into a 40 m floor whose top is y = 0, and into a 3 m pillar on it.
inline const double kFloor[16] = {40, 0, 0, 0, 0, 1, 0, 0, 0, 0, 40, 0, 0, -0.5, 0, 1};
inline const double kPillar[16] = {1, 0, 0, 0, 0, 3, 0, 0, 0, 0, 1, 0, 2, 1.5, -4, 1};

struct Log {
  std::vector<std::pair<ct_log_level, std::string>> messages;
  static void capture(void* self, ct_log_level level, const char* message) {
    static_cast<Log*>(self)->messages.emplace_back(level, message);
  }
  bool has(ct_log_level level, const std::string& part) const {
    for (const auto& [l, m] : messages)
      if (l == level && m.find(part) != std::string::npos) return true;
    return false;
  }
  // The first message of that level, "" when none.
  std::string first(ct_log_level level) const {
    for (const auto& [l, m] : messages)
      if (l == level) return m;
    return {};
  }
};

// A zeroed description of the current size for backend, logging into log when given.
inline ct_context_desc contextDesc(ct_backend_kind backend, Log* log = nullptr) {
  ct_context_desc desc;
  std::memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = backend;
  if (log) {
    desc.log_callback = &Log::capture;
    desc.log_user_data = log;
  }
  return desc;
}

// ct_context_create's status; *out is the context on success.
inline ct_status createContext(ct_backend_kind backend, ct_context* out, Log* log = nullptr) {
  const ct_context_desc desc = contextDesc(backend, log);
  return ct_context_create(&desc, out);
}

// The cube mesh added to scene; its id.
inline uint32_t addCube(ct_scene scene) {
  uint32_t cube = 0;
  EXPECT_EQ(ct_scene_add_mesh(scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK)
      << ct_last_error_message();
  return cube;
}

// The floor (static) and, when asked, the pillar (dynamic, instance 2), committed.
inline void buildFloorScene(ct_scene scene, bool withPillar = false) {
  const uint32_t cube = addCube(scene);
  uint32_t id = 0;
  ASSERT_EQ(ct_scene_add_instance(scene, cube, kFloor, 0, &id), CT_OK) << ct_last_error_message();
  if (withPillar) {
    ASSERT_EQ(ct_scene_add_instance(scene, cube, kPillar, CT_INSTANCE_DYNAMIC, &id), CT_OK)
        << ct_last_error_message();
  }
  ASSERT_EQ(ct_scene_commit(scene), CT_OK) << ct_last_error_message();
}

// The class of a ray straight down through (x, 0) from 10 m above to 10 m below: what
// the scene's state is as rays see it. 0xFF when the call failed and left its output
// alone; the call's status goes to *status, or must be CT_OK when status is NULL.
inline uint8_t classDownAt(ct_scene scene, float x, ct_status* status = nullptr) {
  const float origin[3] = {x, 10, 0}, target[3] = {x, -10, 0};
  uint8_t c = 0xFF;
  const ct_status s = ct_scene_classify_rays(scene, origin, target, 1, &c);
  if (status) {
    *status = s;
  } else {
    EXPECT_EQ(s, CT_OK) << ct_last_error_message();
  }
  return c;
}

// Zeroed structs of the current size, as a host fills them.
template <typename T>
T zeroedWithSize() {
  T value;
  std::memset(&value, 0, sizeof value);
  value.struct_size = sizeof value;
  return value;
}

}  // namespace cinetrack::faults
