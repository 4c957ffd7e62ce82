// SPDX-License-Identifier: MIT
#include "tests/support/RandomScenes.h"

#include <cmath>

namespace cinetrack::test {

Vec3 uniformInBox(Pcg32& rng, const Vec3& lo, const Vec3& hi) {
  return {rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z())};
}

Quat randomRotation(Pcg32& rng) {
  // Shoemake's uniform unit quaternion.
  const double u1 = rng.nextDouble(), u2 = rng.nextDouble(), u3 = rng.nextDouble();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(a * std::cos(2 * M_PI * u2), a * std::sin(2 * M_PI * u2), b * std::sin(2 * M_PI * u3),
              b * std::cos(2 * M_PI * u3))
      .normalized();
}

Mat4 randomAffine(Pcg32& rng, const Vec3& position, double minScale, double maxScale,
                  double mirrorChance) {
  Vec3 scale;
  for (int axis = 0; axis < 3; ++axis) {
    scale[axis] = rng.uniform(minScale, maxScale);
    if (rng.nextDouble() < mirrorChance) scale[axis] = -scale[axis];
  }
  const Mat3 first = randomRotation(rng).toRotationMatrix();
  const Mat3 second = randomRotation(rng).toRotationMatrix();
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = first * scale.asDiagonal() * second;
  m.topRightCorner<3, 1>() = position;
  return m;
}

Shape Shape::box(const Vec3& halfExtents) {
  Shape s{Kind::Box, share(makeBox(halfExtents))};
  s.halfExtents = halfExtents;
  return s;
}

Shape Shape::sphere(double radius, int slices, int stacks) {
  Shape s{Kind::Sphere, share(makeUvSphere(radius, slices, stacks))};
  s.radius = radius;
  return s;
}

Shape Shape::torus(double majorRadius, double minorRadius, int majorSegments, int minorSegments) {
  Shape s{Kind::Torus, share(makeTorus(majorRadius, minorRadius, majorSegments, minorSegments))};
  s.radius = majorRadius;
  s.tubeRadius = minorRadius;
  return s;
}

Vec3 Shape::randomInteriorPoint(Pcg32& rng) const {
  switch (kind) {
    case Kind::Box:
      return uniformInBox(rng, -0.9 * halfExtents, 0.9 * halfExtents);
    case Kind::Sphere: {
      // Rejection from the cube; 0.8 stays inside the facets of any sphere with 8+ slices.
      for (;;) {
        const Vec3 p = uniformInBox(rng, Vec3::Constant(-1.0), Vec3::Constant(1.0));
        if (p.squaredNorm() <= 1.0) return 0.8 * radius * p;
      }
    }
    case Kind::Torus: {
      const double around = rng.uniform(0.0, 2.0 * M_PI);
      for (;;) {
        const double x = rng.uniform(-1.0, 1.0), y = rng.uniform(-1.0, 1.0);
        if (x * x + y * y > 1.0) continue;
        const double ring = radius + 0.7 * tubeRadius * x;
        return {ring * std::cos(around), 0.7 * tubeRadius * y, -ring * std::sin(around)};
      }
    }
  }
  return Vec3::Zero();
}

std::vector<RayQuery> randomRays(Pcg32& rng, size_t count, const Vec3& lo, const Vec3& hi,
                                 const std::vector<PlacedShape>& shapes, double insideShare) {
  std::vector<RayQuery> rays(count);
  for (RayQuery& ray : rays) {
    Vec3 origin;
    if (!shapes.empty() && rng.nextDouble() < insideShare) {
      const PlacedShape& placed = shapes[rng.next() % shapes.size()];
      origin = transformPoint(placed.transform, placed.shape->randomInteriorPoint(rng));
    } else {
      origin = uniformInBox(rng, lo, hi);
    }
    const Vec3 target = uniformInBox(rng, lo, hi);
    for (int k = 0; k < 3; ++k) {
      ray.origin[k] = static_cast<float>(origin[k]);
      ray.target[k] = static_cast<float>(target[k]);
    }
  }
  return rays;
}

size_t addBoxMaze(Scene& scene, int cells, double cellSize, uint64_t seed) {
  constexpr double kWallHeight = 2.5, kWallThickness = 0.2, kGap = 0.01;
  auto unitBox = makeBox(Vec3(0.5, 0.5, 0.5));
  const auto boxMesh = scene.addMesh(unitBox.positions.data(), unitBox.vertexCount(),
                                     unitBox.indices.data(), unitBox.triangleCount());
  if (!boxMesh) return 0;
  size_t boxes = 0;
  auto addWall = [&](const Vec3& centre, const Vec3& size) {
    Mat4 m = Mat4::Identity();
    m.topLeftCorner<3, 3>() = size.asDiagonal();
    m.topRightCorner<3, 1>() = centre;
    if (scene.addInstance(boxMesh.value(), m, 0)) ++boxes;
  };
  const double extent = cells * cellSize;
  addWall(Vec3(extent / 2, -0.05, extent / 2), Vec3(extent, 0.1, extent));  // floor
  Pcg32 rng(seed);
  // Wall along x at z = j * cellSize between columns i and i + 1, and along z likewise;
  // the boundary (j = 0 or cells) is always closed. Walls along x run through the
  // corners, walls along z stop a gap short of them and walls stand a gap above the
  // floor, so no two boxes overlap or touch: where closed meshes overlap or touch,
  // front and back faces lie at the same distance and either answer is right, which
  // would blur the agreement figures between trace modes.
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const bool boundary = j == 0 || j == cells;
      if (boundary || rng.next() % 2 == 0)
        addWall(Vec3((i + 0.5) * cellSize, kGap + kWallHeight / 2, j * cellSize),
                Vec3(cellSize + kWallThickness, kWallHeight, kWallThickness));
      if (boundary || rng.next() % 2 == 0)
        addWall(Vec3(j * cellSize, kGap + kWallHeight / 2, (i + 0.5) * cellSize),
                Vec3(kWallThickness, kWallHeight, cellSize - kWallThickness - 2 * kGap));
    }
  return boxes;
}

Mat4 randomPlacement(Pcg32& rng, const Vec3& lo, const Vec3& hi) {
  return randomAffine(rng, uniformInBox(rng, 0.8 * lo, 0.8 * hi), 0.5, 1.8, 0.35);
}

uint32_t randomInstanceFlags(Pcg32& rng) {
  uint32_t flags = rng.nextDouble() < 0.5 ? uint32_t(kInstanceDynamic) : 0u;
  if (rng.nextDouble() < 0.1) flags |= kInstanceNotOccluder;
  return flags;
}

std::vector<RayQuery> raysAcrossEdges(Pcg32& rng, const MeshData& mesh,
                                      const std::vector<Mat4>& placements, size_t count,
                                      const Vec3& lo, const Vec3& hi) {
  std::vector<RayQuery> rays;
  rays.reserve(count);
  for (size_t i = 0; i < count; ++i) {
    const Mat4& m = placements[rng.next() % placements.size()];
    const uint32_t t = rng.next() % mesh.triangleCount();
    const uint32_t a = mesh.indices[3 * t + rng.next() % 3],
                   b = mesh.indices[3 * t + rng.next() % 3];
    const Vec3 pa(mesh.positions[3 * a], mesh.positions[3 * a + 1], mesh.positions[3 * a + 2]);
    const Vec3 pb(mesh.positions[3 * b], mesh.positions[3 * b + 1], mesh.positions[3 * b + 2]);
    const Vec3 onEdge = transformPoint(m, 0.5 * (pa + pb));
    const Vec3 origin = uniformInBox(rng, lo, hi);
    const Vec3 target = origin + 1.5 * (onEdge - origin);
    rays.push_back({{float(origin.x()), float(origin.y()), float(origin.z())},
                    {float(target.x()), float(target.y()), float(target.z())}});
  }
  return rays;
}

}  // namespace cinetrack::test
