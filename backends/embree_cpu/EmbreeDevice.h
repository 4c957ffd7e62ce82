/* SPDX-License-Identifier: MIT */
#pragma once
// The Embree device of a backend and the scene handles its snapshots share; internal to
// the Embree backend (this folder), which keeps Embree's headers out of its public one.

#include <embree3/rtcore.h>
#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "sdk/core/Status.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

struct SceneReleaser {
  void operator()(RTCSceneTy* scene) const noexcept {
    if (scene) rtcReleaseScene(scene);
  }
};
// Scenes are shared between the backend and every snapshot that traces them; the last
// owner releases the Embree reference.
using SharedScene = std::shared_ptr<RTCSceneTy>;
inline SharedScene adoptScene(RTCScene scene) {
  return SharedScene(scene, SceneReleaser{});
}

struct GeometryReleaser {
  void operator()(RTCGeometryTy* geometry) const noexcept {
    if (geometry) rtcReleaseGeometry(geometry);
  }
};
using OwnedGeometry = std::unique_ptr<RTCGeometryTy, GeometryReleaser>;

inline const char* embreeErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error";
}

// Owns the RTCDevice and holds the worker pool every build and trace runs on. Shared by the
// backend and all its snapshots, so it outlives the last scene anyone can still trace.
class EmbreeDevice {
 public:
  static Result<std::shared_ptr<EmbreeDevice>> create(WorkerPoolPtr pool) {
    RTCDevice device = rtcNewDevice("verbose=0");
    if (!device) {
      const RTCError code = rtcGetDeviceError(nullptr);
      return Status(StatusCode::BackendUnavailable,
                    std::string("embree: rtcNewDevice failed: ") + embreeErrorName(code));
    }
    return std::shared_ptr<EmbreeDevice>(new EmbreeDevice(device, std::move(pool)));
  }

  ~EmbreeDevice() { rtcReleaseDevice(device_); }
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice handle() const { return device_; }
  WorkerPool& pool() { return *pool_; }
  int threadCount() const { return pool_->concurrency(); }

  void setMemoryLimit(size_t bytes) { memoryLimit_.store(bytes); }

  // The first Embree error on this thread since the last call, as a Status naming the
  // operation; Ok when there was none. Clears the error.
  Status takeError(const std::string& during) {
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) return Status::ok();
    std::string detail;
    {
      std::lock_guard<std::mutex> lock(messageMutex_);
      detail.swap(lastMessage_);
    }
    // Only our memory monitor cancels operations, and it does so for lack of memory.
    const bool outOfMemory = code == RTC_ERROR_OUT_OF_MEMORY || code == RTC_ERROR_CANCELLED;
    std::string message = "embree: " + during + ": " + embreeErrorName(code);
    if (!detail.empty()) message += " (" + detail + ")";
    return {outOfMemory ? StatusCode::OutOfMemory : StatusCode::Internal, std::move(message)};
  }

 private:
  EmbreeDevice(RTCDevice device, WorkerPoolPtr pool) : device_(device), pool_(std::move(pool)) {
    rtcSetDeviceErrorFunction(device_, &EmbreeDevice::onError, this);
    rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeDevice::onMemory, this);
  }

  static void onError(void* self, RTCError, const char* message) {
    auto* device = static_cast<EmbreeDevice*>(self);
    std::lock_guard<std::mutex> lock(device->messageMutex_);
    if (device->lastMessage_.empty() && message) device->lastMessage_ = message;
  }

  static bool onMemory(void* self, ssize_t bytes, bool post) {
    auto* device = static_cast<EmbreeDevice*>(self);
    const size_t limit = device->memoryLimit_.load(std::memory_order_relaxed);
    if (bytes > 0 && !post && limit != 0 &&
        device->bytesInUse_.load(std::memory_order_relaxed) + bytes > static_cast<int64_t>(limit))
      return false;  // refused before allocating: must not be counted
    device->bytesInUse_.fetch_add(bytes, std::memory_order_relaxed);
    return true;
  }

  RTCDevice device_;
  WorkerPoolPtr pool_;
  std::mutex messageMutex_;
  std::string lastMessage_;
  std::atomic<size_t> memoryLimit_{0};
  std::atomic<int64_t> bytesInUse_{0};
};

}  // namespace cinetrack
