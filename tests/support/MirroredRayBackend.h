/* SPDX-License-Identifier: MIT */
#pragma once
// One scene in two ray backends at once, for tests that run a tracker on one backend
// and replay its plans through an evaluator that needs the other (the Vulkan evaluator
// traces only Vulkan snapshots). Every edit goes to both; rays are classified by the
// primary, and each snapshot also carries the secondary's snapshot of the same commit.
//
//   auto mirrored = std::make_unique<MirroredRayBackend>(embree, vulkan);
//   Scene scene(std::move(mirrored));  ... commit, run, record ...
//   replay(plans, gpuEvaluator, MirroredRaySnapshot::selectSecondary);

#include <memory>

#include "sdk/ray/RayBackend.h"

namespace cinetrack::test {

class MirroredRaySnapshot final : public RaySnapshot {
 public:
  MirroredRaySnapshot(RaySnapshotPtr primary, RaySnapshotPtr secondary)
      : primary_(std::move(primary)), secondary_(std::move(secondary)) {}

  // By the primary alone.
  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override {
    primary_->classify(rays, count, epsilon, classes);
  }
  Status classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                         RayClass* classes) const override {
    return primary_->classifyChecked(rays, count, epsilon, classes);
  }

  const RaySnapshot& primary() const { return *primary_; }
  const RaySnapshot& secondary() const { return *secondary_; }

  // The secondary of a MirroredRaySnapshot; throws std::invalid_argument for any other
  // snapshot (a SnapshotSelector for replay()).
  static const RaySnapshot& selectSecondary(const RaySnapshot& snapshot);

 private:
  RaySnapshotPtr primary_;
  RaySnapshotPtr secondary_;
};

class MirroredRayBackend final : public RayBackend {
 public:
  MirroredRayBackend(std::unique_ptr<RayBackend> primary, std::unique_ptr<RayBackend> secondary);

  const char* name() const override { return "mirrored"; }

  // An edit one backend refuses is undone in the other, so the two never differ.
  Status addMesh(MeshId id, MeshDataPtr mesh) override;
  void removeMesh(MeshId id) override;
  Status addInstance(InstanceId id, MeshId mesh, const Mat4& transform, uint32_t flags) override;
  void setTransform(InstanceId id, const Mat4& transform) override;
  void removeInstance(InstanceId id) override;
  Result<RaySnapshotPtr> commit() override;

  RayBackend& primary() { return *primary_; }
  RayBackend& secondary() { return *secondary_; }

 private:
  std::unique_ptr<RayBackend> primary_;
  std::unique_ptr<RayBackend> secondary_;
};

}  // namespace cinetrack::test
