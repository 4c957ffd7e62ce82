/* SPDX-License-Identifier: MIT */
#pragma once
// The interface every ray backend implements (Embree on the CPU, Vulkan ray tracing on
// the GPU, the brute-force reference in the tests). The core never knows which one runs.
//
// A backend mirrors the scene. Edits arrive already validated by Scene (ids exist,
// numbers are finite, indices in range), so a backend checks only what it alone can
// know, such as running out of device memory. Nothing an edit does is visible to rays
// until commit(), which returns an immutable snapshot: plans in flight keep tracing the
// snapshot they started with while the host edits and commits again.

#include <atomic>
#include <memory>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack {

// Every backend creates its snapshots through shared_ptr, so a consumer handed only a
// reference (a track evaluator, a recorder of plans) can still keep one alive.
class RaySnapshot : public std::enable_shared_from_this<RaySnapshot> {
 public:
  virtual ~RaySnapshot() = default;

  // Classifies count rays. Each ray is traced from origin towards target with
  // tnear = kSurfaceTieEpsilon and tfar = |target - origin| - epsilon, culling off; the
  // first hit decides: none is Visible, a front face (the ray runs against the face's
  // outward normal) is Occluded, a back face is Collided. Facing is physical: a mirrored
  // instance of a closed mesh still has its outside outside. Where a back face is hit
  // within kSurfaceTieEpsilon of a first front face, the back face wins: Collided
  // (sdk/ray/SurfaceTies.h, docs/ARCHITECTURE.md "When surfaces meet").
  //
  // Thread-safe: any number of threads may classify on one snapshot at once. A backend
  // may parallelise one call internally.
  virtual void classify(const RayQuery* rays, size_t count, float epsilon,
                        RayClass* classes) const = 0;

  // classify(), traced on the calling thread alone. For callers that already keep every
  // worker busy with calls of their own (the CPU evaluator casts one call per track): a
  // backend that splits each such call over its pool pays a hand-off per call, and its
  // pool's slots are held by the caller's own workers, so they wait for each other
  // (docs/BENCHMARKS.md compares the two). And for the tracker's queries on the host's
  // thread (an update's sight probe, view guard, cuts, resets): the pool's threads may be
  // busy with plans for tens of milliseconds, and a frame must not wait for them. A
  // backend whose calls run elsewhere anyway (a GPU) need not override it.
  virtual void classifyOnCallingThread(const RayQuery* rays, size_t count, float epsilon,
                                       RayClass* classes) const {
    classify(rays, count, epsilon, classes);
  }

  // classify(), and whether the backend could answer at all: callers that report errors
  // to someone (ct_scene_classify_rays) need to tell a conservative answer from a real
  // one. On failure (a lost device, no memory for the batch) every one of the count
  // classes is Occluded, the conservative answer classify() gives too: nothing is
  // claimed visible, nothing is left unwritten. A backend whose rays cannot fail keeps
  // this default, which always answers OK.
  virtual Status classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                                 RayClass* classes) const {
    classify(rays, count, epsilon, classes);
    return Status::ok();
  }

  // The backend's own snapshot behind any layer that wraps it (the ray guard,
  // GuardedRaySnapshot.h): what an evaluator that traces on the backend's structures
  // itself (the Vulkan evaluator) looks up.
  virtual const RaySnapshot& traced() const { return *this; }

  // A world Y (metres) that no surface of this snapshot rises above: where the inside
  // probe ends (sdk/ray/InsideProbe.h). Scene, which knows the instances' bounds, sets it
  // on the snapshot it publishes (the guard around the backend's) before handing it out,
  // and the value then never changes; a snapshot committed straight from a backend keeps
  // the world bound, which is above every surface too, at the price of longer probes.
  double surfaceTopY() const { return surfaceTopY_.load(std::memory_order_relaxed); }

 private:
  friend class Scene;
  // Atomic because a backend may hand Scene the snapshot it already published (a commit
  // without backend edits): Scene then stores the value it holds again.
  mutable std::atomic<double> surfaceTopY_{kMaxCoordinateMagnitude};
};
using RaySnapshotPtr = std::shared_ptr<const RaySnapshot>;

class RayBackend {
 public:
  virtual ~RayBackend() = default;

  virtual const char* name() const = 0;

  virtual Status addMesh(MeshId id, MeshDataPtr mesh) = 0;
  // Only called for meshes that no instance uses any more.
  virtual void removeMesh(MeshId id) = 0;
  virtual Status addInstance(InstanceId id, MeshId mesh, const Mat4& transform, uint32_t flags) = 0;
  virtual void setTransform(InstanceId id, const Mat4& transform) = 0;
  virtual void removeInstance(InstanceId id) = 0;

  // Makes every edit since the last commit visible in a new snapshot. The previous
  // snapshots stay valid for as long as someone holds them.
  virtual Result<RaySnapshotPtr> commit() = 0;
};

}  // namespace cinetrack
