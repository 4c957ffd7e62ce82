#pragma once
// The scene as the core sees it: meshes, instances of them with transforms, and the
// committed snapshot that plans trace. Scene validates every edit once, for every
// backend, and leaves itself unchanged when an edit is refused.

#include <cstdint>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

// Documented maxima: the C ABI cannot know a buffer's length, so counts above these are
// taken for mistakes.
constexpr uint64_t kMaxMeshVertices = 1u << 26;
constexpr uint64_t kMaxMeshTriangles = 1u << 26;
constexpr uint64_t kMaxRaysPerCall = 1u << 26;

struct InstanceRecord {
  MeshId mesh = kInvalidId;
  Mat4 transform = Mat4::Identity();
  uint32_t flags = 0;
};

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
  Status removeInstance(InstanceId instance);

  // Publishes every edit since the last commit. The new snapshot replaces the current
  // one; snapshots already handed out stay valid. Without edits since the last commit
  // (a transform set to the one the instance has is none), the current snapshot stays,
  // version and all.
  Status commit();

  // The last committed snapshot (an empty scene before the first commit). Safe to call
  // from any thread, also while the owning thread edits and commits.
  SceneSnapshotPtr snapshot() const;

  size_t meshCount() const { return meshes_.size(); }
  size_t instanceCount() const { return instances_.size(); }
  bool hasUncommittedEdits() const { return dirty_; }

 private:
  Status checkTransform(const Mat4& transform) const;

  std::unique_ptr<RayBackend> backend_;
  std::unordered_map<MeshId, MeshDataPtr> meshes_;
  std::unordered_map<MeshId, uint32_t> meshUseCount_;
  std::unordered_map<InstanceId, InstanceRecord> instances_;
  MeshId nextMeshId_ = 1;
  InstanceId nextInstanceId_ = 1;
  bool dirty_ = false;
  uint64_t version_ = 0;

  mutable std::mutex snapshotMutex_;
  SceneSnapshotPtr snapshot_;
};

}  // namespace cinetrack
