/* SPDX-License-Identifier: MIT */
#pragma once
// The Embree 3 CPU ray backend: the reference the GPU backend is checked against and the
// fallback where no GPU exists. Design notes live in backends/embree_cpu/README.md.
//
// Embree headers stay inside the .cpp (pimpl), so code that includes this header needs
// only the core.

#include <cstddef>
#include <cstdint>
#include <memory>

#include "sdk/core/Status.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

// Which Embree query a snapshot's classify() issues. Production always uses Packets16;
// SingleRays exists so the benchmark and the parity test can compare on the same scene.
enum class EmbreeTraceMode : uint8_t {
  Packets16,   // rtcIntersect16, COHERENT, consecutive rays packed into full packets
  SingleRays,  // rtcIntersect1 per ray
};

class EmbreeRayBackend final : public RayBackend {
 public:
  // pool: where large batches of rays and the BVH builds of meshes and the static scene
  // run (a context's pool; the top-level build of dynamic instances runs on the
  // committing thread alone). Fails with BackendUnavailable when Embree cannot create a
  // device (e.g. an unsupported CPU).
  static Result<std::unique_ptr<EmbreeRayBackend>> create(WorkerPoolPtr pool);
  // The process-wide pool of that many threads (sharedTbbWorkerPool; 0 = every core).
  static Result<std::unique_ptr<EmbreeRayBackend>> create(int threads);
  ~EmbreeRayBackend() override;

  EmbreeRayBackend(const EmbreeRayBackend&) = delete;
  EmbreeRayBackend& operator=(const EmbreeRayBackend&) = delete;

  const char* name() const override { return "embree_cpu"; }

  Status addMesh(MeshId id, MeshDataPtr mesh) override;
  void removeMesh(MeshId id) override;
  Status addInstance(InstanceId id, MeshId mesh, const Mat4& transform, uint32_t flags) override;
  void setTransform(InstanceId id, const Mat4& transform) override;
  void removeInstance(InstanceId id) override;
  Result<RaySnapshotPtr> commit() override;

  // Applies to snapshots committed from now on; older ones keep their mode.
  void setTraceMode(EmbreeTraceMode mode);
  EmbreeTraceMode traceMode() const;

  // The pool's concurrency.
  int threadCount() const;

  // How often the baked static scene has been built: moving dynamic instances must not
  // change it. For tests and benchmarks.
  uint64_t staticSceneBuildCount() const;

  // How many triangles of the last static scene built are tie-free
  // (sdk/ray/TieFreeTriangles.h): traced without the tie rule's filter. For tests and
  // benchmarks.
  size_t staticTieFreeTriangleCount() const;

  // Makes Embree allocations fail with RTC_ERROR_OUT_OF_MEMORY once the device holds more
  // than limitBytes (0 = no limit), so tests can exercise the out-of-memory path.
  void setMemoryLimitForTesting(size_t limitBytes);

 private:
  struct Impl;
  explicit EmbreeRayBackend(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The factory capi/ uses. threads: 0 = every core. Returns null when Embree cannot create
// a device; EmbreeRayBackend::create says why.
std::unique_ptr<RayBackend> createEmbreeRayBackend(int threads);

}  // namespace cinetrack
