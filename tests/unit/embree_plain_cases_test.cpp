// Plain, hand-checkable ray cases, run on every backend the tests know (Embree in its
// production and single-ray modes, and the brute-force reference), plus the Embree facts
// the backend relies on.

#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = 1e-4f;

struct BackendKind {
  std::string name;
  std::function<std::unique_ptr<RayBackend>()> make;
};
// Test names and failure messages show the backend, not the parameter's bytes.
void PrintTo(const BackendKind& kind, std::ostream* os) {
  *os << kind.name;
}

std::unique_ptr<RayBackend> makeEmbree(int threads, EmbreeTraceMode mode) {
  auto backend = EmbreeRayBackend::create(threads);
  if (!backend) return nullptr;
  backend.value()->setTraceMode(mode);
  return std::move(backend).value();
}

std::vector<BackendKind> allBackends() {
  return {
      {"EmbreePackets", [] { return makeEmbree(0, EmbreeTraceMode::Packets16); }},
      {"EmbreePacketsOneThread", [] { return makeEmbree(1, EmbreeTraceMode::Packets16); }},
      {"EmbreeSingleRays", [] { return makeEmbree(2, EmbreeTraceMode::SingleRays); }},
      {"BruteForce", [] { return std::make_unique<BruteForceRayBackend>(); }},
  };
}

Mat4 translation(const Vec3& t) {
  Mat4 m = Mat4::Identity();
  m.topRightCorner<3, 1>() = t;
  return m;
}

Mat4 linearAt(const Mat3& linear, const Vec3& t) {
  Mat4 m = translation(t);
  m.topLeftCorner<3, 3>() = linear;
  return m;
}

RayQuery ray(const Vec3& from, const Vec3& to) {
  return {{float(from.x()), float(from.y()), float(from.z())},
          {float(to.x()), float(to.y()), float(to.z())}};
}

RayClass classifyOne(const RaySnapshot& snapshot, const Vec3& from, const Vec3& to) {
  const RayQuery q = ray(from, to);
  RayClass c = RayClass::Visible;
  snapshot.classify(&q, 1, kEpsilon, &c);
  return c;
}

MeshId addMesh(Scene& scene, const MeshData& mesh) {
  auto id = scene.addMesh(mesh.positions.data(), mesh.vertexCount(), mesh.indices.data(),
                          mesh.triangleCount());
  EXPECT_TRUE(id.isOk()) << id.status().message();
  return id.isOk() ? id.value() : kInvalidId;
}

InstanceId addInstance(Scene& scene, MeshId mesh, const Mat4& transform, uint32_t flags) {
  auto id = scene.addInstance(mesh, transform, flags);
  EXPECT_TRUE(id.isOk()) << id.status().message();
  return id.isOk() ? id.value() : kInvalidId;
}

void commit(Scene& scene) {
  const Status s = scene.commit();
  ASSERT_TRUE(s.isOk()) << s.message();
}

class PlainCases : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    auto backend = GetParam().make();
    ASSERT_NE(backend, nullptr) << "backend could not be created";
    scene_ = std::make_unique<Scene>(std::move(backend));
    box_ = addMesh(*scene_, makeBox(Vec3(1, 1, 1)));
  }
  const RaySnapshot& rays() const { return *scene_->snapshot()->rays; }

  std::unique_ptr<Scene> scene_;
  MeshId box_ = kInvalidId;
};

// Off the faces' diagonals, so no answer depends on which of two triangles is hit.
const Vec3 kThroughFace(0.3, 0.2, 0.0);

TEST_P(PlainCases, EmptySceneIsAllVisible) {
  Pcg32 rng(7);
  auto queries = randomRays(rng, 5000, Vec3::Constant(-10), Vec3::Constant(10), {}, 0.0);
  std::vector<RayClass> classes(queries.size(), RayClass::Collided);
  rays().classify(queries.data(), queries.size(), kEpsilon, classes.data());
  for (RayClass c : classes) ASSERT_EQ(c, RayClass::Visible);
  rays().classify(queries.data(), 0, kEpsilon, classes.data());  // an empty batch is fine
}

TEST_P(PlainCases, CameraInsideBoxIsCollided) {
  for (uint32_t flags : {0u, uint32_t(kInstanceDynamic)}) {
    const InstanceId id = addInstance(*scene_, box_, Mat4::Identity(), flags);
    commit(*scene_);
    EXPECT_EQ(classifyOne(rays(), kThroughFace, kThroughFace + Vec3(0, 0, 5)), RayClass::Collided)
        << "flags " << flags;
    EXPECT_EQ(classifyOne(rays(), Vec3(0.1, 0.2, 0.3), Vec3(-4, 3, 2)), RayClass::Collided);
    ASSERT_TRUE(scene_->removeInstance(id).isOk());
  }
}

TEST_P(PlainCases, ObstacleBetweenCameraAndTargetOccludes) {
  for (uint32_t flags : {0u, uint32_t(kInstanceDynamic)}) {
    const InstanceId id = addInstance(*scene_, box_, Mat4::Identity(), flags);
    commit(*scene_);
    EXPECT_EQ(classifyOne(rays(), kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
              RayClass::Occluded)
        << "flags " << flags;
    EXPECT_EQ(classifyOne(rays(), kThroughFace + Vec3(0, 0, 5), kThroughFace + Vec3(0, 0, -5)),
              RayClass::Occluded);
    ASSERT_TRUE(scene_->removeInstance(id).isOk());
  }
}

TEST_P(PlainCases, RayEndingBeforeObstacleIsVisible) {
  addInstance(*scene_, box_, Mat4::Identity(), 0);
  commit(*scene_);
  const Vec3 camera = kThroughFace + Vec3(0, 0, -5);
  EXPECT_EQ(classifyOne(rays(), camera, kThroughFace + Vec3(0, 0, -2)), RayClass::Visible);
  // A target lying on the surface is seen: the ray stops epsilon short of it.
  EXPECT_EQ(classifyOne(rays(), camera, kThroughFace + Vec3(0, 0, -1)), RayClass::Visible);
  EXPECT_EQ(classifyOne(rays(), camera, kThroughFace + Vec3(0, 0, -0.99)), RayClass::Occluded);
  // Nothing to trace when the target is within epsilon of the camera.
  EXPECT_EQ(classifyOne(rays(), Vec3(0, 0, 0), Vec3(0, 0, 0)), RayClass::Visible);
  EXPECT_EQ(classifyOne(rays(), Vec3(0, 0, 0), Vec3(0, 0, 5e-5)), RayClass::Visible);
}

TEST_P(PlainCases, MirroredBoxKeepsItsOutsideOutside) {
  const Mat3 mirror = Vec3(-1.0, 1.5, 0.7).asDiagonal();
  const Mat3 rotation = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Mat4 transform = linearAt(rotation * mirror, Vec3(2, 0, 0));
  ASSERT_LT((transform.topLeftCorner<3, 3>().determinant()), 0.0);
  for (uint32_t flags : {uint32_t(kInstanceDynamic), 0u}) {
    const InstanceId id = addInstance(*scene_, box_, transform, flags);
    commit(*scene_);
    const Vec3 centre(2, 0, 0);
    EXPECT_EQ(classifyOne(rays(), centre + Vec3(0.1, -8, 0.2), centre + Vec3(-0.1, 8, 0.3)),
              RayClass::Occluded)
        << "from outside, flags " << flags;
    EXPECT_EQ(classifyOne(rays(), centre + Vec3(0.1, 0.05, -0.1), centre + Vec3(-0.1, 8, 0.3)),
              RayClass::Collided)
        << "from inside, flags " << flags;
    ASSERT_TRUE(scene_->removeInstance(id).isOk());
  }
}

TEST_P(PlainCases, NotOccluderInstancesAreNeverHit) {
  for (uint32_t flags :
       {uint32_t(kInstanceNotOccluder), uint32_t(kInstanceNotOccluder | kInstanceDynamic)}) {
    const InstanceId id = addInstance(*scene_, box_, Mat4::Identity(), flags);
    commit(*scene_);
    EXPECT_EQ(classifyOne(rays(), kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
              RayClass::Visible)
        << "flags " << flags;
    EXPECT_EQ(classifyOne(rays(), kThroughFace, kThroughFace + Vec3(0, 0, 5)), RayClass::Visible);
    ASSERT_TRUE(scene_->removeInstance(id).isOk());
  }
}

TEST_P(PlainCases, OldSnapshotKeepsOldAnswerAfterMoveAndCommit) {
  for (uint32_t flags : {uint32_t(kInstanceDynamic), 0u}) {
    const InstanceId id = addInstance(*scene_, box_, Mat4::Identity(), flags);
    commit(*scene_);
    const SceneSnapshotPtr before = scene_->snapshot();
    ASSERT_TRUE(scene_->setTransform(id, translation(Vec3(0, 10, 0))).isOk());
    commit(*scene_);
    const Vec3 from = kThroughFace + Vec3(0, 0, -5), to = kThroughFace + Vec3(0, 0, 5);
    const Vec3 fromHigh = from + Vec3(0, 10, 0), toHigh = to + Vec3(0, 10, 0);
    EXPECT_EQ(classifyOne(*before->rays, from, to), RayClass::Occluded) << "flags " << flags;
    EXPECT_EQ(classifyOne(*before->rays, fromHigh, toHigh), RayClass::Visible);
    EXPECT_EQ(classifyOne(rays(), from, to), RayClass::Visible);
    EXPECT_EQ(classifyOne(rays(), fromHigh, toHigh), RayClass::Occluded);
    ASSERT_TRUE(scene_->removeInstance(id).isOk());
    commit(*scene_);
    EXPECT_EQ(classifyOne(*before->rays, from, to), RayClass::Occluded);
  }
}

TEST_P(PlainCases, SnapshotOutlivesItsMeshAndScene) {
  const InstanceId dynamic = addInstance(*scene_, box_, Mat4::Identity(), kInstanceDynamic);
  const InstanceId fixed = addInstance(*scene_, box_, translation(Vec3(5, 0, 0)), 0);
  commit(*scene_);
  RaySnapshotPtr old = scene_->snapshot()->rays;
  ASSERT_TRUE(scene_->removeInstance(dynamic).isOk());
  ASSERT_TRUE(scene_->removeInstance(fixed).isOk());
  ASSERT_TRUE(scene_->removeMesh(box_).isOk());
  commit(*scene_);
  scene_.reset();  // the backend and its device references go away; the snapshot stays
  EXPECT_EQ(classifyOne(*old, kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
            RayClass::Occluded);
  EXPECT_EQ(classifyOne(*old, Vec3(5.3, 0.2, -5), Vec3(5.3, 0.2, 5)), RayClass::Occluded);
}

TEST_P(PlainCases, StaticInstancesFollowMovesAndRemovals) {
  const InstanceId a = addInstance(*scene_, box_, translation(Vec3(0, 0, 0)), 0);
  const InstanceId b = addInstance(*scene_, box_, translation(Vec3(4, 0, 0)), 0);
  commit(*scene_);
  auto through = [&](double x) {
    return classifyOne(rays(), Vec3(x + 0.3, 0.2, -5), Vec3(x + 0.3, 0.2, 5));
  };
  EXPECT_EQ(through(0), RayClass::Occluded);
  EXPECT_EQ(through(4), RayClass::Occluded);
  EXPECT_EQ(through(8), RayClass::Visible);
  ASSERT_TRUE(scene_->setTransform(b, translation(Vec3(8, 0, 0))).isOk());
  commit(*scene_);
  EXPECT_EQ(through(4), RayClass::Visible);
  EXPECT_EQ(through(8), RayClass::Occluded);
  ASSERT_TRUE(scene_->removeInstance(a).isOk());
  commit(*scene_);
  EXPECT_EQ(through(0), RayClass::Visible);
  EXPECT_EQ(through(8), RayClass::Occluded);
  ASSERT_TRUE(scene_->removeInstance(b).isOk());
  commit(*scene_);
  EXPECT_EQ(through(8), RayClass::Visible);
}

// Static and dynamic geometry are traced in separate Embree scenes; the nearer hit must
// win whichever kind it is.
TEST_P(PlainCases, FirstHitWinsAcrossStaticAndDynamicInstances) {
  for (bool staticFirst : {true, false}) {
    const InstanceId near = addInstance(*scene_, box_, translation(Vec3(0, 0, 0)),
                                        staticFirst ? 0u : uint32_t(kInstanceDynamic));
    const InstanceId far = addInstance(*scene_, box_, translation(Vec3(0, 0, 4)),
                                       staticFirst ? uint32_t(kInstanceDynamic) : 0u);
    commit(*scene_);
    const Vec3 offAxis(0.3, 0.2, 0.0);
    EXPECT_EQ(classifyOne(rays(), offAxis + Vec3(0, 0, -5), offAxis + Vec3(0, 0, 9)),
              RayClass::Occluded)
        << "static first: " << staticFirst;
    EXPECT_EQ(classifyOne(rays(), offAxis, offAxis + Vec3(0, 0, 9)), RayClass::Collided)
        << "from inside the near box, static first: " << staticFirst;
    EXPECT_EQ(classifyOne(rays(), offAxis + Vec3(0, 0, 4), offAxis + Vec3(0, 0, -9)),
              RayClass::Collided)
        << "from inside the far box, static first: " << staticFirst;
    EXPECT_EQ(classifyOne(rays(), offAxis + Vec3(0, 0, 2), offAxis + Vec3(0, 0, 9)),
              RayClass::Occluded)
        << "between the boxes, static first: " << staticFirst;
    ASSERT_TRUE(scene_->removeInstance(near).isOk());
    ASSERT_TRUE(scene_->removeInstance(far).isOk());
  }
}

// Every batch size around the packet width and the parallel threshold gives the answers
// of one-ray-at-a-time calls.
TEST_P(PlainCases, BatchSizesAgreeWithSingleCalls) {
  Pcg32 rng(11);
  Shape box = Shape::box(Vec3(1, 1, 1));
  std::vector<PlacedShape> placed;
  for (int i = 0; i < 6; ++i) {
    const Mat4 m =
        randomAffine(rng, uniformInBox(rng, Vec3::Constant(-4), Vec3::Constant(4)), 0.5, 1.5, 0.3);
    addInstance(*scene_, box_, m, i % 2 ? uint32_t(kInstanceDynamic) : 0u);
    placed.push_back({&box, m});
  }
  commit(*scene_);
  const auto queries = randomRays(rng, 3000, Vec3::Constant(-5), Vec3::Constant(5), placed, 0.3);
  std::vector<RayClass> one(queries.size());
  for (size_t i = 0; i < queries.size(); ++i) rays().classify(&queries[i], 1, kEpsilon, &one[i]);
  for (size_t count : {size_t(1), size_t(15), size_t(16), size_t(17), size_t(1023), size_t(1025),
                       queries.size()}) {
    for (size_t start : {size_t(0), size_t(3)}) {
      if (start + count > queries.size()) continue;
      std::vector<RayClass> batch(count, RayClass::Collided);
      rays().classify(queries.data() + start, count, kEpsilon, batch.data());
      for (size_t i = 0; i < count; ++i)
        ASSERT_EQ(batch[i], one[start + i])
            << "batch of " << count << " from " << start << ", ray " << i;
    }
  }
}

TEST_P(PlainCases, SnapshotIsTraceableFromThreadsWhileHostCommits) {
  const InstanceId id = addInstance(*scene_, box_, Mat4::Identity(), kInstanceDynamic);
  addInstance(*scene_, box_, translation(Vec3(0, 0, 6)), 0);
  commit(*scene_);
  const SceneSnapshotPtr first = scene_->snapshot();
  std::vector<RayQuery> queries;
  for (int i = 0; i < 2000; ++i)
    queries.push_back(ray(Vec3(0.3, 0.2, -5 + 0.001 * i), Vec3(0.3, 0.2, 10)));
  std::vector<RayClass> expected(queries.size());
  first->rays->classify(queries.data(), queries.size(), kEpsilon, expected.data());

  std::atomic<bool> stop{false};
  std::atomic<int> mismatches{0};
  std::vector<std::thread> tracers;
  for (int t = 0; t < 3; ++t)
    tracers.emplace_back([&] {
      std::vector<RayClass> got(queries.size());
      while (!stop.load()) {
        first->rays->classify(queries.data(), queries.size(), kEpsilon, got.data());
        if (got != expected) ++mismatches;
      }
    });
  for (int frame = 0; frame < 40; ++frame) {
    ASSERT_TRUE(scene_->setTransform(id, translation(Vec3(0, 0.1 * frame, 0))).isOk());
    commit(*scene_);
  }
  stop = true;
  for (auto& t : tracers) t.join();
  EXPECT_EQ(mismatches.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(AllBackends, PlainCases, ::testing::ValuesIn(allBackends()),
                         [](const auto& info) { return info.param.name; });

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
