// SPDX-License-Identifier: MIT
// The Embree backend's own behaviour (thread counts, the static scene's rebuilds, packets
// across devices, out of memory), the Embree facts its facing rule is built on, and the
// closed-mesh generators. The plain cases every backend answers alike are in
// ray_backend_plain_cases_test.cpp.

#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = kPlainCaseEpsilon;

// ---- Embree-specific behaviour -------------------------------------------------------

TEST(EmbreeBackend, ReportsItsThreadCount) {
  for (int threads : {1, 2}) {
    auto backend = EmbreeRayBackend::create(threads);
    ASSERT_TRUE(backend.isOk()) << backend.status().message();
    EXPECT_EQ(backend.value()->threadCount(), threads);
  }
  auto all = EmbreeRayBackend::create(0);
  ASSERT_TRUE(all.isOk());
  EXPECT_GE(all.value()->threadCount(), 1);
  EXPECT_NE(createEmbreeRayBackend(0), nullptr);
}

TEST(EmbreeBackend, RebuildsStaticSceneOnlyForStaticEdits) {
  auto created = EmbreeRayBackend::create(0);
  ASSERT_TRUE(created.isOk());
  EmbreeRayBackend* embree = created.value().get();
  Scene scene(std::move(created).value());
  const MeshId box = addMesh(scene, makeBox(Vec3(1, 1, 1)));
  const InstanceId fixed = addInstance(scene, box, Mat4::Identity(), 0);
  const InstanceId moving = addInstance(scene, box, translation(Vec3(5, 0, 0)), kInstanceDynamic);
  commit(scene);
  EXPECT_EQ(embree->staticSceneBuildCount(), 1u);
  for (int frame = 1; frame <= 10; ++frame) {
    ASSERT_TRUE(scene.setTransform(moving, translation(Vec3(5, frame, 0))).isOk());
    commit(scene);
  }
  EXPECT_EQ(embree->staticSceneBuildCount(), 1u)
      << "moving a dynamic instance rebuilt static triangles";
  EXPECT_EQ(classifyOne(*scene.snapshot()->rays, Vec3(5.3, 10.2, -5), Vec3(5.3, 10.2, 5)),
            RayClass::Occluded);
  commit(scene);  // nothing changed: nothing rebuilt
  EXPECT_EQ(embree->staticSceneBuildCount(), 1u);
  ASSERT_TRUE(scene.setTransform(fixed, translation(Vec3(0, 3, 0))).isOk());
  commit(scene);
  EXPECT_EQ(embree->staticSceneBuildCount(), 2u);
  EXPECT_EQ(classifyOne(*scene.snapshot()->rays, Vec3(0.3, 3.2, -5), Vec3(0.3, 3.2, 5)),
            RayClass::Occluded);
  // Not-occluder instances never enter the static scene, so they cost no rebuild.
  addInstance(scene, box, translation(Vec3(0, -5, 0)), kInstanceNotOccluder);
  commit(scene);
  EXPECT_EQ(embree->staticSceneBuildCount(), 2u);
}

// Several devices in one process, traced inline (1 thread) and in parallel (2 threads),
// with static and dynamic instances. The order (packets on one device, then parallel
// packets on another) is the one that made Embree 3.13.5's AVX-512 coherent occlusion
// queries spin (see README.md); the intersect path used here must not.
TEST(EmbreeBackend, PacketsAgreeAcrossDevicesAndThreadCounts) {
  Pcg32 rng(5);
  const Shape box = Shape::box(Vec3(1, 1, 1));
  std::vector<PlacedShape> placed;
  for (int i = 0; i < 10; ++i)
    placed.push_back(
        {&box, randomAffine(rng, uniformInBox(rng, Vec3::Constant(-5), Vec3::Constant(5)), 0.5, 1.5,
                            0.3)});
  struct World {
    EmbreeRayBackend* backend = nullptr;
    std::unique_ptr<Scene> scene;
  };
  auto build = [&](int threads, EmbreeTraceMode mode) {
    World world;
    auto created = EmbreeRayBackend::create(threads);
    EXPECT_TRUE(created.isOk());
    world.backend = created.value().get();
    world.backend->setTraceMode(mode);
    world.scene = std::make_unique<Scene>(std::move(created).value());
    const MeshId mesh = addMesh(*world.scene, *box.mesh);
    for (size_t i = 0; i < placed.size(); ++i)
      addInstance(*world.scene, mesh, placed[i].transform, i % 2 ? uint32_t(kInstanceDynamic) : 0u);
    EXPECT_TRUE(world.scene->commit().isOk());
    return world;
  };
  const auto queries = randomRays(rng, 20000, Vec3::Constant(-6), Vec3::Constant(6), placed, 0.2);
  auto classifyAll = [&](const World& world) {
    std::vector<RayClass> classes(queries.size());
    world.scene->snapshot()->rays->classify(queries.data(), queries.size(), kEpsilon,
                                            classes.data());
    return classes;
  };
  const World inline1 = build(1, EmbreeTraceMode::Packets16);
  const auto reference = classifyAll(inline1);
  const World parallel2 = build(2, EmbreeTraceMode::Packets16);
  EXPECT_EQ(classifyAll(parallel2), reference);
  const World single2 = build(2, EmbreeTraceMode::SingleRays);
  const auto single = classifyAll(single2);
  size_t differ = 0;
  for (size_t i = 0; i < queries.size(); ++i) differ += single[i] != reference[i];
  EXPECT_LE(differ, 2u) << "packets and single rays differ on " << differ << " of "
                        << queries.size() << " rays";
  EXPECT_EQ(classifyAll(inline1), reference);
}

TEST(EmbreeBackend, OutOfMemoryBecomesStatusAndLeavesSceneUsable) {
  auto created = EmbreeRayBackend::create(1);
  ASSERT_TRUE(created.isOk());
  EmbreeRayBackend* embree = created.value().get();
  Scene scene(std::move(created).value());
  const MeshId box = addMesh(scene, makeBox(Vec3(1, 1, 1)));
  addInstance(scene, box, Mat4::Identity(), 0);
  commit(scene);

  embree->setMemoryLimitForTesting(1);  // any further allocation is refused
  const MeshData big = makeUvSphere(1.0, 64, 32);
  auto refused = scene.addMesh(big.positions.data(), big.vertexCount(), big.indices.data(),
                               big.triangleCount());
  ASSERT_FALSE(refused.isOk());
  EXPECT_EQ(refused.status().code(), StatusCode::OutOfMemory) << refused.status().message();
  EXPECT_NE(refused.status().message().find("embree"), std::string::npos);
  EXPECT_EQ(scene.meshCount(), 1u);

  addInstance(scene, box, translation(Vec3(4, 0, 0)), 0);
  const Status commitRefused = scene.commit();
  EXPECT_EQ(commitRefused.code(), StatusCode::OutOfMemory) << commitRefused.message();
  // The last good snapshot is still the one published.
  EXPECT_EQ(classifyOne(*scene.snapshot()->rays, Vec3(4.3, 0.2, -5), Vec3(4.3, 0.2, 5)),
            RayClass::Visible);

  embree->setMemoryLimitForTesting(0);
  commit(scene);
  EXPECT_EQ(classifyOne(*scene.snapshot()->rays, Vec3(4.3, 0.2, -5), Vec3(4.3, 0.2, 5)),
            RayClass::Occluded);
  EXPECT_EQ(classifyOne(*scene.snapshot()->rays, Vec3(0.3, 0.2, -5), Vec3(0.3, 0.2, 5)),
            RayClass::Occluded);
}

// ---- What Embree itself does: the facts the backend's facing rule is built on --------

class EmbreeProbe : public ::testing::Test {
 protected:
  void SetUp() override {
    device_ = rtcNewDevice(nullptr);
    ASSERT_NE(device_, nullptr);
  }
  void TearDown() override {
    for (RTCScene s : scenes_) rtcReleaseScene(s);
    if (device_) rtcReleaseDevice(device_);
  }
  // One triangle v0 = (0,0,0), v1 = (1,0,0), v2 = (0,1,0): cross(v1-v0, v2-v0) = +z.
  RTCScene triangleScene(RTCBuildQuality quality) {
    RTCScene scene = rtcNewScene(device_);
    scenes_.push_back(scene);
    rtcSetSceneBuildQuality(scene, quality);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, 3));
    auto* i = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, 1));
    const float vertices[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::copy(vertices, vertices + 9, v);
    i[0] = 0, i[1] = 1, i[2] = 2;
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    return scene;
  }
  RTCScene instanceScene(RTCScene child, const float xfm[12]) {
    RTCScene scene = rtcNewScene(device_);
    scenes_.push_back(scene);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, child);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    return scene;
  }
  static Vec3 hitNormal1(RTCScene scene, const Vec3& org, const Vec3& dir) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    RTCRayHit rh{};
    rh.ray.org_x = float(org.x()), rh.ray.org_y = float(org.y()), rh.ray.org_z = float(org.z());
    rh.ray.dir_x = float(dir.x()), rh.ray.dir_y = float(dir.y()), rh.ray.dir_z = float(dir.z());
    rh.ray.tnear = 0, rh.ray.tfar = 100, rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    EXPECT_NE(rh.hit.geomID, RTC_INVALID_GEOMETRY_ID);
    return Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
  }
  static Vec3 hitNormal16(RTCScene scene, const Vec3& org, const Vec3& dir) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) int valid[16] = {};
    RTCRayHit16 rh{};
    for (int lane = 0; lane < 16; ++lane) {
      rh.ray.org_x[lane] = float(org.x()), rh.ray.org_y[lane] = float(org.y()),
      rh.ray.org_z[lane] = float(org.z());
      rh.ray.dir_x[lane] = float(dir.x()), rh.ray.dir_y[lane] = float(dir.y()),
      rh.ray.dir_z[lane] = float(dir.z());
      rh.ray.tfar[lane] = 100, rh.ray.mask[lane] = ~0u;
      rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
    }
    valid[5] = -1;
    rtcIntersect16(valid, scene, &context, &rh);
    EXPECT_NE(rh.hit.geomID[5], RTC_INVALID_GEOMETRY_ID);
    return Vec3(rh.hit.Ng_x[5], rh.hit.Ng_y[5], rh.hit.Ng_z[5]).normalized();
  }

  RTCDevice device_ = nullptr;
  std::vector<RTCScene> scenes_;
};

TEST_F(EmbreeProbe, GeometricNormalIsCrossOfEdges) {
  const Vec3 winding(0, 0, 1);
  for (RTCBuildQuality quality : {RTC_BUILD_QUALITY_MEDIUM, RTC_BUILD_QUALITY_HIGH}) {
    RTCScene scene = triangleScene(quality);
    // The same normal whichever side the ray comes from: Embree reports the winding.
    for (const Vec3& dir : {Vec3(0, 0, -1), Vec3(0, 0, 1)}) {
      const Vec3 org = Vec3(0.2, 0.3, 0) - 5 * dir;
      EXPECT_GT(hitNormal1(scene, org, dir).dot(winding), 0.999) << "quality " << quality;
      EXPECT_GT(hitNormal16(scene, org, dir).dot(winding), 0.999) << "quality " << quality;
    }
  }
}

TEST_F(EmbreeProbe, InstancedHitNormalIsInObjectSpace) {
  RTCScene child = triangleScene(RTC_BUILD_QUALITY_HIGH);
  // Rotate 90 degrees about x: object +z becomes world -y.
  const float xfm[12] = {1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 0, 0};
  RTCScene top = instanceScene(child, xfm);
  const Vec3 org(0.2, 5, 0.3), dir(0, -1, 0);  // hits the world-space triangle from above
  const Vec3 objectNormal(0, 0, 1);
  EXPECT_GT(hitNormal1(top, org, dir).dot(objectNormal), 0.999);
  EXPECT_GT(hitNormal16(top, org, dir).dot(objectNormal), 0.999);
}

// ---- The closed-mesh generators the tests build scenes from --------------------------

TEST(Shapes, AreClosedConsistentlyWoundAndOutward) {
  const MeshData box = makeBox(Vec3(1, 2, 3));
  EXPECT_TRUE(isClosedAndConsistentlyWound(box));
  EXPECT_NEAR(signedVolume(box), 48.0, 1e-4);
  const MeshData sphere = makeUvSphere(1.0, 24, 12);
  EXPECT_TRUE(isClosedAndConsistentlyWound(sphere));
  EXPECT_EQ(sphere.triangleCount(), size_t(2 * 24 * 11));
  EXPECT_GT(signedVolume(sphere), 0.95 * 4.0 / 3.0 * M_PI);
  EXPECT_LT(signedVolume(sphere), 4.0 / 3.0 * M_PI);
  const MeshData torus = makeTorus(1.0, 0.3, 24, 12);
  EXPECT_TRUE(isClosedAndConsistentlyWound(torus));
  EXPECT_GT(signedVolume(torus), 0.9 * 2 * M_PI * M_PI * 1.0 * 0.09);
}

}  // namespace
}  // namespace cinetrack::test
