// SPDX-License-Identifier: MIT
// Which static triangles may skip the tie rule's look through the window behind a hit
// (sdk/ray/TieFreeTriangles.h): the distance and inset it is built on, against values
// worked out by hand, and the marking on boxes placed as levels place them, with the
// count of tie-free triangles each placement must give.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/ray/StaticTriangles.h"
#include "sdk/ray/TieFreeTriangles.h"
#include "sdk/scene/Scene.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/Shapes.h"

#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "tests/support/VulkanTestContext.h"
#endif

namespace cinetrack::test {
namespace {

constexpr double kEps = kSurfaceTieEpsilon;

// Axis-aligned boxes as one world-space triangle set, twelve triangles a box in makeBox's
// order, in double as the backends hand them to the marking.
struct BoxSet {
  std::vector<double> positions;
  std::vector<uint32_t> indices;

  void add(const Vec3& lo, const Vec3& hi) {
    const MeshData unit = makeBox(Vec3(0.5, 0.5, 0.5));
    const uint32_t base = static_cast<uint32_t>(positions.size() / 3);
    for (size_t v = 0; v < unit.vertexCount(); ++v)
      for (int axis = 0; axis < 3; ++axis)
        positions.push_back(0.5 * (lo[axis] + hi[axis]) +
                            (hi[axis] - lo[axis]) * double(unit.positions[3 * v + axis]));
    for (uint32_t i : unit.indices) indices.push_back(base + i);
  }
  std::vector<uint8_t> mark() const {
    return markTieFreeTriangles(positions.data(), positions.size() / 3, indices.data(),
                                indices.size() / 3);
  }
  size_t tieFree() const {
    const std::vector<uint8_t> flags = mark();
    return static_cast<size_t>(std::count(flags.begin(), flags.end(), uint8_t{1}));
  }
};

TEST(TriangleDistance, MatchesHandComputedDistances) {
  const TriangleCorners a{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  // The same triangle a metre above: face to face.
  EXPECT_NEAR(triangleDistance(a, {Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)}), 1.0, 1e-12);
  // Corner (1, 0, 0) to corner (2, 0, 1): sqrt(2).
  EXPECT_NEAR(triangleDistance(a, {Vec3(2, 0, 1), Vec3(2, 1, 1), Vec3(3, 0, 1)}), std::sqrt(2.0),
              1e-12);
  // Edge to edge, crossed at right angles: (0.5, 0.5, 0) on a's long edge to the segment
  // x = y = 1, 0.5 below and above: |(0.5, 0.5, 0)| = sqrt(0.5).
  EXPECT_NEAR(triangleDistance(a, {Vec3(1, 1, -0.5), Vec3(1, 1, 0.5), Vec3(3, 3, 0)}),
              std::sqrt(0.5), 1e-12);
  // A triangle through a's interior, and one touching it at a corner.
  EXPECT_EQ(triangleDistance(a, {Vec3(0.2, 0.2, -1), Vec3(0.3, 0.2, 1), Vec3(0.2, 0.3, 1)}), 0.0);
  EXPECT_NEAR(triangleDistance(a, {Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(2, 1, 0)}), 0.0, 1e-15);
}

TEST(TriangleDistance, InsetMovesEveryEdgeInwardsByTheInset) {
  // The 3-4-5 right triangle: inradius 1, incentre (1, 1); an inset of 0.5 halves it
  // about the incentre.
  const TriangleCorners t{Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 4, 0)};
  TriangleCorners inset;
  ASSERT_TRUE(insetTriangle(t, 0.5, inset));
  EXPECT_NEAR((inset[0] - Vec3(0.5, 0.5, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((inset[1] - Vec3(2.0, 0.5, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((inset[2] - Vec3(0.5, 2.5, 0)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(insetTriangle(t, 1.0, inset)) << "an inset of the inradius leaves nothing";
}

TEST(TieFreeTriangles, ABoxStandingOnASlabTiesOnlyWhereTheyTouch) {
  BoxSet set;
  set.add(Vec3(-2, -0.1, -2), Vec3(2, 0, 2));  // triangles 0-11
  set.add(Vec3(0, 0, 0), Vec3(1, 1, 1));       // 12-23
  const std::vector<uint8_t> flags = set.mark();
  // Two triangles of the slab's top and two of the box's bottom meet face on face; the
  // box's sides meet the slab only along their bottom edges.
  EXPECT_EQ(std::count(flags.begin(), flags.end(), uint8_t{0}), 4);
  const TriangleCorners slabTop{Vec3(-2, 0, -2), Vec3(-2, 0, 2), Vec3(2, 0, 2)};
  const TriangleCorners boxBottom{Vec3(0, 0, 0), Vec3(1, 0, 1), Vec3(0, 0, 1)};
  const TriangleCorners boxSide{Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 1, 1)};
  EXPECT_TRUE(mayTieAwayFromEdges(slabTop, boxBottom));
  EXPECT_TRUE(mayTieAwayFromEdges(boxBottom, slabTop));
  EXPECT_FALSE(mayTieAwayFromEdges(slabTop, boxSide));
  EXPECT_FALSE(mayTieAwayFromEdges(boxSide, slabTop));
}

// The box lifted off the slab (an air gap: no ray is inside both) or sunk into it by
// under the epsilon (front slab top, then back box bottom within the window).
TEST(TieFreeTriangles, OnlyContactOrOverlapWithinTheEpsilonTies) {
  for (const auto& [lift, tieFree] :
       {std::pair<double, size_t>{1e-3, 24}, {0.5 * kEps, 24}, {0.0, 20}, {-0.5 * kEps, 20}}) {
    SCOPED_TRACE(lift);
    BoxSet set;
    set.add(Vec3(-2, -0.1, -2), Vec3(2, 0, 2));
    set.add(Vec3(0, lift, 0), Vec3(1, 1, 1));
    EXPECT_EQ(set.tieFree(), tieFree);
  }
}

TEST(TieFreeTriangles, DuplicatesAndOverlapsOfOneFacingStayTieFree) {
  BoxSet duplicated;  // a module placed twice
  duplicated.add(Vec3(0, 0, 0), Vec3(1, 1, 1));
  duplicated.add(Vec3(0, 0, 0), Vec3(1, 1, 1));
  EXPECT_EQ(duplicated.tieFree(), 24u);
  // Two wall modules overlapping end to end by 0.2 m: their long faces are coplanar, and
  // each end face meets the other wall's long faces only along its own edges.
  BoxSet overlapping;
  overlapping.add(Vec3(0, 0, 0), Vec3(2.2, 2.5, 0.2));
  overlapping.add(Vec3(2.0, 0, 0), Vec3(4.2, 2.5, 0.2));
  EXPECT_EQ(overlapping.tieFree(), 24u);
  // Side by side, face on face: two triangles of each wall touch.
  BoxSet touching;
  touching.add(Vec3(0, 0, 0), Vec3(2, 2.5, 0.2));
  touching.add(Vec3(2, 0, 0), Vec3(4, 2.5, 0.2));
  EXPECT_EQ(touching.tieFree(), 20u);
}

TEST(TieFreeTriangles, SliversAndBrokenTrianglesAreNeverTieFree) {
  const std::vector<double> positions{0, 0, 0, 1, 0, 0, 0, 1e-5, 0, 0, 0, 5, 1, 0, 5, 0, 1, 5};
  const std::vector<uint32_t> indices{0, 1, 2, 3, 4, 5, 3, 4, 99};
  const std::vector<uint8_t> flags =
      markTieFreeTriangles(positions.data(), 6, indices.data(), indices.size() / 3);
  EXPECT_EQ(flags, (std::vector<uint8_t>{0, 1, 0}));
}

// A box standing on a slab, and a moving box on top of it: the scene both backends'
// split tests bake. Returns the box mesh.
MeshId addBoxOnSlab(Scene& scene) {
  const MeshId cube = addMesh(scene, makeBox(Vec3(0.5, 0.5, 0.5)));
  addInstance(scene, cube, linearAt(Vec3(4, 0.1, 4).asDiagonal(), Vec3(0, -0.05, 0)), 0);
  addInstance(scene, cube, linearAt(Mat3::Identity(), Vec3(0.5, 0.5, 0.5)), 0);
  // A moving box is outside the static set: it changes nothing here.
  addInstance(scene, cube, linearAt(Mat3::Identity(), Vec3(0.5, 1.5, 0.5)), kInstanceDynamic);
  commit(scene);
  return cube;
}

TEST(TieFreeTriangles, TheEmbreeBackendSplitsOffTheTieFreeStaticTriangles) {
  auto backend = EmbreeRayBackend::create(1);
  ASSERT_TRUE(backend) << backend.status().message();
  EmbreeRayBackend* embree = backend.value().get();
  Scene scene(std::move(backend).value());
  addBoxOnSlab(scene);
  EXPECT_EQ(embree->staticTieFreeTriangleCount(), 20u);
}

#if CINETRACK_HAS_VULKAN
TEST(TieFreeTriangles, TheVulkanBackendBakesTheSameSplit) {
  std::string reason;
  auto context = testVulkanContext(&reason);
  if (!context) GTEST_SKIP() << "no Vulkan ray-tracing device: " << reason;
  auto backend = VulkanRayBackend::create(std::move(context));
  ASSERT_TRUE(backend) << backend.status().message();
  VulkanRayBackend* vulkan = backend.value().get();
  Scene scene(std::move(backend).value());
  const MeshId cube = addBoxOnSlab(scene);
  EXPECT_EQ(vulkan->staticTieFreeTriangleCount(), 20u);
  EXPECT_EQ(vulkan->staticBuildCount(), 1u);
  auto instances = [&] {
    return dynamic_cast<const VulkanRaySnapshot&>(scene.snapshot()->rays->traced()).instanceCount();
  };
  // Each static box in two parts (the faces where they meet, and the rest), and the
  // moving box.
  EXPECT_EQ(instances(), 5u);
  // A box that touches nothing is tie-free whole: one part, its mesh's own structure.
  addInstance(scene, cube, linearAt(Mat3::Identity(), Vec3(10, 0.5, 0)), 0);
  commit(scene);
  EXPECT_EQ(vulkan->staticTieFreeTriangleCount(), 32u);
  EXPECT_EQ(vulkan->staticBuildCount(), 2u);
  EXPECT_EQ(instances(), 6u);
}
#endif

// One triangle with legs 3 and 4, placed twice: as it is and mirrored in x. The mirror's
// copy has two corners swapped, so it keeps its physical winding; the heights follow the
// corners (each corner's height over the opposite edge: twice the area, 12, over that
// edge's length).
TEST(StaticTriangles, BakingPlacesMirrorsWindsThemBackAndMeasuresEdgeHeights) {
  MeshData mesh;
  mesh.positions = {0, 0, 0, 3, 0, 0, 0, 4, 0};
  mesh.indices = {0, 1, 2};
  Mat4 mirror = Mat4::Identity();
  mirror(0, 0) = -1.0;
  mirror(2, 3) = 10.0;  // and 10 m away, so the two cannot tie
  StaticTriangles baked;
  ASSERT_TRUE(bakeStaticTriangles({{&mesh, Mat4::Identity()}, {&mesh, mirror}}, nullptr, baked));
  EXPECT_EQ(baked.vertices, (std::vector<double>{0, 0, 0, 3, 0, 0, 0, 4, 0,  //
                                                 0, 0, 10, -3, 0, 10, 0, 4, 10}));
  EXPECT_TRUE(splitTriangles(baked, false).empty());
  std::vector<float> heights;
  EXPECT_EQ(splitTriangles(baked, true, &heights), (std::vector<uint32_t>{0, 1, 2, 3, 5, 4}));
  const std::vector<float> expected{2.4f, 3.0f, 4.0f, 2.4f, 4.0f, 3.0f};
  ASSERT_EQ(heights.size(), expected.size());
  for (size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(heights[k], expected[k], 1e-6) << k;
}

TEST(StaticTriangles, TheEdgeBandIsTheBarycentricWeightTimesTheHeight) {
  const float heights[3] = {2.4f, 4.0f, 3.0f};
  EXPECT_FALSE(withinTieFreeEdgeBand(heights, 1.0f / 3, 1.0f / 3));  // 0.8, 1.33, 1 m away
  // Weight 4e-5 of the corner 4 m high: 0.16 mm from the opposite edge, inside 0.2 mm.
  EXPECT_TRUE(withinTieFreeEdgeBand(heights, 4e-5f, 0.5f));
  EXPECT_FALSE(withinTieFreeEdgeBand(heights, 6e-5f, 0.5f));        // 0.24 mm
  EXPECT_TRUE(withinTieFreeEdgeBand(heights, 0.5f, 0.5f - 5e-5f));  // 0.12 mm from edge 0
}

}  // namespace
}  // namespace cinetrack::test
