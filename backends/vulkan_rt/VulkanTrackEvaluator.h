/* SPDX-License-Identifier: MIT */
#pragma once
// The track evaluator on the GPU (docs/DESIGN.md#backends, paper section 5.3): one plan's whole
// evaluation on the device that holds the scene. A ray-tracing pipeline fills the
// visibility texture (occluded and collided counts per track and step, the paper's
// figure 5, and with swept collision a crossed bit from one more ray per step, camera
// point k - 1 to k) and a compute shader turns it into every track's costs and the
// half-axis histograms; the host reads back only those (and the texture on request),
// adds the per-track transition term and takes the argmin with the shared
// lowestCostTrack rule.
//
// What depends only on the track set (canonical positions at every step, start tangents,
// histogram bins) is uploaded once and reused while the set's content, the step count,
// the histogram resolution and the extents stay the same; a plan uploads only its
// transform, scales, target samples, sphere centres and time weights (a few kB).
//
// It traces VulkanRaySnapshots only (the scene must live on the same device), and binds
// itself on first use to the snapshot's VulkanContext. Camera points and costs are
// computed in float relative to the plan's origin; the distance-range step, the one cost
// a float rounding could flip, is recomputed in double on the host for the rare track
// that comes within 1e-4 m of a bound, so costs agree with CpuTrackEvaluator to about
// 1e-6 plus the weight of any ray classified differently. A pruned request is answered
// exhaustively (every cost exact, histogram stride 1), which the contract allows.
//
// Thread-safe: concurrent evaluate() calls are serialised (the evaluator owns one set of
// device buffers). A lost device gives DeviceLost, never a crash.

#include <cstdint>
#include <memory>
#include <mutex>

#include "sdk/evaluator/TrackEvaluator.h"

namespace cinetrack {

struct VulkanEvaluationScenes;  // VulkanTrackEvaluator.cpp

class VulkanTrackEvaluator final : public TrackEvaluator {
 public:
  VulkanTrackEvaluator();
  ~VulkanTrackEvaluator() override;
  VulkanTrackEvaluator(const VulkanTrackEvaluator&) = delete;
  VulkanTrackEvaluator& operator=(const VulkanTrackEvaluator&) = delete;

  const char* name() const override { return "vulkan_rt"; }

  // InvalidArgument for a request that fails validate() or a snapshot that is not a
  // VulkanRaySnapshot; DeviceLost, OutOfMemory or Internal for the device's failures.
  Result<EvaluationResult> evaluate(const RaySnapshot& scene,
                                    const EvaluationRequest& request) override;

  // Motion slices (VulkanRaySnapshots of the same device, at most kMaxMotionSlices): each
  // run of steps that shares a slice is traced in launches of its own, with the slice's
  // TLAS bound.
  bool tracesMotionSlices() const override { return true; }

  // How many times a track set was prepared and uploaded (tests check that it is reused).
  uint64_t preparationCount() const;

 private:
  struct DeviceState;  // VulkanEvaluationDevice.h

  // evaluate() for a valid request on the scenes' device, under mutex_.
  Result<EvaluationResult> evaluateOnDevice(const VulkanEvaluationScenes& scenes,
                                            const EvaluationRequest& request);

  mutable std::mutex mutex_;
  std::unique_ptr<DeviceState> device_;
  uint64_t preparationCount_ = 0;
};

}  // namespace cinetrack
