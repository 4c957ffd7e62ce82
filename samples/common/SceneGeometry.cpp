// SPDX-License-Identifier: MIT
#include "samples/common/SceneGeometry.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

namespace ctsamples {

Eigen::Matrix3d rotationFromDegrees(const Vec3& rotationDeg) {
  const Vec3 r = rotationDeg * (3.14159265358979323846 / 180.0);
  return (Eigen::AngleAxisd(r.y(), Vec3::UnitY()) * Eigen::AngleAxisd(r.x(), Vec3::UnitX()) *
          Eigen::AngleAxisd(r.z(), Vec3::UnitZ()))
      .toRotationMatrix();
}

Eigen::Matrix4d objectTransform(const Vec3& position, const Vec3& rotationDeg, const Vec3& size) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = rotationFromDegrees(rotationDeg) * size.asDiagonal();
  m.topRightCorner<3, 1>() = position;
  return m;
}

void SceneGeometry::setTransform(size_t instance, const Eigen::Matrix4d& transform) {
  instances[instance].transform = transform;
  instances[instance].inverse = transform.inverse();
}

Aabb SceneGeometry::worldBounds(size_t instance) const {
  const GeometryInstance& inst = instances[instance];
  const Aabb& local = meshes[inst.mesh].localBounds;
  Aabb world;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p((corner & 1) ? local.max.x() : local.min.x(),
                 (corner & 2) ? local.max.y() : local.min.y(),
                 (corner & 4) ? local.max.z() : local.min.z());
    world.extend(inst.transform.topLeftCorner<3, 3>() * p + inst.transform.topRightCorner<3, 1>());
  }
  return world;
}

std::vector<std::array<Eigen::Vector3d, 3>> SceneGeometry::worldTriangles(size_t instance) const {
  const GeometryInstance& inst = instances[instance];
  const MeshData& mesh = meshes[inst.mesh].data;
  const Eigen::Matrix3d linear = inst.transform.topLeftCorner<3, 3>();
  const Vec3 offset = inst.transform.topRightCorner<3, 1>();
  const bool mirrored = linear.determinant() < 0;
  std::vector<std::array<Eigen::Vector3d, 3>> triangles;
  triangles.reserve(mesh.triangleCount());
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    std::array<Eigen::Vector3d, 3> tri;
    for (int k = 0; k < 3; ++k) tri[k] = linear * mesh.vertices[mesh.indices[t + k]] + offset;
    if (mirrored) std::swap(tri[1], tri[2]);
    triangles.push_back(tri);
  }
  return triangles;
}

size_t SceneGeometry::triangleCount() const {
  size_t count = 0;
  for (const GeometryInstance& inst : instances) count += meshes[inst.mesh].data.triangleCount();
  return count;
}

}  // namespace ctsamples
