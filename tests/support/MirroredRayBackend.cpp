// SPDX-License-Identifier: MIT
#include "tests/support/MirroredRayBackend.h"

#include <stdexcept>

namespace cinetrack::test {

const RaySnapshot& MirroredRaySnapshot::selectSecondary(const RaySnapshot& snapshot) {
  const auto* mirrored = dynamic_cast<const MirroredRaySnapshot*>(&snapshot.traced());
  if (!mirrored)
    throw std::invalid_argument("selectSecondary: the snapshot is not a MirroredRaySnapshot");
  return mirrored->secondary();
}

MirroredRayBackend::MirroredRayBackend(std::unique_ptr<RayBackend> primary,
                                       std::unique_ptr<RayBackend> secondary)
    : primary_(std::move(primary)), secondary_(std::move(secondary)) {
  if (!primary_ || !secondary_) throw std::invalid_argument("MirroredRayBackend: null backend");
}

Status MirroredRayBackend::addMesh(MeshId id, MeshDataPtr mesh) {
  if (Status s = primary_->addMesh(id, mesh); !s) return s;
  if (Status s = secondary_->addMesh(id, std::move(mesh)); !s) {
    primary_->removeMesh(id);
    return s;
  }
  return Status::ok();
}

void MirroredRayBackend::removeMesh(MeshId id) {
  primary_->removeMesh(id);
  secondary_->removeMesh(id);
}

Status MirroredRayBackend::addInstance(InstanceId id, MeshId mesh, const Mat4& transform,
                                       uint32_t flags) {
  if (Status s = primary_->addInstance(id, mesh, transform, flags); !s) return s;
  if (Status s = secondary_->addInstance(id, mesh, transform, flags); !s) {
    primary_->removeInstance(id);
    return s;
  }
  return Status::ok();
}

void MirroredRayBackend::setTransform(InstanceId id, const Mat4& transform) {
  primary_->setTransform(id, transform);
  secondary_->setTransform(id, transform);
}

void MirroredRayBackend::removeInstance(InstanceId id) {
  primary_->removeInstance(id);
  secondary_->removeInstance(id);
}

Result<RaySnapshotPtr> MirroredRayBackend::commit() {
  Result<RaySnapshotPtr> primary = primary_->commit();
  if (!primary) return primary.status();
  Result<RaySnapshotPtr> secondary = secondary_->commit();
  if (!secondary) return secondary.status();
  return RaySnapshotPtr(std::make_shared<MirroredRaySnapshot>(std::move(primary).value(),
                                                              std::move(secondary).value()));
}

}  // namespace cinetrack::test
