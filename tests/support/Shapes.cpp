// SPDX-License-Identifier: MIT
#include "tests/support/Shapes.h"

#include <cmath>
#include <map>
#include <utility>

namespace cinetrack::test {
namespace {

void addVertex(MeshData& mesh, const Vec3& p) {
  mesh.positions.push_back(static_cast<float>(p.x()));
  mesh.positions.push_back(static_cast<float>(p.y()));
  mesh.positions.push_back(static_cast<float>(p.z()));
}

void addTriangle(MeshData& mesh, uint32_t a, uint32_t b, uint32_t c) {
  mesh.indices.push_back(a);
  mesh.indices.push_back(b);
  mesh.indices.push_back(c);
}

Vec3 vertexOf(const MeshData& mesh, uint32_t i) {
  return {mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]};
}

}  // namespace

MeshData makeBox(const Vec3& h) {
  MeshData mesh;
  // Vertex i has x = bit 0, y = bit 1, z = bit 2 (0 = negative side).
  for (int i = 0; i < 8; ++i)
    addVertex(mesh,
              Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
  // Each face as a quad a, b, c, d counter-clockwise seen from outside.
  const uint32_t faces[6][4] = {
      {1, 3, 7, 5},  // +x
      {0, 4, 6, 2},  // -x
      {2, 6, 7, 3},  // +y
      {0, 1, 5, 4},  // -y
      {4, 5, 7, 6},  // +z
      {0, 2, 3, 1},  // -z
  };
  for (const auto& f : faces) {
    addTriangle(mesh, f[0], f[1], f[2]);
    addTriangle(mesh, f[0], f[2], f[3]);
  }
  return mesh;
}

MeshData makeUvSphere(double radius, int slices, int stacks) {
  MeshData mesh;
  addVertex(mesh, Vec3(0, radius, 0));  // north pole: 0
  for (int s = 1; s < stacks; ++s) {
    const double polar = M_PI * s / stacks;
    for (int k = 0; k < slices; ++k) {
      const double azimuth = 2.0 * M_PI * k / slices;
      addVertex(mesh, radius * Vec3(std::sin(polar) * std::cos(azimuth), std::cos(polar),
                                    -std::sin(polar) * std::sin(azimuth)));
    }
  }
  const auto south = static_cast<uint32_t>(mesh.vertexCount());
  addVertex(mesh, Vec3(0, -radius, 0));
  auto ring = [&](int s, int k) {
    return static_cast<uint32_t>(1 + (s - 1) * slices + (k % slices));
  };
  // Azimuth runs counter-clockwise seen from +Y (x towards -z), so with "down" pointing
  // towards the south pole the order (top, bottom, next) is counter-clockwise outside.
  for (int k = 0; k < slices; ++k) addTriangle(mesh, 0, ring(1, k), ring(1, k + 1));
  for (int s = 1; s < stacks - 1; ++s)
    for (int k = 0; k < slices; ++k) {
      addTriangle(mesh, ring(s, k), ring(s + 1, k), ring(s + 1, k + 1));
      addTriangle(mesh, ring(s, k), ring(s + 1, k + 1), ring(s, k + 1));
    }
  for (int k = 0; k < slices; ++k)
    addTriangle(mesh, ring(stacks - 1, k), south, ring(stacks - 1, k + 1));
  return mesh;
}

MeshData makeTorus(double majorRadius, double minorRadius, int majorSegments, int minorSegments) {
  MeshData mesh;
  for (int i = 0; i < majorSegments; ++i) {
    const double u = 2.0 * M_PI * i / majorSegments;
    const Vec3 radial(std::cos(u), 0.0, -std::sin(u));
    for (int j = 0; j < minorSegments; ++j) {
      const double v = 2.0 * M_PI * j / minorSegments;
      addVertex(mesh, (majorRadius + minorRadius * std::cos(v)) * radial +
                          Vec3(0.0, minorRadius * std::sin(v), 0.0));
    }
  }
  auto at = [&](int i, int j) {
    return static_cast<uint32_t>((i % majorSegments) * minorSegments + (j % minorSegments));
  };
  for (int i = 0; i < majorSegments; ++i)
    for (int j = 0; j < minorSegments; ++j) {
      addTriangle(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1));
      addTriangle(mesh, at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return mesh;
}

bool isClosedAndConsistentlyWound(const MeshData& mesh) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < mesh.triangleCount(); ++t)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = mesh.indices[3 * t + e], b = mesh.indices[3 * t + (e + 1) % 3];
      if (++directed[{a, b}] > 1) return false;
    }
  for (const auto& [edge, count] : directed)
    if (directed.find({edge.second, edge.first}) == directed.end()) return false;
  return true;
}

double signedVolume(const MeshData& mesh) {
  double volume = 0.0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    const Vec3 a = vertexOf(mesh, mesh.indices[3 * t]);
    const Vec3 b = vertexOf(mesh, mesh.indices[3 * t + 1]);
    const Vec3 c = vertexOf(mesh, mesh.indices[3 * t + 2]);
    volume += a.dot(b.cross(c)) / 6.0;
  }
  return volume;
}

}  // namespace cinetrack::test
