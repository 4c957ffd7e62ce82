// SPDX-License-Identifier: MIT
// The player's orbit input on the Vulkan evaluator: a tracker run through the toy maze
// mirrored on Embree and Vulkan, with a stick turning the camera right and then left
// (sdk/tracker/OrbitInput.h), recorded on the CPU evaluator and replayed plan by plan on
// the GPU. The plans made while the player steers aim at the request as their first goal
// viewpoint; in them, as in every plan, the GPU chooses the CPU's track (the bound of
// docs/DESIGN.md#parity, as the replay of the same maze without input has it).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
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

constexpr double kMinIdenticalShare = 0.995;
constexpr double kFrameDt = 1.0 / 30.0;

// The stick's yaw rate (rad/s) at time t: right for a second, left for a second, then
// released, in each 4-second period.
double stickAt(double t) {
  const double phase = std::fmod(t, 4.0);
  if (phase < 1.0) return 1.5;
  if (phase < 2.0) return -1.5;
  return 0.0;
}

TEST(VulkanOrbitReplay, PlansAimingAtThePlayersRequestChooseTheCpuTrackOnTheGpu) {
  std::string whyNot;
  std::shared_ptr<VulkanContext> context = testVulkanContext(&whyNot);
  if (!context) GTEST_SKIP() << "no Vulkan ray-tracing device: " << whyNot;
  auto loaded = loadMirroredScene("toy_maze.json", context);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();

  PlannerConfig config = replayRunConfig();
  config.orbit.recenterIdleS = 0.5;
  const std::vector<Vec3>& path = loaded.value().waypoints;
  ASSERT_GT(path.size(), 3u);
  const ScriptedTarget target(std::vector<Vec3>(path.begin(), path.begin() + 4), 1.5);

  auto recorder = std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
  auto created = Tracker::create(*loaded.value().scene, config, recorder);
  ASSERT_TRUE(created) << created.status().message();
  Tracker& tracker = *created.value();
  ASSERT_TRUE(tracker.reset(target.stateAt(0), nullptr));
  size_t steeredPlans = 0;
  uint64_t lastPlans = 0;
  CameraPose pose;
  const int frames = static_cast<int>(target.duration() / kFrameDt);
  for (int f = 1; f <= frames; ++f) {
    const double t = f * kFrameDt;
    ASSERT_TRUE(tracker.setLookInput(LookInput{LookMode::Rate, stickAt(t), 0, 0}));
    ASSERT_TRUE(tracker.update(kFrameDt, target.stateAt(t), pose));
    const auto plan = tracker.currentPlan();
    if (plan && tracker.stats().plans != lastPlans &&
        plan->goal.viewpoints.size() == tracker.viewpoints().size() + 1)
      ++steeredPlans;
    lastPlans = tracker.stats().plans;
  }
  const std::vector<RecordedPlan> plans = recorder->plans();
  ASSERT_GE(plans.size(), 60u);
  EXPECT_GE(steeredPlans, 20u) << "the player's request must be the goal of many plans";

  VulkanTrackEvaluator gpu;
  auto replayed = replay(plans, gpu, MirroredRaySnapshot::selectSecondary);
  ASSERT_TRUE(replayed.isOk()) << replayed.status().message();
  const ChoiceComparison c = compareChoices(plans, replayed.value());
  std::printf(
      "orbit replay: %zu plans (%zu aiming at the request), %zu identical choices "
      "(%.1f %%), worst excess %.2e at plan %zu\n",
      c.plans, steeredPlans, c.identicalChoices, 100 * c.identicalShare(), c.worstExcess,
      c.worstPlan);
  EXPECT_TRUE(c.sizesMatch);
  EXPECT_EQ(c.unjudgedChoices, 0u);
  EXPECT_LE(c.worstExcess, kChoiceCostTolerance) << "plan " << c.worstPlan;
  EXPECT_GE(c.identicalShare(), kMinIdenticalShare);
}

#else

TEST(VulkanOrbitReplay, PlansAimingAtThePlayersRequestChooseTheCpuTrackOnTheGpu) {
  GTEST_SKIP() << "built without the Vulkan backend or the samples' scene loader";
}

#endif

}  // namespace
}  // namespace cinetrack::test
