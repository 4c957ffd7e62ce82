// SPDX-License-Identifier: MIT
// The Vulkan backend's whole life under the Khronos validation layer: context, bottom-
// and top-level builds, refit, classification (split and whole), the staging path and
// destruction must raise no validation error. New GPU code adds its own test the same
// way: createValidatedVulkanContext(), run the work, expectNoValidationErrors().

#include <gtest/gtest.h>

#if CINETRACK_HAS_VULKAN

#include <vector>

#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "sdk/scene/Scene.h"
#include "tests/support/RandomScenes.h"
#include "tests/support/VulkanTestContext.h"

namespace cinetrack::test {
namespace {

void expectNoValidationErrors(const ValidatedVulkanContext& validated) {
  EXPECT_EQ(validated.context->validationErrorCount(), 0u);
  for (const std::string& e : validated.log->errors()) ADD_FAILURE() << "validation error: " << e;
  for (const std::string& w : validated.log->warnings())
    std::printf("[validation warning] %s\n", w.c_str());
}

void runTheBackend(const std::shared_ptr<VulkanContext>& context) {
  auto created = VulkanRayBackend::create(context);
  ASSERT_TRUE(created.isOk()) << created.status().message();
  VulkanRayBackend* backend = created.value().get();
  Scene scene(std::move(created).value());
  ASSERT_TRUE(scene.commit().isOk());  // empty top level

  const Shape shapes[] = {Shape::box(Vec3(0.5, 0.5, 0.5)), Shape::sphere(0.6, 10, 6),
                          Shape::torus(0.7, 0.25, 12, 6)};
  std::vector<MeshId> meshes;
  for (const Shape& s : shapes) {
    const MeshData& m = *s.mesh;
    auto id =
        scene.addMesh(m.positions.data(), m.vertexCount(), m.indices.data(), m.triangleCount());
    ASSERT_TRUE(id.isOk()) << id.status().message();
    meshes.push_back(id.value());
  }
  Pcg32 rng(5);
  std::vector<InstanceId> instances;
  std::vector<PlacedShape> placed;
  for (int i = 0; i < 12; ++i) {
    const size_t k = rng.next() % meshes.size();
    const Mat4 m =
        randomAffine(rng, uniformInBox(rng, Vec3::Constant(-4), Vec3::Constant(4)), 0.5, 1.5, 0.3);
    auto id = scene.addInstance(meshes[k], m, i % 2 ? uint32_t(kInstanceDynamic) : 0u);
    ASSERT_TRUE(id.isOk());
    instances.push_back(id.value());
    placed.push_back({&shapes[k], m});
  }
  ASSERT_TRUE(scene.commit().isOk());
  const auto rays = randomRays(rng, 3000, Vec3::Constant(-5), Vec3::Constant(5), placed, 0.3);
  std::vector<RayClass> classes(rays.size());
  scene.snapshot()->rays->classify(rays.data(), rays.size(), 1e-4f, classes.data());

  // Moving the dynamic instances alone refits the top level; moving a static one (below)
  // bakes the static occluders again.
  for (size_t i = 1; i < instances.size(); i += 2)
    ASSERT_TRUE(scene
                    .setTransform(
                        instances[i],
                        randomAffine(rng, uniformInBox(rng, Vec3::Constant(-4), Vec3::Constant(4)),
                                     0.5, 1.5, 0.3))
                    .isOk());
  ASSERT_TRUE(scene.commit().isOk());
  EXPECT_EQ(backend->topLevelRefitCount(), 1u);
  backend->setMaxRaysPerLaunchForTesting(1000);
  ASSERT_TRUE(scene.removeInstance(instances[1]).isOk());
  ASSERT_TRUE(scene.setTransform(instances[0], Mat4::Identity()).isOk());
  ASSERT_TRUE(scene.commit().isOk());
  EXPECT_EQ(backend->staticBuildCount(), 2u);
  const auto& snapshot = dynamic_cast<const VulkanRaySnapshot&>(scene.snapshot()->rays->traced());
  EXPECT_TRUE(snapshot.classifyChecked(rays.data(), rays.size(), 1e-4f, classes.data()).isOk());
}

TEST(VulkanValidation, RayBackendRunsCleanUnderTheValidationLayer) {
  ValidatedVulkanContext validated = createValidatedVulkanContext();
  if (!validated.context) GTEST_SKIP() << "no validated Vulkan context: " << validated.whyNot;
  runTheBackend(validated.context);
  expectNoValidationErrors(validated);
}

TEST(VulkanValidation, StagingPathRunsCleanUnderTheValidationLayer) {
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  options.enableValidation = true;
  options.forceStagingUploads = true;
  options.suppressedMessageIds = validationSuppressions();
  auto log = std::make_shared<ValidationLog>();
  options.onValidationMessage = [log](const VulkanValidationMessage& m) { log->add(m); };
  auto context = VulkanContext::create(options);
  if (!context) GTEST_SKIP() << "no validated Vulkan context: " << context.status().message();
  runTheBackend(context.value());
  expectNoValidationErrors({context.value(), log, ""});
}

// The counter must see a real error, or a clean run would prove nothing.
TEST(VulkanValidation, TheMessengerCountsErrors) {
  ValidatedVulkanContext validated = createValidatedVulkanContext();
  if (!validated.context) GTEST_SKIP() << "no validated Vulkan context: " << validated.whyNot;
  VulkanContext& ctx = *validated.context;
  // A buffer with no usage at all is invalid (VUID-VkBufferCreateInfo-usage-requiredbitmask).
  auto info = vulkanStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = 16;
  info.usage = 0;
  VkBuffer buffer = VK_NULL_HANDLE;
  if (ctx.fn().vkCreateBuffer(ctx.device(), &info, nullptr, &buffer) == VK_SUCCESS && buffer)
    ctx.fn().vkDestroyBuffer(ctx.device(), buffer, nullptr);
  EXPECT_GE(ctx.validationErrorCount(), 1u);
  EXPECT_FALSE(validated.log->errors().empty());
}

}  // namespace
}  // namespace cinetrack::test

#else

TEST(VulkanValidation, NeedsTheVulkanBackend) {
  GTEST_SKIP() << "built without the Vulkan backend (CINETRACK_WITH_VULKAN=OFF)";
}

#endif
