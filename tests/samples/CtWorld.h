/* SPDX-License-Identifier: MIT */
#pragma once
// What the sample-program tests share: a context and a scene made through the C ABI,
// destroyed in order. Embree, the reference backend, when built; else whatever AUTO picks.

#include <gtest/gtest.h>

#include <cstring>

#include "cinetrack/cinetrack.h"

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

}  // namespace ctsamples::test
