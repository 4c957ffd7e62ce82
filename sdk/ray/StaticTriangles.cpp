// SPDX-License-Identifier: MIT
#include "sdk/ray/StaticTriangles.h"

#include <limits>
#include <utility>

namespace cinetrack {
namespace {

void appendWorldVertices(const StaticInstance& instance, std::vector<double>& out) {
  const MeshData& mesh = *instance.mesh;
  for (size_t k = 0; k < mesh.vertexCount(); ++k) {
    const Vec3 p(mesh.positions[3 * k], mesh.positions[3 * k + 1], mesh.positions[3 * k + 2]);
    const Vec3 world = transformPoint(instance.transform, p);
    out.insert(out.end(), {world.x(), world.y(), world.z()});
  }
}

void appendIndices(const StaticInstance& instance, uint32_t base, std::vector<uint32_t>& out) {
  const MeshData& mesh = *instance.mesh;
  // A mirror turns counter-clockwise into clockwise; swapping two indices restores the
  // winding, so the baked normal keeps pointing physically outward.
  const bool mirrored = instance.transform.topLeftCorner<3, 3>().determinant() < 0.0;
  for (size_t t = 0; t < mesh.triangleCount(); ++t) {
    const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1],
                   c = mesh.indices[3 * t + 2];
    out.insert(out.end(), {base + a, base + (mirrored ? c : b), base + (mirrored ? b : c)});
  }
}

}  // namespace

std::array<float, 3> cornerHeights(const double* positions, uint32_t a, uint32_t b, uint32_t c) {
  const uint32_t corner[3] = {a, b, c};
  Vec3 p[3];
  for (int k = 0; k < 3; ++k)
    p[k] = Vec3(positions[3 * size_t{corner[k]}], positions[3 * size_t{corner[k]} + 1],
                positions[3 * size_t{corner[k]} + 2]);
  const double twiceArea = (p[1] - p[0]).cross(p[2] - p[0]).norm();
  std::array<float, 3> heights{};
  for (int k = 0; k < 3; ++k)
    heights[k] = static_cast<float>(twiceArea / (p[(k + 1) % 3] - p[(k + 2) % 3]).norm());
  return heights;
}

Status bakeStaticTriangles(const std::vector<StaticInstance>& instances, WorkerPool* pool,
                           StaticTriangles& out) {
  size_t vertexCount = 0;
  size_t triangleCount = 0;
  for (const StaticInstance& instance : instances) {
    vertexCount += instance.mesh->vertexCount();
    triangleCount += instance.mesh->triangleCount();
  }
  if (vertexCount > std::numeric_limits<uint32_t>::max())
    return {StatusCode::OutOfMemory,
            "static scene: more than 2^32 vertices in static instances; mark some dynamic"};
  StaticTriangles baked;
  baked.vertices.reserve(3 * vertexCount);
  baked.indices.reserve(3 * triangleCount);
  for (const StaticInstance& instance : instances) {
    baked.instanceFirstVertex.push_back(static_cast<uint32_t>(baked.vertexCount()));
    baked.instanceFirstTriangle.push_back(static_cast<uint32_t>(baked.triangleCount()));
    appendIndices(instance, static_cast<uint32_t>(baked.vertexCount()), baked.indices);
    appendWorldVertices(instance, baked.vertices);
  }
  baked.tieFree = markTieFreeTriangles(baked.vertices.data(), vertexCount, baked.indices.data(),
                                       triangleCount, pool);
  out = std::move(baked);
  return Status::ok();
}

std::vector<uint32_t> splitTriangles(const StaticTriangles& baked, bool tieFree,
                                     std::vector<float>* heights) {
  std::vector<uint32_t> out;
  for (size_t t = 0; t < baked.triangleCount(); ++t) {
    if ((baked.tieFree[t] != 0) != tieFree) continue;
    const uint32_t* corner = &baked.indices[3 * t];
    out.insert(out.end(), corner, corner + 3);
    if (!heights) continue;
    const std::array<float, 3> h =
        cornerHeights(baked.vertices.data(), corner[0], corner[1], corner[2]);
    heights->insert(heights->end(), h.begin(), h.end());
  }
  return out;
}

}  // namespace cinetrack
