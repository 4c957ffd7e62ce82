/* SPDX-License-Identifier: MIT */
#pragma once
// The objects behind the opaque handles of the C ABI.

#include <atomic>
#include <memory>
#include <string>
#include <unordered_map>

#include "cinetrack/cinetrack.h"
#include "sdk/scene/Scene.h"
#include "sdk/threads/WorkerPool.h"
#include "sdk/tracker/Tracker.h"

struct ct_context_t {
  ct_backend_kind backend = CT_BACKEND_EMBREE;
  // Where every scene's builds and ray batches and every tracker's plans run.
  cinetrack::WorkerPoolPtr workerPool;
  ct_log_callback logCallback = nullptr;
  void* logUserData = nullptr;
  uint64_t sceneMemoryLimitBytes = 0;  // 0 = none; see ct_context_desc
  // BackendChoice::device: keeps the backend's shared device alive as long as the context
  // (and so every scene and tracker made from it) is.
  std::shared_ptr<void> backendDevice;
  // One reference for the context handle and one per scene or tracker made from it, so a
  // context destroyed before its scenes lives on until the last of them is gone.
  std::atomic<int> references{1};
  std::atomic<int> liveScenes{0};
  std::atomic<int> liveTrackers{0};  // for the report at destroy; trackers hold their scene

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
  // The geometry counted against the context's scene_memory_limit_bytes.
  uint64_t countedBytes = 0;
  std::unordered_map<uint32_t, uint64_t> meshBytes;  // by mesh id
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
  // The tracker's clock at the last warning about async waits: the first wait after a
  // reset is reported, then at most one every kAsyncWaitReportIntervalS.
  double lastAsyncWaitReport = -1e300;
};

namespace cinetrack::capi {
// How ct_context_desc.scene_memory_limit_bytes counts (documented in cinetrack.h).
constexpr uint64_t kCountedBytesPerVertex = 12;
constexpr uint64_t kCountedBytesPerTriangle = 12;
constexpr uint64_t kCountedBytesPerInstance = 128;
}  // namespace cinetrack::capi
