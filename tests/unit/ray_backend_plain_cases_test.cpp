// SPDX-License-Identifier: MIT
// Plain, hand-checkable ray cases, run on every ray backend the tests know: Embree in its
// production and single-ray modes, the brute-force reference, and Vulkan ray tracing
// (with and without the staging path real GPUs take). The Vulkan cases skip, with the
// reason, where no Vulkan ray-tracing device exists. What only one backend does is
// tested beside it: embree_plain_cases_test.cpp, vulkan_ray_backend_test.cpp.

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/Shapes.h"

#if CINETRACK_HAS_VULKAN
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "tests/support/VulkanTestContext.h"
#endif

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = kPlainCaseEpsilon;

struct BackendKind {
  std::string name;
  // Null, with the reason in *whyNot, when the backend cannot run here.
  std::function<std::unique_ptr<RayBackend>(std::string* whyNot)> make;
};
// Test names and failure messages show the backend, not the parameter's bytes.
void PrintTo(const BackendKind& kind, std::ostream* os) {
  *os << kind.name;
}

std::unique_ptr<RayBackend> makeEmbree(int threads, EmbreeTraceMode mode, std::string* whyNot) {
  auto backend = EmbreeRayBackend::create(threads);
  if (!backend) {
    *whyNot = backend.status().message();
    return nullptr;
  }
  backend.value()->setTraceMode(mode);
  return std::move(backend).value();
}

#if CINETRACK_HAS_VULKAN
std::unique_ptr<RayBackend> makeVulkan(std::shared_ptr<VulkanContext> context,
                                       std::string* whyNot) {
  if (!context) return nullptr;
  auto backend = VulkanRayBackend::create(std::move(context));
  if (!backend) {
    *whyNot = backend.status().message();
    return nullptr;
  }
  return std::move(backend).value();
}

// A device of its own whose device-local buffers are never mapped, created once.
std::shared_ptr<VulkanContext> stagingVulkanContext(std::string* whyNot) {
  if (!testVulkanContext(whyNot)) return nullptr;
  static const auto context = [] {
    VulkanContextOptions options;
    options.acceptCpuDevice = true;
    options.forceStagingUploads = true;
    return VulkanContext::create(options);
  }();
  if (!context) *whyNot = context.status().message();
  return context ? context.value() : nullptr;
}
#endif

std::vector<BackendKind> allBackends() {
  return {
    {"EmbreePackets",
     [](std::string* whyNot) { return makeEmbree(0, EmbreeTraceMode::Packets16, whyNot); }},
        {"EmbreePacketsOneThread",
         [](std::string* whyNot) { return makeEmbree(1, EmbreeTraceMode::Packets16, whyNot); }},
        {"EmbreeSingleRays",
         [](std::string* whyNot) { return makeEmbree(2, EmbreeTraceMode::SingleRays, whyNot); }},
        {"BruteForce",
         [](std::string*) -> std::unique_ptr<RayBackend> {
           return std::make_unique<BruteForceRayBackend>();
         }},
#if CINETRACK_HAS_VULKAN
        {"Vulkan",
         [](std::string* whyNot) {
           std::string reason;
           auto backend = makeVulkan(testVulkanContext(&reason), &reason);
           if (!backend)
             *whyNot = "no Vulkan ray-tracing device (" + reason +
                       "); install mesa-vulkan-drivers >= 24.1 for lavapipe";
           return backend;
         }},
        {"VulkanStaging", [](std::string* whyNot) {
           std::string reason;
           auto backend = makeVulkan(stagingVulkanContext(&reason), &reason);
           if (!backend)
             *whyNot = "no Vulkan ray-tracing device (" + reason +
                       "); install mesa-vulkan-drivers >= 24.1 for lavapipe";
           return backend;
         }},
#endif
  };
}

class PlainCases : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    std::string whyNot;
    auto backend = GetParam().make(&whyNot);
    if (!backend && GetParam().name.rfind("Vulkan", 0) == 0) GTEST_SKIP() << whyNot;
    ASSERT_NE(backend, nullptr) << "backend could not be created: " << whyNot;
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
    EXPECT_EQ(classifyOne(rays(), Vec3(3, 3, -5), Vec3(3, 3, 5)), RayClass::Visible)
        << "beside the box";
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

// Mirrors along one axis and all three, under non-uniform scale, dynamic.
TEST_P(PlainCases, MirrorsAlongAnyAxesKeepTheOutsideOutside) {
  for (const Vec3& mirror : {Vec3(-1, 1, 1), Vec3(1, 1, -1), Vec3(-1, -1, -1)}) {
    const Mat3 scaled = Vec3(1.5 * mirror.x(), 0.5 * mirror.y(), 2.0 * mirror.z()).asDiagonal();
    const InstanceId id =
        addInstance(*scene_, box_, linearAt(scaled, Vec3::Zero()), kInstanceDynamic);
    commit(*scene_);
    EXPECT_EQ(classifyOne(rays(), Vec3(0.3, 0.2, -6), Vec3(0.3, 0.2, 6)), RayClass::Occluded)
        << mirror.transpose();
    EXPECT_EQ(classifyOne(rays(), Vec3(0.3, 0.2, 0.1), Vec3(0.3, 0.2, 6)), RayClass::Collided)
        << mirror.transpose();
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

}  // namespace
}  // namespace cinetrack::test
