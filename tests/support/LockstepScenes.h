/* SPDX-License-Identifier: MIT */
#pragma once
// N Scenes, each over a ray backend of its own, that receive the same edits: what the
// parity tests compare backends with. It also keeps what was placed (the shape of each
// mesh, every instance's mesh, transform and flags), so a test can draw ray origins
// inside occluders and pick instances to move or remove.
//
//   LockstepScenes scenes(backends);          // e.g. Embree and the brute-force reference
//   MeshId box = scenes.addMesh(Shape::box(Vec3(0.5, 0.5, 0.5)));
//   scenes.addInstance(box, transform, kInstanceDynamic);
//   scenes.commit();                          // then compare scenes.rays(0), scenes.rays(1)
//
// MirroredRayBackend is the other way to feed two backends: one Scene, the edits split
// below it, for tests that need a single snapshot carrying both.

#include <map>
#include <memory>
#include <vector>

#include "sdk/ray/RayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/RandomScenes.h"

namespace cinetrack::test {

class LockstepScenes {
 public:
  // One scene per backend, in this order; none may be null.
  explicit LockstepScenes(std::vector<std::unique_ptr<RayBackend>> backends);

  size_t size() const { return scenes_.size(); }
  Scene& scene(size_t i) { return *scenes_.at(i); }
  RayBackend& backend(size_t i) { return *backends_.at(i); }
  template <typename Backend>
  Backend& backendAs(size_t i) {
    return dynamic_cast<Backend&>(backend(i));
  }
  // Scene i's committed rays; null before the first commit.
  RaySnapshotPtr rays(size_t i) const { return scenes_.at(i)->snapshot()->rays; }
  // The backend's own snapshot behind the scene's ray guard, as its concrete type.
  template <typename Snapshot>
  std::shared_ptr<const Snapshot> raysAs(size_t i) const {
    const RaySnapshotPtr published = rays(i);
    if (!published) return nullptr;
    return std::dynamic_pointer_cast<const Snapshot>(published->traced().shared_from_this());
  }

  // Each edit goes to every scene. A scene refusing it, or scenes answering different
  // ids, fails the test (non-fatally); the id is the first scene's.
  MeshId addMesh(const Shape& shape);
  InstanceId addInstance(MeshId mesh, const Mat4& transform, uint32_t flags);
  void setTransform(InstanceId id, const Mat4& transform);
  void removeInstance(InstanceId id);
  void removeMesh(MeshId id);
  // A failed commit is a fatal failure of this call: check HasFatalFailure() after it.
  void commit();

  // The occluding instances (kInstanceNotOccluder ones left out), with their shapes.
  std::vector<PlacedShape> occluders() const;
  // Instances whose flags have every bit of mustHave and none of mustLack, by id.
  std::vector<InstanceId> instanceIds(uint32_t mustHave, uint32_t mustLack) const;
  std::vector<InstanceId> instancesOf(MeshId mesh) const;

 private:
  std::vector<RayBackend*> backends_;  // owned by the scenes
  std::vector<std::unique_ptr<Scene>> scenes_;
  std::map<MeshId, const Shape*> shapeOfMesh_;
  std::map<InstanceId, InstanceRecord> instances_;
};

// "visible", "occluded", "collided": for the parity tests' failure messages.
const char* rayClassName(RayClass c);

}  // namespace cinetrack::test
