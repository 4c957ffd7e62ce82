/* SPDX-License-Identifier: MIT */
#pragma once
// The one place that knows which ray backends were built in and picks among them.

#include <memory>
#include <string>

#include "cinetrack/cinetrack.h"
#include "sdk/core/Status.h"
#include "sdk/evaluator/TrackEvaluator.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack::capi {

struct BackendChoice {
  ct_backend_kind kind = CT_BACKEND_EMBREE;
  std::string reason;  // why this one, for the log
  // The backend's device, for the context to hold for its whole life, so that all its
  // scenes (and those of other contexts alive at the same time) share one; opaque here
  // (a VulkanContext for VULKAN_RT), null for Embree.
  std::shared_ptr<void> device;
};

// Resolves AUTO and checks that an explicit choice can run here.
Result<BackendChoice> chooseBackend(int32_t requested);

// pool: the context's, which Embree's builds and large ray batches run on.
Result<std::unique_ptr<RayBackend>> createRayBackend(ct_backend_kind kind,
                                                     const WorkerPoolPtr& pool);

// The evaluator that plans on this backend: the CPU evaluator over the backend's rays for
// Embree, on the context's pool; the GPU evaluator for Vulkan.
Result<std::shared_ptr<TrackEvaluator>> createTrackEvaluator(ct_backend_kind kind,
                                                             const WorkerPoolPtr& pool);

}  // namespace cinetrack::capi
