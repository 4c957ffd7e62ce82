/* SPDX-License-Identifier: MIT */
#pragma once
// Triangle meshes as the samples keep them: double-precision vertices and
// counter-clockwise (seen from outside) index triples.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "samples/common/Result.h"

namespace ctsamples {

struct Aabb {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(-1e300);

  void extend(const Eigen::Vector3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool contains(const Eigen::Vector3d& p, double margin = 0) const {
    return (p.array() >= min.array() - margin).all() && (p.array() <= max.array() + margin).all();
  }
};

struct MeshData {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<uint32_t> indices;  // 3 per triangle

  size_t triangleCount() const { return indices.size() / 3; }
  Aabb bounds() const;
  // Six times the enclosed volume; positive for a closed mesh wound outward.
  double signedVolume6() const;
};

// A closed (watertight, every edge shared by exactly two triangles that run it in opposite
// directions) mesh wound counter-clockwise seen from outside, or a failure saying what is
// wrong. Vertices at the same position count as one, so unwelded files pass when their
// surface is closed. The ray backends read a camera inside a mesh from back faces: an open
// or inward mesh breaks that.
Status checkClosedAndOutward(const MeshData& mesh);

}  // namespace ctsamples
