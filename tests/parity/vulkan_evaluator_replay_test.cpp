// SPDX-License-Identifier: MIT
// A whole tracker run compared the way docs/DESIGN.md#parity asks: recorded on the CPU
// evaluator (async off, exhaustive) through the toy maze mirrored on Embree and Vulkan,
// then replayed plan by plan through the GPU evaluator on the same requests and the
// Vulkan side of the same snapshots; the same on the modular kit. In every plan the GPU's
// choice, scored by the CPU's costs, is within 2e-3 of the CPU's minimum, and it is the
// same track in at least 99.5 % of the plans.

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/planner/Planner.h"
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

// Level geometry replays must choose the same track in at least this share of plans,
// stricter than the bound of docs/DESIGN.md#parity: the scenes are traced as shipped, and the tie
// rule leaves only degenerate rays to differ.
constexpr double kMinIdenticalShareOnLevels = 0.995;

// The planner's five cheapest tracks for debug drawing (cheapestTracks, PlanResult::
// bestTracks) come from either evaluator's costs alike: five, ascending, the first the
// evaluator's own choice; and the GPU's five are the CPU's in as many plans as its choice
// must be.
void expectFiveCheapestOnBoth(const std::vector<RecordedPlan>& plans,
                              const std::vector<EvaluationResult>& gpu) {
  ASSERT_EQ(plans.size(), gpu.size());
  size_t sameFive = 0;
  for (size_t p = 0; p < plans.size(); ++p) {
    const std::vector<size_t> cpuFive = cheapestTracks(plans[p].result, kRankedTracks);
    const std::vector<size_t> gpuFive = cheapestTracks(gpu[p], kRankedTracks);
    ASSERT_EQ(gpuFive.size(), kRankedTracks) << "plan " << p;
    EXPECT_EQ(gpuFive[0], gpu[p].bestTrack) << "plan " << p;
    EXPECT_EQ(cpuFive[0], plans[p].result.bestTrack) << "plan " << p;
    for (size_t r = 1; r < gpuFive.size(); ++r)
      EXPECT_LE(gpu[p].costs[gpuFive[r - 1]].total, gpu[p].costs[gpuFive[r]].total);
    sameFive += cpuFive == gpuFive;
  }
  std::printf("five cheapest: the same five in %zu of %zu plans\n", sameFive, plans.size());
  EXPECT_GE(static_cast<double>(sameFive), kMinIdenticalShareOnLevels * plans.size());
}

// Records a run along the first `legs` + 1 waypoints of the scene's path on the CPU
// evaluator and replays it on the GPU.
void recordAndReplay(const char* file, size_t legs) {
  std::string whyNot;
  std::shared_ptr<VulkanContext> context = testVulkanContext(&whyNot);
  if (!context) GTEST_SKIP() << "no Vulkan ray-tracing device: " << whyNot;
  auto loaded = loadMirroredScene(file, context);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();

  const PlannerConfig config = replayRunConfig();
  const std::vector<Vec3>& path = loaded.value().waypoints;
  ASSERT_GT(path.size(), legs);
  const ScriptedTarget target(std::vector<Vec3>(path.begin(), path.begin() + legs + 1), 1.5);

  auto recorder = std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
  runTracker(*loaded.value().scene, config, target, 1.0 / 30.0, false, recorder);
  const std::vector<RecordedPlan> plans = recorder->plans();
  ASSERT_GE(plans.size(), 60u);

  VulkanTrackEvaluator gpu;
  auto replayed = replay(plans, gpu, MirroredRaySnapshot::selectSecondary);
  ASSERT_TRUE(replayed.isOk()) << replayed.status().message();
  EXPECT_EQ(gpu.preparationCount(), 1u);

  const ChoiceComparison c = compareChoices(plans, replayed.value());
  std::printf(
      "replay %s: %zu plans, %zu identical choices (%.1f %%), worst excess %.2e at plan %zu\n",
      file, c.plans, c.identicalChoices, 100 * c.identicalShare(), c.worstExcess, c.worstPlan);
  EXPECT_TRUE(c.sizesMatch);
  EXPECT_EQ(c.unjudgedChoices, 0u);
  EXPECT_LE(c.worstExcess, kChoiceCostTolerance) << "plan " << c.worstPlan;
  EXPECT_GE(c.identicalShare(), kMinIdenticalShareOnLevels);
  expectFiveCheapestOnBoth(plans, replayed.value());
}

// The first corridors, their two sharp turns and the start of the third. The path runs
// along wall faces (corridor_left_1's at z = -15.55), so goal viewpoints land exactly on
// a face: the tie rule's start offset makes both evaluators' roundings of such a point
// one answer.
TEST(VulkanEvaluatorReplay, RecordedCpuRunThroughTheToyMazeReplaysOnTheGpu) {
  recordAndReplay("toy_maze.json", 3);
}

// Down the corridor of wall modules, into the room past the crates and along the stairs.
TEST(VulkanEvaluatorReplay, RecordedCpuRunThroughTheModularKitReplaysOnTheGpu) {
  recordAndReplay("modular_kit.json", 5);
}

#else

TEST(VulkanEvaluatorReplay, RecordedCpuRunThroughTheToyMazeReplaysOnTheGpu) {
  GTEST_SKIP() << "built without the Vulkan backend or the samples' scene loader";
}

TEST(VulkanEvaluatorReplay, RecordedCpuRunThroughTheModularKitReplaysOnTheGpu) {
  GTEST_SKIP() << "built without the Vulkan backend or the samples' scene loader";
}

#endif

}  // namespace
}  // namespace cinetrack::test
