#include "capi/src/BackendFactory.h"

#include "sdk/evaluator/CpuTrackEvaluator.h"

#if CINETRACK_HAS_EMBREE
#include "backends/embree_cpu/EmbreeRayBackend.h"
#endif

namespace cinetrack::capi {

Result<BackendChoice> chooseBackend(int32_t requested) {
  switch (requested) {
    case CT_BACKEND_AUTO:
#if CINETRACK_HAS_EMBREE
      return BackendChoice{CT_BACKEND_EMBREE,
                           "AUTO chose Embree: this build has no Vulkan ray-tracing backend"};
#else
      return Status{StatusCode::BackendUnavailable, "backend: no ray backend was built in"};
#endif
    case CT_BACKEND_EMBREE:
#if CINETRACK_HAS_EMBREE
      return BackendChoice{CT_BACKEND_EMBREE, "Embree chosen explicitly"};
#else
      return Status{StatusCode::BackendUnavailable,
                    "backend: EMBREE was not built in (configure with CINETRACK_WITH_EMBREE=ON)"};
#endif
    case CT_BACKEND_VULKAN_RT:
      return Status{StatusCode::BackendUnavailable,
                    "backend: VULKAN_RT is not available in this build"};
    default:
      break;
  }
  return invalidArgument("backend: " + std::to_string(requested) +
                         " is not a ct_backend_kind");
}

Result<std::unique_ptr<RayBackend>> createRayBackend(ct_backend_kind kind, uint32_t workerThreads) {
#if CINETRACK_HAS_EMBREE
  if (kind == CT_BACKEND_EMBREE) {
    auto backend = EmbreeRayBackend::create(static_cast<int>(workerThreads));
    if (!backend) return backend.status();
    return std::unique_ptr<RayBackend>(std::move(backend).value());
  }
#endif
  (void)workerThreads;
  return Status{StatusCode::BackendUnavailable,
                "backend " + std::to_string(static_cast<int>(kind)) + " is not built in"};
}

Result<std::shared_ptr<TrackEvaluator>> createTrackEvaluator(ct_backend_kind kind) {
  if (kind == CT_BACKEND_EMBREE) return std::shared_ptr<TrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
  return Status{StatusCode::BackendUnavailable,
                "backend " + std::to_string(static_cast<int>(kind)) + " has no track evaluator in this build"};
}

}  // namespace cinetrack::capi
