// SPDX-License-Identifier: MIT
#include "tests/support/LockstepScenes.h"

#include <gtest/gtest.h>

namespace cinetrack::test {

LockstepScenes::LockstepScenes(std::vector<std::unique_ptr<RayBackend>> backends) {
  for (auto& backend : backends) {
    backends_.push_back(backend.get());
    scenes_.push_back(std::make_unique<Scene>(std::move(backend)));
  }
}

MeshId LockstepScenes::addMesh(const Shape& shape) {
  const MeshData& m = *shape.mesh;
  MeshId first = kInvalidId;
  for (size_t i = 0; i < scenes_.size(); ++i) {
    auto id = scenes_[i]->addMesh(m.positions.data(), m.vertexCount(), m.indices.data(),
                                  m.triangleCount());
    EXPECT_TRUE(id.isOk()) << "scene " << i << ": " << id.status().message();
    if (!id) continue;
    if (i == 0) first = id.value();
    EXPECT_EQ(id.value(), first) << "scene " << i << " numbers meshes differently";
  }
  shapeOfMesh_[first] = &shape;
  return first;
}

InstanceId LockstepScenes::addInstance(MeshId mesh, const Mat4& transform, uint32_t flags) {
  InstanceId first = kInvalidId;
  for (size_t i = 0; i < scenes_.size(); ++i) {
    auto id = scenes_[i]->addInstance(mesh, transform, flags);
    EXPECT_TRUE(id.isOk()) << "scene " << i << ": " << id.status().message();
    if (!id) continue;
    if (i == 0) first = id.value();
    EXPECT_EQ(id.value(), first) << "scene " << i << " numbers instances differently";
  }
  instances_[first] = {mesh, transform, flags};
  return first;
}

void LockstepScenes::setTransform(InstanceId id, const Mat4& transform) {
  for (size_t i = 0; i < scenes_.size(); ++i) {
    const Status s = scenes_[i]->setTransform(id, transform);
    EXPECT_TRUE(s.isOk()) << "scene " << i << ": " << s.message();
  }
  instances_[id].transform = transform;
}

void LockstepScenes::removeInstance(InstanceId id) {
  for (size_t i = 0; i < scenes_.size(); ++i) {
    const Status s = scenes_[i]->removeInstance(id);
    EXPECT_TRUE(s.isOk()) << "scene " << i << ": " << s.message();
  }
  instances_.erase(id);
}

void LockstepScenes::removeMesh(MeshId id) {
  for (size_t i = 0; i < scenes_.size(); ++i) {
    const Status s = scenes_[i]->removeMesh(id);
    EXPECT_TRUE(s.isOk()) << "scene " << i << ": " << s.message();
  }
  shapeOfMesh_.erase(id);
}

void LockstepScenes::commit() {
  for (size_t i = 0; i < scenes_.size(); ++i) {
    const Status s = scenes_[i]->commit();
    ASSERT_TRUE(s.isOk()) << "scene " << i << ": " << s.message();
  }
}

std::vector<PlacedShape> LockstepScenes::occluders() const {
  std::vector<PlacedShape> out;
  for (const auto& [id, record] : instances_)
    if (!(record.flags & kInstanceNotOccluder))
      out.push_back({shapeOfMesh_.at(record.mesh), record.transform});
  return out;
}

std::vector<InstanceId> LockstepScenes::instanceIds(uint32_t mustHave, uint32_t mustLack) const {
  std::vector<InstanceId> out;
  for (const auto& [id, record] : instances_)
    if ((record.flags & mustHave) == mustHave && (record.flags & mustLack) == 0) out.push_back(id);
  return out;
}

std::vector<InstanceId> LockstepScenes::instancesOf(MeshId mesh) const {
  std::vector<InstanceId> out;
  for (const auto& [id, record] : instances_)
    if (record.mesh == mesh) out.push_back(id);
  return out;
}

const char* rayClassName(RayClass c) {
  switch (c) {
    case RayClass::Visible:
      return "visible";
    case RayClass::Occluded:
      return "occluded";
    case RayClass::Collided:
      return "collided";
  }
  return "?";
}

}  // namespace cinetrack::test
