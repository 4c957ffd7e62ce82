// A whole tracker run compared the way SPEC section 6 asks: recorded on the CPU
// evaluator (async off, exhaustive) through the toy maze mirrored on Embree and Vulkan,
// then replayed plan by plan through the GPU evaluator on the same requests and the
// Vulkan side of the same snapshots. In every plan the GPU's choice, scored by the
// CPU's costs, is within 2e-3 of the CPU's minimum, and it is the same track in at least
// 99 % of the plans.

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "tests/parity/VulkanEvaluatorFixtures.h"
#include "tests/support/MirroredRayBackend.h"
#include "tests/support/RecordingTrackEvaluator.h"
#include "tests/support/TrackerHarness.h"
#include "tests/support/VulkanTestContext.h"

#if CINETRACK_VULKAN_PARITY_TESTS
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"
#endif

namespace cinetrack::test {
namespace {

#if CINETRACK_VULKAN_PARITY_TESTS

TEST(VulkanEvaluatorReplay, RecordedCpuRunThroughTheToyMazeReplaysOnTheGpu) {
  std::string whyNot;
  std::shared_ptr<VulkanContext> context = testVulkanContext(&whyNot);
  if (!context) GTEST_SKIP() << "no Vulkan ray-tracing device: " << whyNot;
  auto loaded = loadMirroredScene("toy_maze.json", context);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();

  PlannerConfig config = fastTestConfig();  // async off, constant-velocity prediction
  config.tracks = 300;
  config.steps = 10;
  config.targetSamples = 8;
  config.evaluation = EvaluationMode::Exhaustive;
  // The first corridors, their two sharp turns and the start of the third.
  const std::vector<Vec3>& path = loaded.value().waypoints;
  ASSERT_GE(path.size(), 4u);
  const ScriptedTarget target({path[0], path[1], path[2], path[3]}, 1.5);

  auto recorder = std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
  runTracker(*loaded.value().scene, config, target, 1.0 / 30.0, false, recorder);
  const std::vector<RecordedPlan> plans = recorder->plans();
  ASSERT_GE(plans.size(), 60u);

  VulkanTrackEvaluator gpu;
  auto replayed = replay(plans, gpu, MirroredRaySnapshot::selectSecondary);
  ASSERT_TRUE(replayed.isOk()) << replayed.status().message();
  EXPECT_EQ(gpu.preparationCount(), 1u);

  const ChoiceComparison c = compareChoices(plans, replayed.value());
  std::printf("replay: %zu plans, %zu identical choices (%.1f %%), worst excess %.2e at plan %zu\n",
              c.plans, c.identicalChoices, 100 * c.identicalShare(), c.worstExcess, c.worstPlan);
  EXPECT_TRUE(c.sizesMatch);
  EXPECT_EQ(c.unjudgedChoices, 0u);
  EXPECT_LE(c.worstExcess, kChoiceCostTolerance) << "plan " << c.worstPlan;
  EXPECT_GE(c.identicalShare(), kMinIdenticalChoiceShare);
}

#else

TEST(VulkanEvaluatorReplay, RecordedCpuRunThroughTheToyMazeReplaysOnTheGpu) {
  GTEST_SKIP() << "built without the Vulkan backend or the samples' scene loader";
}

#endif

}  // namespace
}  // namespace cinetrack::test
