// SPDX-License-Identifier: MIT
// What only the Vulkan ray backend does: top-level refits and rebuilds, the splitting of
// large batches, the staging path, device loss, and the device choice. The plain cases
// every backend answers alike (Vulkan included, with and without staging) are in
// ray_backend_plain_cases_test.cpp. Every test skips with the reason when no Vulkan
// ray-tracing device exists.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#if CINETRACK_HAS_VULKAN

#include <string>
#include <thread>
#include <vector>

#include "backends/vulkan_rt/EmbeddedShaders.h"
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/Shapes.h"
#include "tests/support/VulkanTestContext.h"

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = kPlainCaseEpsilon;
// Off the faces' diagonals, so no answer depends on which of two triangles is hit.
const Vec3 kThroughFace(0.3, 0.2, 0.0);

// A Scene over a Vulkan backend on the given context, with one 2 m box mesh.
struct VulkanScene {
  explicit VulkanScene(std::shared_ptr<VulkanContext> context) {
    auto created = VulkanRayBackend::create(std::move(context));
    EXPECT_TRUE(created.isOk()) << created.status().message();
    if (!created) return;
    backend = created.value().get();
    scene = std::make_unique<Scene>(std::move(created).value());
    const MeshData box = makeBox(Vec3(1, 1, 1));
    auto id = scene->addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                             box.triangleCount());
    EXPECT_TRUE(id.isOk()) << id.status().message();
    if (id) boxMesh = id.value();
  }
  InstanceId add(const Mat4& transform, uint32_t flags = 0) {
    auto id = scene->addInstance(boxMesh, transform, flags);
    EXPECT_TRUE(id.isOk()) << id.status().message();
    return id.isOk() ? id.value() : kInvalidId;
  }
  void commit() {
    const Status s = scene->commit();
    EXPECT_TRUE(s.isOk()) << s.message();
  }
  const RaySnapshot& rays() const { return *scene->snapshot()->rays; }

  VulkanRayBackend* backend = nullptr;
  std::unique_ptr<Scene> scene;
  MeshId boxMesh = kInvalidId;
};

// The plain cases through staging are PlainCases/VulkanStaging; here the buffer itself.
TEST(VulkanRayBackend, DeviceLocalBufferRoundTripsThroughStaging) {
  CINETRACK_SKIP_WITHOUT_VULKAN(shared);
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  options.forceStagingUploads = true;
  auto context = VulkanContext::create(options);
  ASSERT_TRUE(context.isOk()) << context.status().message();
  ASSERT_TRUE(context.value()->stagingForced());

  auto buffer =
      VulkanBuffer::create(context.value(), 64, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
  ASSERT_TRUE(buffer.isOk()) << buffer.status().message();
  EXPECT_EQ(buffer.value()->map(), nullptr);
  std::vector<uint32_t> in(16), out(16, 0);
  for (uint32_t i = 0; i < 16; ++i) in[i] = 1000 + i;
  ASSERT_TRUE(buffer.value()->upload(in.data(), 64).isOk());
  ASSERT_TRUE(buffer.value()->download(out.data(), 64).isOk());
  EXPECT_EQ(in, out);
}

// No occluding instance: an empty top level, and the rays never reach the GPU.
TEST(VulkanRayBackend, OnlyNotOccludingInstancesLeaveTheTopLevelEmpty) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  VulkanScene s(context);
  ASSERT_NE(s.scene, nullptr);
  s.add(Mat4::Identity(), kInstanceNotOccluder);
  s.commit();
  EXPECT_EQ(classifyOne(s.rays(), kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
            RayClass::Visible);
  EXPECT_EQ(dynamic_cast<const VulkanRaySnapshot&>(s.rays().traced()).instanceCount(), 0u);
}

TEST(VulkanRayBackend, MovesAndRemovalsShowAfterCommitAndOldSnapshotsStay) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  VulkanScene s(context);
  ASSERT_NE(s.scene, nullptr);
  const InstanceId id = s.add(Mat4::Identity(), kInstanceDynamic);
  const InstanceId other = s.add(translation(Vec3(10, 0, 0)), 0);
  s.commit();
  const RaySnapshotPtr before = s.scene->snapshot()->rays;
  const uint64_t builds = s.backend->topLevelBuildCount();

  // Only transforms change: the top level is refitted, and the ray now misses the box.
  ASSERT_TRUE(s.scene->setTransform(id, translation(Vec3(0, 5, 0))).isOk());
  EXPECT_EQ(classifyOne(s.rays(), kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
            RayClass::Occluded)
      << "an edit must not show before commit";
  s.commit();
  EXPECT_EQ(s.backend->topLevelBuildCount(), builds);
  EXPECT_EQ(s.backend->topLevelRefitCount(), 1u);
  EXPECT_EQ(classifyOne(s.rays(), kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
            RayClass::Visible);
  EXPECT_EQ(classifyOne(s.rays(), Vec3(0.3, 5.2, -5), Vec3(0.3, 5.2, 5)), RayClass::Occluded);
  // The snapshot from before the move still answers for its own world.
  EXPECT_EQ(classifyOne(*before, kThroughFace + Vec3(0, 0, -5), kThroughFace + Vec3(0, 0, 5)),
            RayClass::Occluded);

  // A removal changes the instance set: a full build.
  ASSERT_TRUE(s.scene->removeInstance(id).isOk());
  s.commit();
  EXPECT_EQ(s.backend->topLevelBuildCount(), builds + 1);
  EXPECT_EQ(classifyOne(s.rays(), Vec3(0.3, 5.2, -5), Vec3(0.3, 5.2, 5)), RayClass::Visible);
  EXPECT_EQ(classifyOne(s.rays(), Vec3(10.3, 0.2, -5), Vec3(10.3, 0.2, 5)), RayClass::Occluded);
  ASSERT_TRUE(s.scene->removeInstance(other).isOk());
  ASSERT_TRUE(s.scene->removeMesh(s.boxMesh).isOk());
  s.commit();
  EXPECT_EQ(classifyOne(s.rays(), Vec3(10.3, 0.2, -5), Vec3(10.3, 0.2, 5)), RayClass::Visible);
  EXPECT_EQ(classifyOne(*before, Vec3(10.3, 0.2, -5), Vec3(10.3, 0.2, 5)), RayClass::Occluded);
}

// A moving box flush against a static one: a ray from inside the mover into the static
// box leaves the mover where it enters the other, a tie (Collided). The shaders trace
// the tie window behind the static (tie-free) face only inside the movers' bounds, one
// by one up to 64 movers and everywhere beyond; both must find the way out.
TEST(VulkanRayBackend, TheMoversTieWindowHoldsWithFewAndManyMovers) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  for (int movers : {1, 70}) {
    SCOPED_TRACE(std::to_string(movers) + " movers");
    VulkanScene s(context);
    ASSERT_NE(s.scene, nullptr);
    s.add(translation(Vec3(2, 0, 0)));                    // static, x in [1, 3]
    s.add(translation(Vec3(0, 0, 0)), kInstanceDynamic);  // moving, x in [-1, 1]
    for (int i = 1; i < movers; ++i)
      s.add(translation(Vec3(-10.0 * i, 20, 0)), kInstanceDynamic);  // far away
    s.commit();
    EXPECT_EQ(s.backend->staticTieFreeTriangleCount(), 12u);
    std::vector<RayQuery> rays;
    for (double y : {-0.6, -0.1, 0.35, 0.7})
      for (double z : {-0.55, 0.15, 0.6})
        rays.push_back(ray(Vec3(0.2, y, z), Vec3(2.2, y + 0.05, z)));
    std::vector<RayClass> classes(rays.size());
    s.rays().classify(rays.data(), rays.size(), kEpsilon, classes.data());
    for (size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(classes[i], RayClass::Collided) << i;
    // From outside both, the static box's face occludes.
    EXPECT_EQ(classifyOne(s.rays(), Vec3(2.3, 0.2, -5), Vec3(2.3, 0.2, 5)), RayClass::Occluded);
  }
}

// The same tie on a rotated, unevenly scaled mover away from the origin: its bounds must
// hold it where its transform puts it, or the window behind the static face is skipped.
// The static box shares the mover's frame, flush against its +x face.
TEST(VulkanRayBackend, TheMoversTieWindowHoldsForARotatedScaledMover) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  Eigen::Affine3d frame = Eigen::Affine3d::Identity();
  frame.translate(Vec3(3, -1, 2))
      .rotate(Eigen::AngleAxisd(0.7, Vec3(0.3, 1, -0.4).normalized()))
      .scale(Vec3(0.5, 2.0, 1.5));
  const Mat4 mover = frame.matrix();
  const Mat4 wall = mover * translation(Vec3(2, 0, 0));
  VulkanScene s(context);
  ASSERT_NE(s.scene, nullptr);
  s.add(wall);
  s.add(mover, kInstanceDynamic);
  s.commit();
  std::vector<RayQuery> rays;
  for (double y : {-0.6, -0.1, 0.35, 0.7})
    for (double z : {-0.55, 0.15, 0.6})
      rays.push_back(ray(transformPoint(mover, Vec3(0.2, y, z)),
                         transformPoint(mover, Vec3(2.2, y + 0.05, z))));
  std::vector<RayClass> classes(rays.size());
  s.rays().classify(rays.data(), rays.size(), kEpsilon, classes.data());
  for (size_t i = 0; i < rays.size(); ++i) EXPECT_EQ(classes[i], RayClass::Collided) << i;
  EXPECT_EQ(classifyOne(s.rays(), transformPoint(mover, Vec3(2.3, 0.2, -5)),
                        transformPoint(mover, Vec3(2.3, 0.2, 5))),
            RayClass::Occluded);
}

// Batches beyond one launch are split; the answers do not depend on where.
TEST(VulkanRayBackend, SplitBatchesGiveTheSameClassesFromManyThreads) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  VulkanScene whole(context), split(context);
  ASSERT_NE(whole.scene, nullptr);
  ASSERT_NE(split.scene, nullptr);
  split.backend->setMaxRaysPerLaunchForTesting(777);
  Pcg32 rng(11);
  std::vector<PlacedShape> none;
  for (int i = 0; i < 20; ++i) {
    const Mat4 m =
        randomAffine(rng, uniformInBox(rng, Vec3::Constant(-5), Vec3::Constant(5)), 0.4, 1.5, 0.3);
    whole.add(m);
    split.add(m);
  }
  whole.commit();
  split.commit();
  const auto queries = randomRays(rng, 10000, Vec3::Constant(-6), Vec3::Constant(6), none, 0.0);
  std::vector<RayClass> expected(queries.size());
  whole.rays().classify(queries.data(), queries.size(), kEpsilon, expected.data());
  size_t hits = 0;
  for (RayClass c : expected) hits += c != RayClass::Visible;
  EXPECT_GT(hits, queries.size() / 10) << "the scene should block a good share of rays";

  std::vector<std::vector<RayClass>> got(4, std::vector<RayClass>(queries.size()));
  std::vector<std::thread> threads;
  for (auto& out : got)
    threads.emplace_back([&, o = &out] {
      split.rays().classify(queries.data(), queries.size(), kEpsilon, o->data());
    });
  for (auto& t : threads) t.join();
  for (const auto& out : got) EXPECT_TRUE(out == expected);
}

TEST(VulkanRayBackend, DeviceLossIsAStatusNotACrash) {
  CINETRACK_SKIP_WITHOUT_VULKAN(shared);
  // A context of its own: the loss must not reach the other tests' device.
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  auto context = VulkanContext::create(options);
  ASSERT_TRUE(context.isOk()) << context.status().message();
  {
    VulkanScene s(context.value());
    ASSERT_NE(s.scene, nullptr);
    s.add(Mat4::Identity());
    s.commit();
    const RaySnapshotPtr snapshot = s.scene->snapshot()->rays;
    const auto& vulkanSnapshot = dynamic_cast<const VulkanRaySnapshot&>(snapshot->traced());

    context.value()->injectDeviceLossForTesting();
    EXPECT_TRUE(context.value()->isDeviceLost());
    const RayQuery q = ray(Vec3(3, 3, -5), Vec3(3, 3, 5));
    RayClass c = RayClass::Visible;
    const Status classified = vulkanSnapshot.classifyChecked(&q, 1, kEpsilon, &c);
    EXPECT_EQ(classified.code(), StatusCode::DeviceLost) << classified.message();
    EXPECT_NE(classified.message().find("lost"), std::string::npos) << classified.message();
    // Through the plain interface the answer is the conservative one.
    snapshot->classify(&q, 1, kEpsilon, &c);
    EXPECT_EQ(c, RayClass::Occluded);

    s.add(translation(Vec3(4, 0, 0)));
    const Status committed = s.scene->commit();
    EXPECT_EQ(committed.code(), StatusCode::DeviceLost) << committed.message();
    const MeshData box = makeBox(Vec3(1, 1, 1));
    auto mesh = s.scene->addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                                 box.triangleCount());
    EXPECT_EQ(mesh.status().code(), StatusCode::DeviceLost);
    EXPECT_EQ(VulkanRayBackend::create(context.value()).status().code(), StatusCode::DeviceLost);
  }
  // Everything of the lost device is destroyed cleanly, the context last.
  EXPECT_EQ(context.value().use_count(), 1);
}

TEST(VulkanContext, NoLoaderIsBackendUnavailable) {
  VulkanContextOptions options;
  options.loaderLibrary = "libcinetrack-test-no-such-vulkan.so.1";
  auto context = VulkanContext::create(options);
  ASSERT_FALSE(context.isOk());
  EXPECT_EQ(context.status().code(), StatusCode::BackendUnavailable);
  EXPECT_NE(context.status().message().find("loader"), std::string::npos)
      << context.status().message();
  auto devices = VulkanContext::probeDevices(options.loaderLibrary);
  EXPECT_EQ(devices.status().code(), StatusCode::BackendUnavailable);
}

TEST(VulkanContext, ChoosesARayTracingDeviceAndSaysWhichAndCpuOnlyWhenAccepted) {
  CINETRACK_SKIP_WITHOUT_VULKAN(context);
  EXPECT_NE(context->describe().find(context->deviceName()), std::string::npos);
  EXPECT_GE(context->apiVersion(), VK_API_VERSION_1_2);
  EXPECT_GT(context->rayTracingProperties().shaderGroupHandleSize, 0u);
  auto devices = VulkanContext::probeDevices();
  ASSERT_TRUE(devices.isOk()) << devices.status().message();
  bool hardware = false;
  for (const VulkanDeviceInfo& d : devices.value()) hardware |= d.supportsRayTracing && !d.isCpu();
  VulkanContextOptions options;  // CPU devices refused
  auto gpuOnly = VulkanContext::create(options);
  EXPECT_EQ(gpuOnly.isOk(), hardware) << gpuOnly.status().message();
  if (gpuOnly) {
    EXPECT_FALSE(gpuOnly.value()->isCpuDevice());
  } else {
    EXPECT_EQ(gpuOnly.status().code(), StatusCode::BackendUnavailable);
    EXPECT_NE(gpuOnly.status().message().find("CPU"), std::string::npos)
        << gpuOnly.status().message();
  }
}

TEST(VulkanContext, EveryShaderIsEmbeddedAsSpirv) {
  ASSERT_GE(embeddedShaderCount(), 3u);
  for (const char* name : {"classify.rgen", "evaluate_tracks.rgen", "track_costs.comp"})
    EXPECT_NE(findEmbeddedShader(name), nullptr) << name;
  EXPECT_EQ(findEmbeddedShader("no-such.rgen"), nullptr);
  for (size_t i = 0; i < embeddedShaderCount(); ++i) {
    const EmbeddedShader& shader = embeddedShader(i);
    ASSERT_GT(shader.wordCount, 5u) << shader.name;
    EXPECT_EQ(shader.words[0], 0x07230203u)
        << shader.name << " does not start with the SPIR-V magic";
  }
}

}  // namespace
}  // namespace cinetrack::test

#else

TEST(VulkanRayBackend, NeedsTheVulkanBackend) {
  GTEST_SKIP() << "built without the Vulkan backend (CINETRACK_WITH_VULKAN=OFF)";
}

#endif
