#pragma once
// The objects behind the opaque handles of the C ABI.

#include <atomic>
#include <memory>
#include <string>

#include "cinetrack/cinetrack.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracker/Tracker.h"

struct ct_context_t {
  ct_backend_kind backend = CT_BACKEND_EMBREE;
  uint32_t workerThreads = 0;
  ct_log_callback logCallback = nullptr;
  void* logUserData = nullptr;
  // One reference for the context handle and one per scene or tracker made from it, so a
  // context destroyed before its scenes lives on until the last of them is gone.
  std::atomic<int> references{1};
  std::atomic<int> liveScenes{0};

  void retain() { references.fetch_add(1); }
  void release() {
    if (references.fetch_sub(1) == 1) delete this;
  }

  void log(ct_log_level level, const std::string& message) const {
    if (logCallback) logCallback(logUserData, level, message.c_str());
  }
};

struct ct_scene_t {
  ct_context_t* context = nullptr;
  std::unique_ptr<cinetrack::Scene> scene;
  // One reference for the handle and one per tracker planning through it.
  std::atomic<int> references{1};

  void retain() { references.fetch_add(1); }
  void release() {
    if (references.fetch_sub(1) != 1) return;
    ct_context_t* owner = context;
    delete this;
    owner->liveScenes.fetch_sub(1);
    owner->release();
  }
};

struct ct_tracker_t {
  ct_scene_t* scene = nullptr;
  std::unique_ptr<cinetrack::Tracker> tracker;
};
