/* SPDX-License-Identifier: MIT */
#pragma once
// Seeded scene and ray generators shared by the parity tests and the benchmarks. All
// randomness comes from Pcg32, so a seed gives the same scene on every platform.

#include <cstdint>
#include <vector>

#include "sdk/math/Types.h"
#include "sdk/ray/RayTypes.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracks/Pcg32.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {

Vec3 uniformInBox(Pcg32& rng, const Vec3& lo, const Vec3& hi);
Quat randomRotation(Pcg32& rng);

// position * R1 * diag(s) * R2: rotation, non-uniform scale (so also shear) and, with
// probability mirrorChance per axis, a mirror along that axis.
Mat4 randomAffine(Pcg32& rng, const Vec3& position, double minScale, double maxScale,
                  double mirrorChance);

// A closed shape with what is needed to draw points strictly inside it.
struct Shape {
  enum class Kind { Box, Sphere, Torus };
  Kind kind;
  MeshDataPtr mesh;
  Vec3 halfExtents = Vec3::Zero();  // Box
  double radius = 0;                // Sphere: radius; Torus: major radius
  double tubeRadius = 0;            // Torus

  static Shape box(const Vec3& halfExtents);
  static Shape sphere(double radius, int slices, int stacks);
  static Shape torus(double majorRadius, double minorRadius, int majorSegments, int minorSegments);

  // Object space, well inside the tessellated surface (not merely the smooth one).
  Vec3 randomInteriorPoint(Pcg32& rng) const;
};

// Rays in a cluttered volume: insideShare of origins drawn inside one of the given
// instances (so the first hit is a back face), the rest and every target uniform in the
// bounds.
struct PlacedShape {
  const Shape* shape;
  Mat4 transform;
};
std::vector<RayQuery> randomRays(Pcg32& rng, size_t count, const Vec3& lo, const Vec3& hi,
                                 const std::vector<PlacedShape>& shapes, double insideShare);

// What the ray parity tests place: an affine transform (scale 0.5..1.8, mirror chance
// 0.35 per axis) at a position uniform in the inner 80 % of [lo, hi].
Mat4 randomPlacement(Pcg32& rng, const Vec3& lo, const Vec3& hi);
// Dynamic with probability 1/2; independently, not occluding with probability 1/10.
uint32_t randomInstanceFlags(Pcg32& rng);

// count rays from origins uniform in [lo, hi] aimed past the midpoint of a random edge
// (or at a vertex, when both ends drawn are the same) of a random placement of mesh, so
// that each crosses an edge rather than ends on it: where watertightness and
// tie-breaking differ between implementations.
std::vector<RayQuery> raysAcrossEdges(Pcg32& rng, const MeshData& mesh,
                                      const std::vector<Mat4>& placements, size_t count,
                                      const Vec3& lo, const Vec3& hi);

// A maze of wall boxes on a floor, all static: cells x cells cells of cellSize metres,
// each interior wall present with probability 1/2, a closed outer wall. Returns the
// number of boxes added (each 12 triangles).
size_t addBoxMaze(Scene& scene, int cells, double cellSize, uint64_t seed);

}  // namespace cinetrack::test
