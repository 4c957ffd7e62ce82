/* SPDX-License-Identifier: MIT */
#pragma once
// What the sample-program tests share: a context and a scene made through the C ABI,
// destroyed in order (Embree, the reference backend, when built; else whatever AUTO
// picks), and rays classified through the same ABI.

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/SceneDescription.h"

namespace ctsamples::test {

class CtWorld {
 public:
  CtWorld() {
    ct_context_desc desc;
    std::memset(&desc, 0, sizeof desc);
    desc.struct_size = sizeof desc;
    desc.backend = CT_BACKEND_EMBREE;
    if (ct_context_create(&desc, &context_) != CT_OK) {
      desc.backend = CT_BACKEND_AUTO;
      EXPECT_EQ(ct_context_create(&desc, &context_), CT_OK) << ct_last_error_message();
    }
    EXPECT_EQ(ct_scene_create(context_, &scene_), CT_OK) << ct_last_error_message();
  }
  ~CtWorld() {
    ct_scene_destroy(scene_);
    ct_context_destroy(context_);
  }
  CtWorld(const CtWorld&) = delete;
  CtWorld& operator=(const CtWorld&) = delete;
  ct_scene scene() const { return scene_; }

 private:
  ct_context context_ = nullptr;
  ct_scene scene_ = nullptr;
};

inline Vec3 toVec3(const double* xyz) {
  return Vec3(xyz[0], xyz[1], xyz[2]);
}

// Classifies rays in one call; each ray is (origin, target).
inline std::vector<uint8_t> classify(ct_scene scene,
                                     const std::vector<std::pair<Vec3, Vec3>>& rays) {
  std::vector<float> origins, targets;
  for (const auto& [o, t] : rays) {
    origins.insert(origins.end(), {static_cast<float>(o.x()), static_cast<float>(o.y()),
                                   static_cast<float>(o.z())});
    targets.insert(targets.end(), {static_cast<float>(t.x()), static_cast<float>(t.y()),
                                   static_cast<float>(t.z())});
  }
  std::vector<uint8_t> classes(rays.size(), 255);
  EXPECT_EQ(ct_scene_classify_rays(scene, origins.data(), targets.data(),
                                   static_cast<uint32_t>(rays.size()), classes.data()),
            CT_OK)
      << ct_last_error_message();
  return classes;
}

}  // namespace ctsamples::test
