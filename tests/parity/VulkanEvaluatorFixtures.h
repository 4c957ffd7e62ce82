/* SPDX-License-Identifier: MIT */
#pragma once
// What the Vulkan track-evaluator parity tests share: a private Vulkan context, a shipped
// scene file loaded into a Scene mirrored on Embree and Vulkan, the configuration of the
// recorded runs the GPU replays, and evaluation requests built the way the planner builds
// them.

#include <memory>
#include <string>
#include <vector>

#if CINETRACK_HAS_VULKAN && defined(CINETRACK_SAMPLE_SCENES_DIR)
#define CINETRACK_VULKAN_PARITY_TESTS 1
#include "backends/vulkan_rt/VulkanContext.h"
#endif
#include "sdk/config/PlannerConfig.h"
#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracks/TrackSet.h"
#include "tests/support/BruteForceRayBackend.h"

namespace cinetrack::test {

#if CINETRACK_VULKAN_PARITY_TESTS
// A context of its own, for a test that loses its device (the shared one is
// tests/support/VulkanTestContext.h's testVulkanContext).
Result<std::shared_ptr<VulkanContext>> newVulkanContext();

// samples/scenes/<file>'s geometry (sliding and falling objects where they start) in a
// Scene over MirroredRayBackend(Embree, Vulkan), committed; the same geometry in the
// brute-force reference, which names degenerate rays; and the target's recorded path
// (its waypoints' feet positions).
//
// The geometry is the file's as shipped: walls stand on the floor face on face, and a ray
// that leaves one object where it enters the next is a front/back tie, which every
// backend settles by the same rule (sdk/ray/SurfaceTies.h).
struct MirroredScene {
  std::unique_ptr<Scene> scene;
  std::shared_ptr<const BruteForceRaySnapshot> reference;
  std::vector<Vec3> waypoints;
};
Result<MirroredScene> loadMirroredScene(const std::string& file,
                                        std::shared_ptr<VulkanContext> context);
#endif

// The tracker configuration of the recorded runs that the GPU replays: fastTestConfig
// (async off, constant-velocity prediction) with 300 tracks of 10 steps, 8 target samples
// and the exhaustive evaluation, so that every plan is scored whole on both sides.
PlannerConfig replayRunConfig();

// A request as Planner::plan makes one: M from qStart to qGoal, the sphere moving from
// centre at velocity over the horizon.
EvaluationRequest makeRequest(const PlannerConfig& config, const TrackSet& tracks,
                              const Vec3& qStart, const Vec3& qGoal, const Vec3& centre,
                              const Vec3& centreVelocity, const HalfAxisScales& scales = {});

}  // namespace cinetrack::test
