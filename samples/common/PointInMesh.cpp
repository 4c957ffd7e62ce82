// SPDX-License-Identifier: MIT
#include "samples/common/PointInMesh.h"

#include <Eigen/Geometry>
#include <cmath>

namespace ctsamples {
namespace {

// Directions with no simple relation to the axes or each other, so the axis-aligned
// edges and faces the primitives are made of are not grazed by all three at once.
const Eigen::Vector3d kParityDirections[3] = {
    Eigen::Vector3d(0.5728, 0.6142, 0.5429).normalized(),
    Eigen::Vector3d(-0.7313, 0.2151, 0.6472).normalized(),
    Eigen::Vector3d(0.1942, -0.8816, -0.4302).normalized(),
};

// Möller-Trumbore; counts only crossings strictly ahead of the origin.
bool rayCrossesTriangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                        const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  const Eigen::Vector3d edge1 = b - a, edge2 = c - a;
  const Eigen::Vector3d p = direction.cross(edge2);
  const double determinant = edge1.dot(p);
  if (std::abs(determinant) < 1e-300) return false;  // parallel to the triangle's plane
  const double inverse = 1.0 / determinant;
  const Eigen::Vector3d s = origin - a;
  const double u = s.dot(p) * inverse;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(edge1);
  const double v = direction.dot(q) * inverse;
  if (v < 0 || u + v > 1) return false;
  return edge2.dot(q) * inverse > 0;
}

}  // namespace

bool isInsideClosedMesh(const MeshData& mesh, const Aabb& bounds,
                        const Eigen::Vector3d& localPoint) {
  if (!bounds.contains(localPoint)) return false;
  int insideVotes = 0;
  for (const Eigen::Vector3d& direction : kParityDirections) {
    int crossings = 0;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
      crossings += rayCrossesTriangle(localPoint, direction, mesh.vertices[mesh.indices[t]],
                                      mesh.vertices[mesh.indices[t + 1]],
                                      mesh.vertices[mesh.indices[t + 2]]);
    insideVotes += crossings % 2;
  }
  return insideVotes >= 2;
}

int findInstanceContaining(const SceneGeometry& geometry, const Eigen::Vector3d& point,
                           InstanceFilter filter) {
  for (size_t i = 0; i < geometry.instances.size(); ++i) {
    const GeometryInstance& inst = geometry.instances[i];
    if (filter == InstanceFilter::StaticOnly && inst.dynamic()) continue;
    const Eigen::Vector3d local =
        inst.inverse.topLeftCorner<3, 3>() * point + inst.inverse.topRightCorner<3, 1>();
    const GeometryMesh& mesh = geometry.meshes[inst.mesh];
    if (isInsideClosedMesh(mesh.data, mesh.localBounds, local)) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace ctsamples
