// SPDX-License-Identifier: MIT
#include "samples/common/PrimitiveMeshes.h"

#include <Eigen/Geometry>
#include <cmath>
#include <utility>

namespace ctsamples {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Every primitive is convex, so each triangle's outward side is the one away from an
// interior point: winding them from that rule, rather than by hand, cannot get one wrong.
void windOutward(MeshData& mesh) {
  Eigen::Vector3d interior = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& v : mesh.vertices) interior += v;
  interior /= static_cast<double>(mesh.vertices.size());
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    const Eigen::Vector3d& a = mesh.vertices[mesh.indices[t]];
    const Eigen::Vector3d& b = mesh.vertices[mesh.indices[t + 1]];
    const Eigen::Vector3d& c = mesh.vertices[mesh.indices[t + 2]];
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.dot((a + b + c) / 3.0 - interior) < 0)
      std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
  }
}

void addTriangle(MeshData& mesh, uint32_t a, uint32_t b, uint32_t c) {
  mesh.indices.insert(mesh.indices.end(), {a, b, c});
}

void addQuad(MeshData& mesh, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  addTriangle(mesh, a, b, c);
  addTriangle(mesh, a, c, d);
}

}  // namespace

MeshData makeUnitBox() {
  MeshData mesh;
  // Vertex i has x = +0.5 when bit 0 is set, y when bit 1, z when bit 2.
  for (int i = 0; i < 8; ++i)
    mesh.vertices.emplace_back((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
  addQuad(mesh, 0, 2, 6, 4);  // -x
  addQuad(mesh, 1, 3, 7, 5);  // +x
  addQuad(mesh, 0, 1, 5, 4);  // -y
  addQuad(mesh, 2, 3, 7, 6);  // +y
  addQuad(mesh, 0, 1, 3, 2);  // -z
  addQuad(mesh, 4, 5, 7, 6);  // +z
  windOutward(mesh);
  return mesh;
}

MeshData makeUnitSphere(int segments, int rings) {
  MeshData mesh;
  const uint32_t s = static_cast<uint32_t>(segments);
  mesh.vertices.emplace_back(0, 0.5, 0);  // north pole, index 0
  for (int ring = 1; ring < rings; ++ring) {
    const double polar = kPi * ring / rings;
    for (int k = 0; k < segments; ++k) {
      const double azimuth = 2 * kPi * k / segments;
      mesh.vertices.emplace_back(0.5 * std::sin(polar) * std::cos(azimuth), 0.5 * std::cos(polar),
                                 0.5 * std::sin(polar) * std::sin(azimuth));
    }
  }
  const uint32_t south = static_cast<uint32_t>(mesh.vertices.size());
  mesh.vertices.emplace_back(0, -0.5, 0);
  auto ringVertex = [&](int ring, uint32_t k) {
    return 1 + static_cast<uint32_t>(ring - 1) * s + k % s;
  };
  for (uint32_t k = 0; k < s; ++k) addTriangle(mesh, 0, ringVertex(1, k), ringVertex(1, k + 1));
  for (int ring = 1; ring + 1 < rings; ++ring)
    for (uint32_t k = 0; k < s; ++k)
      addQuad(mesh, ringVertex(ring, k), ringVertex(ring, k + 1), ringVertex(ring + 1, k + 1),
              ringVertex(ring + 1, k));
  for (uint32_t k = 0; k < s; ++k)
    addTriangle(mesh, south, ringVertex(rings - 1, k), ringVertex(rings - 1, k + 1));
  windOutward(mesh);
  return mesh;
}

MeshData makeUnitCylinder(int segments) {
  MeshData mesh;
  const uint32_t s = static_cast<uint32_t>(segments);
  for (int k = 0; k < segments; ++k) {
    const double azimuth = 2 * kPi * k / segments;
    mesh.vertices.emplace_back(0.5 * std::cos(azimuth), -0.5,
                               0.5 * std::sin(azimuth));  // 2k: bottom
    mesh.vertices.emplace_back(0.5 * std::cos(azimuth), 0.5, 0.5 * std::sin(azimuth));  // 2k+1: top
  }
  const uint32_t bottomCentre = 2 * s, topCentre = 2 * s + 1;
  mesh.vertices.emplace_back(0, -0.5, 0);
  mesh.vertices.emplace_back(0, 0.5, 0);
  for (uint32_t k = 0; k < s; ++k) {
    const uint32_t next = (k + 1) % s;
    addQuad(mesh, 2 * k, 2 * next, 2 * next + 1, 2 * k + 1);
    addTriangle(mesh, bottomCentre, 2 * k, 2 * next);
    addTriangle(mesh, topCentre, 2 * k + 1, 2 * next + 1);
  }
  windOutward(mesh);
  return mesh;
}

MeshData makeUnitRamp() {
  MeshData mesh;
  mesh.vertices = {{-0.5, -0.5, -0.5}, {0.5, -0.5, -0.5}, {0.5, -0.5, 0.5},
                   {-0.5, -0.5, 0.5},  {-0.5, 0.5, 0.5},  {0.5, 0.5, 0.5}};
  addQuad(mesh, 0, 1, 2, 3);   // bottom
  addQuad(mesh, 3, 2, 5, 4);   // back, vertical at z = +0.5
  addQuad(mesh, 0, 1, 5, 4);   // slope
  addTriangle(mesh, 0, 3, 4);  // side at x = -0.5
  addTriangle(mesh, 1, 2, 5);  // side at x = +0.5
  windOutward(mesh);
  return mesh;
}

}  // namespace ctsamples
