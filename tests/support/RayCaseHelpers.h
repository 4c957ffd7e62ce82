/* SPDX-License-Identifier: MIT */
#pragma once
// Small helpers of the hand-checked ray tests: transforms, one ray classified alone, and
// Scene edits that fail the test instead of returning a Status. Header-only.
#include <gtest/gtest.h>

#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/scene/Scene.h"

namespace cinetrack::test {

// The epsilon the planner casts with: tfar = distance - epsilon.
constexpr float kPlainCaseEpsilon = 1e-4f;

inline Mat4 translation(const Vec3& t) {
  Mat4 m = Mat4::Identity();
  m.topRightCorner<3, 1>() = t;
  return m;
}

inline Mat4 linearAt(const Mat3& linear, const Vec3& t) {
  Mat4 m = translation(t);
  m.topLeftCorner<3, 3>() = linear;
  return m;
}

inline RayQuery ray(const Vec3& from, const Vec3& to) {
  return {{float(from.x()), float(from.y()), float(from.z())},
          {float(to.x()), float(to.y()), float(to.z())}};
}

inline RayClass classifyOne(const RaySnapshot& snapshot, const Vec3& from, const Vec3& to) {
  const RayQuery q = ray(from, to);
  RayClass c = RayClass::Visible;
  snapshot.classify(&q, 1, kPlainCaseEpsilon, &c);
  return c;
}

// kInvalidId (and a failure) when the scene refuses.
inline MeshId addMesh(Scene& scene, const MeshData& mesh) {
  auto id = scene.addMesh(mesh.positions.data(), mesh.vertexCount(), mesh.indices.data(),
                          mesh.triangleCount());
  EXPECT_TRUE(id.isOk()) << id.status().message();
  return id.isOk() ? id.value() : kInvalidId;
}

inline InstanceId addInstance(Scene& scene, MeshId mesh, const Mat4& transform, uint32_t flags) {
  auto id = scene.addInstance(mesh, transform, flags);
  EXPECT_TRUE(id.isOk()) << id.status().message();
  return id.isOk() ? id.value() : kInvalidId;
}

inline void commit(Scene& scene) {
  const Status s = scene.commit();
  ASSERT_TRUE(s.isOk()) << s.message();
}

}  // namespace cinetrack::test
