// SPDX-License-Identifier: MIT
#include "samples/common/MeshData.h"

#include <Eigen/Geometry>
#include <cstdio>
#include <map>
#include <tuple>
#include <utility>

namespace ctsamples {

Aabb MeshData::bounds() const {
  Aabb box;
  for (const Eigen::Vector3d& v : vertices) box.extend(v);
  return box;
}

double MeshData::signedVolume6() const {
  double sum = 0;
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const Eigen::Vector3d& a = vertices[indices[t]];
    const Eigen::Vector3d& b = vertices[indices[t + 1]];
    const Eigen::Vector3d& c = vertices[indices[t + 2]];
    sum += a.dot(b.cross(c));
  }
  return sum;
}

Status checkClosedAndOutward(const MeshData& mesh) {
  if (mesh.indices.empty() || mesh.indices.size() % 3 != 0)
    return Status::failure("mesh has no triangles");
  for (uint32_t index : mesh.indices)
    if (index >= mesh.vertices.size())
      return Status::failure("a triangle names a vertex past the end");

  // Weld by exact position, so that a file repeating a corner per face still reads closed.
  std::map<std::tuple<double, double, double>, uint32_t> firstAt;
  std::vector<uint32_t> welded(mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector3d& v = mesh.vertices[i];
    welded[i] = firstAt.emplace(std::make_tuple(v.x(), v.y(), v.z()), static_cast<uint32_t>(i))
                    .first->second;
  }

  std::map<std::pair<uint32_t, uint32_t>, int> directedEdges;
  for (size_t t = 0; t < mesh.indices.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = welded[mesh.indices[t + k]];
      const uint32_t b = welded[mesh.indices[t + (k + 1) % 3]];
      if (a == b) continue;  // a degenerate triangle adds no boundary
      ++directedEdges[{a, b}];
    }
  }
  for (const auto& [edge, count] : directedEdges) {
    const auto reverse = directedEdges.find({edge.second, edge.first});
    const int reverseCount = reverse == directedEdges.end() ? 0 : reverse->second;
    if (count != 1 || reverseCount != 1) {
      const Eigen::Vector3d& a = mesh.vertices[edge.first];
      const Eigen::Vector3d& b = mesh.vertices[edge.second];
      char where[160];
      std::snprintf(where, sizeof where, "(%g, %g, %g)-(%g, %g, %g)", a.x(), a.y(), a.z(), b.x(),
                    b.y(), b.z());
      if (reverseCount == 0)
        return Status::failure(std::string("mesh is not closed: the edge ") + where +
                               " borders a hole");
      return Status::failure(std::string("mesh is not closed and consistently wound: the edge ") +
                             where + " is run " + std::to_string(count) + " time(s) one way and " +
                             std::to_string(reverseCount) + " the other");
    }
  }
  if (mesh.signedVolume6() <= 0)
    return Status::failure(
        "mesh is wound inward (clockwise seen from outside): reverse its triangles");
  return Status();
}

}  // namespace ctsamples
