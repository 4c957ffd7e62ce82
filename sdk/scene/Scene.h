/* SPDX-License-Identifier: MIT */
#pragma once
// The scene as the core sees it: meshes, instances of them with transforms, and the
// committed snapshot that plans trace. Scene validates every edit once, for every
// backend, and leaves itself unchanged when an edit is refused.

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <utility>
#include <vector>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

// Documented maxima: the C ABI cannot know a buffer's length, so counts above these are
// taken for mistakes.
constexpr uint64_t kMaxMeshVertices = 1u << 26;
constexpr uint64_t kMaxMeshTriangles = 1u << 26;
constexpr uint64_t kMaxRaysPerCall = 1u << 26;

// Motion prediction of moving instances: for a committed scene whose dynamic instances
// have velocities, Scene::motionSlices gives the scene as it will be (each instance
// carried on at its linear and angular velocity) every kMotionSliceS seconds up to
// kMotionSlices of them, 1.5 s. Past that a guess of constant velocity is worse than
// none (a falling box has landed). Each slice is one more commit of the dynamic
// structure on the host thread, so slices are built when a plan asks, not per commit.
// A margin grows each moving instance in the slices: the straight-line guess misses a
// fall, a bounce or a tumble, and a box that passes this close to the line of sight or
// the camera may well cross it.
// kMotionSliceS and kMotionSlices: sdk/ray/RayTypes.h.
// Above this a velocity is taken for a mistake (metres or radians per second).
constexpr double kMaxInstanceSpeed = 1e4;

struct InstanceRecord {
  MeshId mesh = kInvalidId;
  Mat4 transform = Mat4::Identity();
  uint32_t flags = 0;
  Vec3 linearVelocity = Vec3::Zero();   // m/s, world
  Vec3 angularVelocity = Vec3::Zero();  // rad/s, world axis through the instance's origin

  bool moves() const { return !linearVelocity.isZero(0) || !angularVelocity.isZero(0); }
  // The transform carried on at constant velocity for seconds.
  Mat4 transformAfter(double seconds) const;
};

// The axis-aligned bounds of a mesh's vertices, in the mesh's own space.
struct MeshBounds {
  Vec3 lower;
  Vec3 upper;
};
MeshBounds meshBounds(const MeshData& mesh);

// What a committed scene holds: the backend's ray snapshot plus a copy of the instance
// table, for consumers such as the physics predictor that need the geometry itself.
struct SceneSnapshot {
  uint64_t version = 0;  // one more at every commit that published edits
  RaySnapshotPtr rays;
  std::unordered_map<MeshId, MeshDataPtr> meshes;
  std::unordered_map<InstanceId, InstanceRecord> instances;
};
using SceneSnapshotPtr = std::shared_ptr<const SceneSnapshot>;

class Scene {
 public:
  explicit Scene(std::unique_ptr<RayBackend> backend);

  const char* backendName() const { return backend_->name(); }

  // xyz: three floats per vertex; indices: three per triangle, counter-clockwise seen from
  // outside. Both are copied.
  Result<MeshId> addMesh(const float* positions, uint64_t vertexCount, const uint32_t* indices,
                         uint64_t triangleCount);
  Status removeMesh(MeshId mesh);
  Result<InstanceId> addInstance(MeshId mesh, const Mat4& transform, uint32_t flags);
  Status setTransform(InstanceId instance, const Mat4& transform);
  // The instance's velocity, kept until set again, for the motion slices of the commits
  // that follow. Only DYNAMIC instances move (InvalidState otherwise); numbers must be
  // finite and at most kMaxInstanceSpeed. Zero stops the prediction of this instance.
  Status setVelocity(InstanceId instance, const Vec3& linear, const Vec3& angular);
  Status removeInstance(InstanceId instance);

  // Publishes every edit since the last commit. The new snapshot replaces the current
  // one; snapshots already handed out stay valid. Its rays carry the top of their
  // surfaces (RaySnapshot::surfaceTopY: the highest Y of every occluding instance's mesh
  // bounds; -infinity without one), where inside probes end. Without edits since the last commit
  // (a transform set to the one the instance has is none), the current snapshot stays,
  // version and all.
  Status commit();

  // The last committed snapshot (an empty scene before the first commit). Safe to call
  // from any thread, also while the owning thread edits and commits.
  SceneSnapshotPtr snapshot() const;

  // The motion slices of the committed snapshot (see kMotionSliceS): element s - 1 is
  // the scene s * kMotionSliceS seconds after the commit, each moving instance grown by
  // marginM metres on every side of its mesh's bounds (the mesh scaled about their
  // centre; 0: as predicted). Built at the first call after each commit for each margin
  // (trackers sharing the scene may differ) and kept until the next commit. Empty when no instance
  // has a velocity, when snapshot is not the current one, or while edits are pending (the backend
  // holds them, and slices must show the committed scene). marginM must be finite and >= 0 (the
  // config checks it). Only on the thread that edits and commits (the one that updates the
  // trackers), like every edit. Each slice carries its own surface top, its moving
  // instances carried on and grown.
  Result<std::vector<RaySnapshotPtr>> motionSlices(const SceneSnapshot& snapshot,
                                                   double marginM) const;

  size_t meshCount() const { return meshes_.size(); }
  size_t instanceCount() const { return instances_.size(); }
  bool hasUncommittedEdits() const { return dirty_; }

 private:
  Status checkTransform(const Mat4& transform) const;
  // Commits the backend once per motion slice with the moving instances carried on and
  // grown by marginM, then puts them back. Empty when nothing moves.
  Result<std::vector<RaySnapshotPtr>> commitMotionSlices(double marginM) const;

  std::unique_ptr<RayBackend> backend_;
  std::unordered_map<MeshId, MeshDataPtr> meshes_;
  std::unordered_map<MeshId, MeshBounds> meshBounds_;  // kept from addMesh for the margin
  std::unordered_map<MeshId, uint32_t> meshUseCount_;
  std::unordered_map<InstanceId, InstanceRecord> instances_;
  MeshId nextMeshId_ = 1;
  InstanceId nextInstanceId_ = 1;
  bool dirty_ = false;
  uint64_t version_ = 0;

  // The current commit's slices, one entry per margin asked for since it (usually one).
  mutable std::vector<std::pair<double, std::vector<RaySnapshotPtr>>> slicesByMargin_;

  mutable std::mutex snapshotMutex_;
  SceneSnapshotPtr snapshot_;
};

}  // namespace cinetrack
