/* SPDX-License-Identifier: MIT */
#pragma once
// The one place that knows which ray backends were built in and picks among them.

#include <memory>
#include <string>

#include "cinetrack/cinetrack.h"
#include "sdk/core/Status.h"
#include "sdk/evaluator/TrackEvaluator.h"
#include "sdk/ray/RayBackend.h"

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

Result<std::unique_ptr<RayBackend>> createRayBackend(ct_backend_kind kind, uint32_t workerThreads);

// The evaluator that plans on this backend: the CPU evaluator over the backend's rays for
// Embree; the GPU evaluator for Vulkan.
Result<std::shared_ptr<TrackEvaluator>> createTrackEvaluator(ct_backend_kind kind);

}  // namespace cinetrack::capi
