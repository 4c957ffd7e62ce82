// SPDX-License-Identifier: MIT
// The GPU track evaluator against the CPU reference on the same requests over the same
// scene (docs/DESIGN.md#backends): the shipped scenes and the modular kit, each in a Scene mirrored on
// Embree and Vulkan. Per plan: the visibility texture (every differing ray degenerate,
// at least 99.9 % of rays agreeing), the histograms and ray counts, every track's cost
// within 1e-5 plus the weight of its differing rays, and the GPU's choice within 2e-3 of
// the CPU's minimum by the CPU's costs. The scenes must exercise every class: at least
// 20 % occluded and 5 % collided target rays, and steps whose sweep ray (swept collision,
// on by default) crosses a surface, which must agree under the same degeneracy rule. Also: the
// track set is uploaded once, bad input and a lost device give a Status, and the validation layer
// reports nothing.
//
// Sizes stay small (a few hundred tracks, a few steps and samples): lavapipe, the CPU
// Vulkan driver CI runs on, traces about 1.6 M rays/s on 2 cores.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/costs/TimeWeight.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"
#include "tests/parity/VulkanEvaluatorFixtures.h"
#include "tests/support/LockstepScenes.h"
#include "tests/support/MirroredRayBackend.h"
#include "tests/support/RayCaseHelpers.h"
#include "tests/support/Shapes.h"
#include "tests/support/VulkanTestContext.h"

#if CINETRACK_VULKAN_PARITY_TESTS
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"
#endif

namespace cinetrack::test {
namespace {

#if CINETRACK_VULKAN_PARITY_TESTS

PlannerConfig paritySizeConfig() {
  PlannerConfig config;
  config.tracks.count = 320;
  config.tracks.steps = 10;
  config.target.samples = 8;
  config.evaluation.mode = EvaluationMode::Exhaustive;
  // Off by default; on here so that the per-track start costs compared below carry it.
  config.costs.weights.velocityChange = 0.3;
  return config;
}

// Requests along a scene's recorded path, the way the planner places them: the camera
// behind and above the target, the goal ahead, the sphere walking to the next waypoint.
// In turn a first plan and re-plans under the transition penalty, C1 and blend, so every
// continuity rule runs.
std::vector<EvaluationRequest> requestsAlong(const std::vector<Vec3>& waypoints,
                                             const PlannerConfig& base, const TrackSet& tracks,
                                             size_t count, double cameraHeight = 1.6) {
  std::vector<EvaluationRequest> requests;
  const Vec3 offset = base.target.offsetM;
  for (size_t i = 0; i + 1 < waypoints.size() && requests.size() < count; ++i) {
    const Vec3 from = waypoints[i], to = waypoints[i + 1];
    const Vec3 heading = (to - from).normalized();
    const Vec3 velocity = 1.5 * heading;
    const Vec3 qStart = from - 3.0 * heading + Vec3(0.4, cameraHeight, 0);
    const Vec3 qGoal = from + velocity * base.tracks.horizonS - 3.5 * heading + Vec3(-0.5, 1.4, 0);
    PlannerConfig config = base;
    const size_t turn = requests.size() % 4;
    config.evaluation.continuity = turn == 2   ? Continuity::C1
                        : turn == 3 ? Continuity::Blend
                                    : Continuity::Penalty;
    EvaluationRequest r = makeRequest(config, tracks, qStart, qGoal, from + offset, velocity);
    r.firstPlan = turn == 0;
    r.playedVelocity = Vec3(0.3, -0.2, 0) + 1.2 * heading;
    r.playedAcceleration = Vec3(0.5, 0.1, -0.4) - 0.8 * heading;
    requests.push_back(std::move(r));
  }
  return requests;
}

// The rays of one (track, step) as the CPU evaluator casts them.
std::vector<RayQuery> raysOf(const EvaluationRequest& r, size_t track, int k) {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  const Vec3 camera = world.position(static_cast<double>(k) / r.steps);
  std::vector<RayQuery> rays(r.sampleOffsets.size());
  for (size_t s = 0; s < rays.size(); ++s) {
    const Vec3 target = r.sphereCentres[k] + r.sampleOffsets[s];
    for (int a = 0; a < 3; ++a) {
      rays[s].origin[a] = static_cast<float>(camera[a]);
      rays[s].target[a] = static_cast<float>(target[a]);
    }
  }
  return rays;
}

// The sweep ray of one (track, step) as the CPU evaluator casts it: camera point k - 1
// to camera point k, both rounded to float, run on by the camera radius.
RayQuery sweepOf(const EvaluationRequest& r, size_t track, int k) {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  const Vec3 from = world.position(static_cast<double>(k - 1) / r.steps);
  const Vec3 to = world.position(static_cast<double>(k) / r.steps);
  RayQuery ray{};
  for (int a = 0; a < 3; ++a) {
    ray.origin[a] = static_cast<float>(from[a]);
    ray.target[a] = static_cast<float>(to[a]);
  }
  sweptEndWithRadius(ray.origin, ray.target, r.cameraRadius);
  return ray;
}

// The clearance rays of one (track, step) as the CPU evaluator casts them (none at radius 0).
std::vector<RayQuery> clearanceOf(const EvaluationRequest& r, size_t track, int k) {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  float camera[3];
  roundToFloat(world.position(static_cast<double>(k) / r.steps), camera);
  std::vector<RayQuery> rays;
  for (int i = 0; i < clearanceRayCount(r.cameraRadius); ++i)
    rays.push_back(clearanceRay(camera, i, r.cameraRadius));
  return rays;
}

// Where both evaluators end a plan's inside probes: above the scene and every slice.
float probeTopOf(const RaySnapshot& scene, const EvaluationRequest& r) {
  float top = insideProbeTopY(scene);
  for (const RaySnapshotPtr& slice : r.motionSlices) top = std::max(top, insideProbeTopY(*slice));
  return top;
}

// The inside probe of one (track, step) as the CPU evaluator casts it.
RayQuery probeOf(const EvaluationRequest& r, size_t track, int k, float probeTopY) {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  return insideProbe(world.position(static_cast<double>(k) / r.steps), probeTopY);
}

// Camera point k of a track's distance from the sphere's centre, and whether it is near
// the target, as the CPU evaluator reads them (TrackCostAccumulator::occlusionCount).
double distanceToCentre(const EvaluationRequest& r, size_t track, int k) {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  return (r.sphereCentres[k] - world.position(static_cast<double>(k) / r.steps)).norm();
}
bool isNearTarget(const EvaluationRequest& r, size_t track, int k) {
  return distanceToCentre(r, track, k) < r.costs.nearTarget;
}

// How many of the rays the brute-force reference calls degenerate (docs/DESIGN.md#parity: a hit
// near an edge, a front/back tie, an end point near a surface).
int degenerateRays(const BruteForceRaySnapshot& reference, const std::vector<RayQuery>& rays,
                   float epsilon) {
  std::vector<RayClass> classes(rays.size());
  std::vector<uint8_t> degenerate(rays.size());
  reference.classifyWithDegeneracy(rays.data(), rays.size(), epsilon, classes.data(),
                                   degenerate.data());
  return static_cast<int>(std::count(degenerate.begin(), degenerate.end(), uint8_t{1}));
}

struct ParityTally {
  uint64_t rays = 0;        // every ray cast, sweeps included
  uint64_t targetRays = 0;  // the shares below are of these
  uint64_t occluded = 0;    // by the CPU
  uint64_t collided = 0;
  uint64_t crossedSteps = 0;
  uint64_t differingRays = 0;  // sum over texels of |d occluded| + |d collided| + |d crossed|
  uint64_t differingSweeps = 0;
  uint64_t unexplainedTexels = 0;
  double worstCostExcess = -1;  // max over tracks of |d cost| - its allowance
  double worstChoiceExcess = 0;
  size_t plans = 0, identicalChoices = 0;
};

// probeTopY: where the plan's probes end (probeTopOf the CPU's scene). sliceReferences:
// the reference's own motion slices, one per slice of the request, so that each step's
// rays are judged against the scene they were traced in.
void compareEvaluations(const EvaluationRequest& r, const EvaluationResult& cpu,
                        const EvaluationResult& gpu, const BruteForceRaySnapshot& sceneReference,
                        ParityTally& tally, float probeTopY,
                        const std::vector<const BruteForceRaySnapshot*>& sliceReferences = {}) {
  ASSERT_EQ(sliceReferences.size(), r.motionSlices.size());
  auto referenceOf = [&](int k) -> const BruteForceRaySnapshot& {
    const int slice = r.motionSliceOfStep(k);
    return slice == 0 ? sceneReference : *sliceReferences[static_cast<size_t>(slice - 1)];
  };
  const size_t tracks = r.tracks->size();
  const int steps = r.steps;
  const double samples = r.targetSamples();
  ASSERT_EQ(gpu.costs.size(), tracks);
  ASSERT_EQ(gpu.visibilityTexture.tracks, static_cast<int>(tracks));
  ASSERT_EQ(gpu.visibilityTexture.steps, steps);
  ASSERT_EQ(gpu.visibilityTexture.occluded.size(), cpu.visibilityTexture.occluded.size());
  ASSERT_EQ(gpu.visibilityTexture.crossed.size(), cpu.visibilityTexture.crossed.size());
  ASSERT_EQ(cpu.visibilityTexture.crossed.size(), cpu.visibilityTexture.occluded.size());
  EXPECT_EQ(gpu.rayCount, cpu.rayCount);
  EXPECT_EQ(cpu.rayCount, uint64_t(tracks) * steps * r.raysPerStep());
  EXPECT_TRUE(gpu.exactCost.empty());

  const TimeWeight weight(r.startTime, r.costs.decaySigma, r.costs.decayFloor);
  const CostWeights& w = r.costs.weights;
  uint64_t differing = 0, differingSweeps = 0;
  for (size_t j = 0; j < tracks; ++j) {
    double allowance = 1e-5;
    for (int k = 1; k <= steps; ++k) {
      const BruteForceRaySnapshot& reference = referenceOf(k);
      const size_t t = cpu.visibilityTexture.index(j, k);
      const int dOccluded =
          std::abs(int(gpu.visibilityTexture.occluded[t]) - int(cpu.visibilityTexture.occluded[t]));
      const int dCollided =
          std::abs(int(gpu.visibilityTexture.collided[t]) - int(cpu.visibilityTexture.collided[t]));
      const bool dCrossed = gpu.visibilityTexture.crossed[t] != cpu.visibilityTexture.crossed[t];
      if (dCrossed) {
        // A step crossed on one side only: its whole collision term may differ. Its
        // sweep, its inside probe or one of its clearance rays must be degenerate.
        ++differingSweeps;
        allowance += w.collision * weight(r.startTime + k * r.dt) * r.dt;
        std::vector<RayQuery> markers = clearanceOf(r, j, k);
        markers.push_back(probeOf(r, j, k, probeTopY));
        if (r.sweptCollision) markers.push_back(sweepOf(r, j, k));
        if (degenerateRays(reference, markers, r.rayEpsilon) == 0) {
          ++tally.unexplainedTexels;
          ADD_FAILURE() << "track " << j << " step " << k << ": crossed on the cpu "
                        << int(cpu.visibilityTexture.crossed[t]) << ", on the gpu "
                        << int(gpu.visibilityTexture.crossed[t])
                        << ", and none of its sweep, inside and clearance rays is degenerate";
        }
      }
      if (dOccluded == 0 && dCollided == 0) continue;
      differing += dOccluded + dCollided;
      // Near the target every ray that is not collided counts as occluded, so there a
      // differing collided ray moves the occlusion count too.
      const int dOcclusionCount = isNearTarget(r, j, k) ? dCollided : dOccluded;
      allowance += (dOcclusionCount * w.occlusion + dCollided * w.collision) *
                   weight(r.startTime + k * r.dt) * r.dt / samples;
      const int degenerate = degenerateRays(reference, raysOf(r, j, k), r.rayEpsilon);
      if (std::max(dOccluded, dCollided) > degenerate) {
        ++tally.unexplainedTexels;
        ADD_FAILURE() << "track " << j << " step " << k << ": cpu "
                      << int(cpu.visibilityTexture.occluded[t]) << "/"
                      << int(cpu.visibilityTexture.collided[t]) << ", gpu "
                      << int(gpu.visibilityTexture.occluded[t]) << "/"
                      << int(gpu.visibilityTexture.collided[t]) << " occluded/collided, only "
                      << degenerate << " degenerate rays";
      }
    }
    const CostBreakdown& a = cpu.costs[j];
    const CostBreakdown& b = gpu.costs[j];
    tally.worstCostExcess =
        std::max(tally.worstCostExcess, std::abs(a.total - b.total) - allowance);
    EXPECT_LE(std::abs(a.total - b.total), allowance) << "track " << j;
    EXPECT_NEAR(a.distanceRange, b.distanceRange, 1e-5) << "track " << j;
    EXPECT_NEAR(a.viewAngle, b.viewAngle, 1e-5) << "track " << j;
    EXPECT_NEAR(a.distanceChange, b.distanceChange, 1e-5) << "track " << j;
    EXPECT_NEAR(a.transition, b.transition, 1e-6) << "track " << j;
  }

  // Each differing ray moves its counts in at most two bins of each histogram.
  uint64_t histogramDifference = 0;
  ASSERT_EQ(gpu.histograms.resolution, cpu.histograms.resolution);
  for (size_t i = 0; i < cpu.histograms.fail.size(); ++i) {
    histogramDifference +=
        std::abs(int64_t(gpu.histograms.fail[i]) - int64_t(cpu.histograms.fail[i]));
    histogramDifference +=
        std::abs(int64_t(gpu.histograms.success[i]) - int64_t(cpu.histograms.success[i]));
  }
  EXPECT_LE(histogramDifference, 4 * differing);
  EXPECT_LE(uint64_t(std::abs(int64_t(gpu.occludedRays) - int64_t(cpu.occludedRays))), differing);
  EXPECT_LE(uint64_t(std::abs(int64_t(gpu.collidedRays) - int64_t(cpu.collidedRays))), differing);
  EXPECT_LE(uint64_t(std::abs(int64_t(gpu.crossedSteps) - int64_t(cpu.crossedSteps))),
            differingSweeps);
  uint64_t crossedTexels = 0;
  for (uint8_t c : cpu.visibilityTexture.crossed) crossedTexels += c;
  EXPECT_EQ(crossedTexels, cpu.crossedSteps);

  const double excess = cpu.costs[gpu.bestTrack].total - cpu.costs[cpu.bestTrack].total;
  EXPECT_LE(excess, 2e-3);
  tally.worstChoiceExcess = std::max(tally.worstChoiceExcess, excess);
  tally.identicalChoices += gpu.bestTrack == cpu.bestTrack;
  ++tally.plans;
  tally.rays += cpu.rayCount;
  tally.targetRays += uint64_t(tracks) * steps * r.targetSamples();
  tally.occluded += cpu.occludedRays;
  tally.collided += cpu.collidedRays;
  tally.crossedSteps += cpu.crossedSteps;
  tally.differingRays += differing + differingSweeps;
  tally.differingSweeps += differingSweeps;
}

// The toy maze mirrored for both evaluators, and six parity-size requests along its path.
// The requests point at the track set, which therefore stays where it is when this moves.
struct MazeRequests {
  MirroredScene loaded;
  SceneSnapshotPtr snapshot;
  std::unique_ptr<const TrackSet> tracks;
  std::vector<EvaluationRequest> requests;
  const MirroredRaySnapshot& mirrored() const {
    return dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  }
};
Result<MazeRequests> mazeRequests(std::shared_ptr<VulkanContext> context) {
  auto loaded = loadMirroredScene("toy_maze.json", std::move(context));
  if (!loaded.isOk()) return loaded.status();
  const PlannerConfig config = paritySizeConfig();
  MazeRequests maze{std::move(loaded).value(),
                    nullptr,
                    std::make_unique<const TrackSet>(TrackSet::sample(
                        config.tracks.count, config.tracks.tangentRadius, config.tracks.seed)),
                    {}};
  maze.snapshot = maze.loaded.scene->snapshot();
  maze.requests = requestsAlong(maze.loaded.waypoints, config, *maze.tracks, 6);
  if (maze.requests.size() != 6u)
    return Status(StatusCode::Internal, "the maze's path gave too few requests");
  return maze;
}

class VulkanEvaluatorParity : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string whyNot;
    context_ = testVulkanContext(&whyNot);
    if (!context_) GTEST_SKIP() << "no Vulkan ray-tracing device: " << whyNot;
  }

  // CPU (on the mirror's Embree side) and GPU on requests along the scene's path.
  void runScene(const char* file, size_t planCount, double cameraHeight) {
    auto loaded = loadMirroredScene(file, context_);
    ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
    const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
    const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());

    const PlannerConfig config = paritySizeConfig();
    const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
    const std::vector<EvaluationRequest> requests =
        requestsAlong(loaded.value().waypoints, config, tracks, planCount, cameraHeight);
    ASSERT_EQ(requests.size(), planCount);

    CpuTrackEvaluator cpu;
    VulkanTrackEvaluator gpu;
    ParityTally tally;
    for (const EvaluationRequest& r : requests) {
      auto expected = cpu.evaluate(mirrored.primary(), r);
      ASSERT_TRUE(expected.isOk()) << expected.status().message();
      auto actual = gpu.evaluate(mirrored.secondary(), r);
      ASSERT_TRUE(actual.isOk()) << actual.status().message();
      compareEvaluations(r, expected.value(), actual.value(), *loaded.value().reference, tally,
                         probeTopOf(mirrored.primary(), r));
    }
    EXPECT_EQ(gpu.preparationCount(), 1u);

    const double occludedShare = double(tally.occluded) / tally.targetRays;
    const double collidedShare = double(tally.collided) / tally.targetRays;
    const double differingShare = double(tally.differingRays) / tally.rays;
    const uint64_t sweeps = tally.rays - tally.targetRays;
    std::printf(
        "%s: %zu plans, %llu rays (%llu sweeps), %.1f %% occluded, %.1f %% collided, %llu "
        "crossed steps (%.1f %% of sweeps, %llu differing), %.4f %% differing, %zu identical "
        "choices, worst choice excess %.2e, worst cost excess %.2e\n",
        file, tally.plans, static_cast<unsigned long long>(tally.rays),
        static_cast<unsigned long long>(sweeps), 100 * occludedShare, 100 * collidedShare,
        static_cast<unsigned long long>(tally.crossedSteps),
        100.0 * double(tally.crossedSteps) / double(std::max<uint64_t>(sweeps, 1)),
        static_cast<unsigned long long>(tally.differingSweeps), 100 * differingShare,
        tally.identicalChoices, tally.worstChoiceExcess, tally.worstCostExcess);
    EXPECT_GE(occludedShare, 0.20) << "the scene must exercise occlusion";
    EXPECT_GE(collidedShare, 0.05) << "the scene must exercise collision";
    EXPECT_GT(tally.crossedSteps, 0u) << "the scene must exercise swept collision";
    EXPECT_LE(differingShare, 1e-3);
    EXPECT_EQ(tally.unexplainedTexels, 0u);
  }

  std::shared_ptr<VulkanContext> context_;
};

TEST_F(VulkanEvaluatorParity, ToyMazeMatchesTheCpuEvaluator) {
  runScene("toy_maze.json", 6, 1.6);
}

TEST_F(VulkanEvaluatorParity, DynamicSceneMatchesTheCpuEvaluator) {
  // The camera starts low in the open: many of its candidates pass under the floor.
  runScene("dynamic.json", 6, 0.3);
}

// Level geometry as games build it (samples/scenes/modular_kit.json): touching modules,
// duplicated faces, seams under walls, stacked boxes; and the other two shipped scenes.
// All traced as shipped.
TEST_F(VulkanEvaluatorParity, ModularKitMatchesTheCpuEvaluator) {
  runScene("modular_kit.json", 6, 1.6);
}

TEST_F(VulkanEvaluatorParity, ColumnsGateMatchesTheCpuEvaluator) {
  runScene("columns_gate.json", 6, 1.6);
}

TEST_F(VulkanEvaluatorParity, SpheresMatchTheCpuEvaluator) {
  // Low among the spheres on the ground, so enough of them stand in the way.
  runScene("spheres.json", 6, 0.8);
}

// Camera points near the target (CostParameters::nearTarget) count every ray that is not
// collided as occluded, on both evaluators. The toy maze's requests with the near distance
// at 3 m, about where the camera starts, so that many steps of many tracks are near. Then
// each request again with the near distance exactly at one camera point's distance in
// double: the GPU's float distance there may fall on either side, so the track is flagged
// and its occlusion recomputed in double, and its cost must match the CPU's all the same.
TEST_F(VulkanEvaluatorParity, StepsNearTheTargetMatchTheCpuEvaluator) {
  auto maze = mazeRequests(context_);
  ASSERT_TRUE(maze.isOk()) << maze.status().message();
  const MirroredRaySnapshot& mirrored = maze.value().mirrored();
  const BruteForceRaySnapshot& reference = *maze.value().loaded.reference;
  const TrackSet& tracks = *maze.value().tracks;
  const std::vector<EvaluationRequest>& requests = maze.value().requests;

  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;
  ParityTally tally;
  size_t nearSteps = 0, steps = 0;
  for (size_t i = 0; i < requests.size(); ++i) {
    EvaluationRequest r = requests[i];
    r.costs.nearTarget = 3.0;
    for (size_t j = 0; j < tracks.size(); ++j)
      for (int k = 1; k <= r.steps; ++k, ++steps) nearSteps += isNearTarget(r, j, k);
    auto compare = [&](const EvaluationRequest& request) {
      auto expected = cpu.evaluate(mirrored.primary(), request);
      EXPECT_TRUE(expected.isOk()) << expected.status().message();
      auto actual = gpu.evaluate(mirrored.secondary(), request);
      EXPECT_TRUE(actual.isOk()) << actual.status().message();
      if (!expected.isOk() || !actual.isOk()) return EvaluationResult{};
      compareEvaluations(request, expected.value(), actual.value(), reference, tally,
                         probeTopOf(mirrored.primary(), request));
      return std::move(expected).value();
    };
    const EvaluationResult near = compare(r);
    // Six camera points whose rays are not all blocked, so that reading one on the wrong
    // side of the limit would move its track's occlusion cost.
    const VisibilityTexture& texture = near.visibilityTexture;
    int limits = 0;
    for (size_t j = 7 * i; j < tracks.size() && limits < 6; j += 11) {
      const int k = 1 + static_cast<int>(j % r.steps);
      const size_t t = texture.index(j, k);
      if (texture.occluded[t] + texture.collided[t] >= r.targetSamples()) continue;
      EvaluationRequest atTheLimit = r;
      atTheLimit.costs.nearTarget = distanceToCentre(r, j, k);
      compare(atTheLimit);
      ++limits;
    }
    EXPECT_EQ(limits, 6);
  }
  std::printf("near the target: %zu of %zu steps; %zu of %zu identical choices\n", nearSteps, steps,
              tally.identicalChoices, tally.plans);
  EXPECT_GT(nearSteps, steps / 10) << "the requests must bring many steps near the target";
  EXPECT_LT(nearSteps, steps * 9 / 10) << "and leave many away from it";
  EXPECT_EQ(tally.unexplainedTexels, 0u);
}

// costs.distance_range_ramp_m: the shader's ramp in float against the CPU's in double. A
// narrow range [3.5, 5] m and a 1.5 m ramp put many steps on the ramp, on both sides.
TEST_F(VulkanEvaluatorParity, StepsOnTheDistanceRampMatchTheCpuEvaluator) {
  auto maze = mazeRequests(context_);
  ASSERT_TRUE(maze.isOk()) << maze.status().message();
  const MirroredRaySnapshot& mirrored = maze.value().mirrored();
  const BruteForceRaySnapshot& reference = *maze.value().loaded.reference;
  const TrackSet& tracks = *maze.value().tracks;
  const std::vector<EvaluationRequest>& requests = maze.value().requests;

  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;
  ParityTally tally;
  size_t closeSteps = 0, farSteps = 0, steps = 0, rampedTracks = 0;
  for (EvaluationRequest r : requests) {
    r.costs.distanceMin = 3.5;
    r.costs.distanceMax = 5.0;
    r.costs.distanceRangeRamp = 1.5;
    for (size_t j = 0; j < tracks.size(); ++j)
      for (int k = 1; k <= r.steps; ++k, ++steps) {
        const double d = distanceToCentre(r, j, k);
        const double ramp = r.costs.distanceRangeRamp;
        closeSteps += d < r.costs.distanceMin && d > r.costs.distanceMin - ramp;
        farSteps += d > r.costs.distanceMax && d < r.costs.distanceMax + ramp;
      }
    auto expected = cpu.evaluate(mirrored.primary(), r);
    ASSERT_TRUE(expected.isOk()) << expected.status().message();
    auto actual = gpu.evaluate(mirrored.secondary(), r);
    ASSERT_TRUE(actual.isOk()) << actual.status().message();
    compareEvaluations(r, expected.value(), actual.value(), reference, tally,
                       probeTopOf(mirrored.primary(), r));
    // The ramp must have lowered some tracks' range cost below the step's.
    EvaluationRequest stepped = r;
    stepped.costs.distanceRangeRamp = 0;
    auto step = cpu.evaluate(mirrored.primary(), stepped);
    ASSERT_TRUE(step.isOk()) << step.status().message();
    for (size_t j = 0; j < tracks.size(); ++j)
      rampedTracks +=
          expected.value().costs[j].distanceRange < step.value().costs[j].distanceRange - 1e-9;
  }
  std::printf("on the ramp: %zu close and %zu far of %zu steps; %zu of %zu identical choices\n",
              closeSteps, farSteps, steps, tally.identicalChoices, tally.plans);
  EXPECT_GT(closeSteps, steps / 20) << "the requests must put many steps on the near ramp";
  EXPECT_GT(farSteps, steps / 20) << "and on the far one";
  EXPECT_GT(rampedTracks, tracks.size()) << "the ramp must change the range cost";
  EXPECT_EQ(tally.unexplainedTexels, 0u);
}

// The track set goes to the GPU once: a new transform or target reuses it; a different
// set (or step count) uploads again, and the results follow the new set.
TEST_F(VulkanEvaluatorParity, UploadsTheTrackSetOnlyWhenItChanges) {
  auto loaded = loadMirroredScene("dynamic.json", context_);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
  const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  PlannerConfig config = paritySizeConfig();
  config.tracks.count = 64;
  const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  const TrackSet sameContent = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  const TrackSet other = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed + 1);
  std::vector<EvaluationRequest> requests =
      requestsAlong(loaded.value().waypoints, config, tracks, 3);

  VulkanTrackEvaluator gpu;
  CpuTrackEvaluator cpu;
  auto check = [&](const EvaluationRequest& r) {
    auto a = gpu.evaluate(mirrored.secondary(), r);
    auto b = cpu.evaluate(mirrored.primary(), r);
    ASSERT_TRUE(a.isOk()) << a.status().message();
    ASSERT_TRUE(b.isOk()) << b.status().message();
    const double excess = b.value().costs[a.value().bestTrack].total - b.value().bestCost();
    EXPECT_LE(excess, 2e-3);
  };
  for (const EvaluationRequest& r : requests) check(r);
  EXPECT_EQ(gpu.preparationCount(), 1u);

  EvaluationRequest r = requests[1];
  r.tracks = &sameContent;
  check(r);
  EXPECT_EQ(gpu.preparationCount(), 1u) << "the same content is not uploaded again";
  r.tracks = &other;
  check(r);
  EXPECT_EQ(gpu.preparationCount(), 2u);
  PlannerConfig moreSteps = config;
  moreSteps.tracks.steps = 12;
  r = requestsAlong(loaded.value().waypoints, moreSteps, other, 1).front();
  check(r);
  EXPECT_EQ(gpu.preparationCount(), 3u);
}

// Only a request that asks for it gets the texture; a pruned request is answered
// exhaustively, which the contract allows, with every cost exact, and histograms that
// count the CPU's pruned subsample: every histogramStride-th target ray of each step.
TEST_F(VulkanEvaluatorParity, TextureOnRequestAndPrunedRequestsAnsweredExhaustively) {
  auto loaded = loadMirroredScene("toy_maze.json", context_);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
  const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  const PlannerConfig config = paritySizeConfig();
  const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  EvaluationRequest r = requestsAlong(loaded.value().waypoints, config, tracks, 1).front();
  // Under the 8 samples and prime to them, so that every step gives rays and the ray
  // taken turns through all of them over the 10 steps.
  r.histogramStride = 3;

  VulkanTrackEvaluator gpu;
  auto withTexture = gpu.evaluate(mirrored.secondary(), r);
  ASSERT_TRUE(withTexture.isOk()) << withTexture.status().message();
  r.wantVisibilityTexture = false;
  r.mode = EvaluationMode::Pruned;
  auto without = gpu.evaluate(mirrored.secondary(), r);
  ASSERT_TRUE(without.isOk()) << without.status().message();
  EXPECT_EQ(without.value().visibilityTexture.tracks, 0);
  EXPECT_TRUE(without.value().visibilityTexture.occluded.empty());
  EXPECT_TRUE(without.value().exactCost.empty());
  EXPECT_EQ(without.value().histogramStride, static_cast<uint32_t>(r.histogramStride));
  EXPECT_EQ(without.value().bestTrack, withTexture.value().bestTrack);
  EXPECT_EQ(without.value().rayCount, withTexture.value().rayCount);
  EXPECT_EQ(without.value().occludedRays, withTexture.value().occludedRays);

  // The CPU's pruned answer counts the same rays: each bin holds exactly as many of them
  // on both backends (which rays fall in a bin depends on the camera points alone), the
  // fails among them differ by what the rays the two backends disagree on move (two bins
  // each), and the subsample holds about 1 / stride of every step's counts.
  CpuTrackEvaluator cpu;
  auto cpuPruned = cpu.evaluate(mirrored.primary(), r);
  r.wantVisibilityTexture = true;
  auto cpuTexture = cpu.evaluate(mirrored.primary(), r);
  ASSERT_TRUE(cpuPruned.isOk()) << cpuPruned.status().message();
  ASSERT_TRUE(cpuTexture.isOk()) << cpuTexture.status().message();
  EXPECT_EQ(cpuPruned.value().histogramStride, static_cast<uint32_t>(r.histogramStride));
  const VisibilityTexture& a = withTexture.value().visibilityTexture;
  const VisibilityTexture& b = cpuTexture.value().visibilityTexture;
  uint64_t differing = 0;
  for (size_t t = 0; t < a.occluded.size(); ++t)
    differing += std::abs(int(a.occluded[t]) - int(b.occluded[t])) +
                 std::abs(int(a.collided[t]) - int(b.collided[t]));
  const HalfAxisHistograms& gpuSubsample = without.value().histograms;
  const HalfAxisHistograms& cpuSubsample = cpuPruned.value().histograms;
  uint64_t difference = 0, subsampleCount = 0, fullCount = 0;
  for (size_t i = 0; i < gpuSubsample.fail.size(); ++i) {
    EXPECT_EQ(gpuSubsample.fail[i] + gpuSubsample.success[i],
              cpuSubsample.fail[i] + cpuSubsample.success[i])
        << "bin " << i;
    difference += std::abs(int64_t(gpuSubsample.fail[i]) - int64_t(cpuSubsample.fail[i])) +
                  std::abs(int64_t(gpuSubsample.success[i]) - int64_t(cpuSubsample.success[i]));
    subsampleCount += gpuSubsample.fail[i] + gpuSubsample.success[i];
    fullCount += withTexture.value().histograms.fail[i] + withTexture.value().histograms.success[i];
  }
  EXPECT_LE(difference, 4 * differing);
  ASSERT_GE(r.histogramStride, 2);
  EXPECT_GT(subsampleCount, 0u);
  EXPECT_LT(subsampleCount, fullCount / 2) << "the GPU counts every step, not the subsample";
}

// evaluation.swept_collision off: neither evaluator casts a sweep ray, only the inside probes mark
// steps crossed (each of them crossed with sweeps too), and the collision costs are never
// more than with sweeps.
TEST_F(VulkanEvaluatorParity, WithoutSweptCollisionNoSweepRayIsCast) {
  auto loaded = loadMirroredScene("toy_maze.json", context_);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
  const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  PlannerConfig config = paritySizeConfig();
  config.tracks.count = 128;
  config.evaluation.cameraRadiusM = 0;  // the sweeps alone: no clearance ray marks a step
  const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  EvaluationRequest r = requestsAlong(loaded.value().waypoints, config, tracks, 1).front();

  VulkanTrackEvaluator gpu;
  CpuTrackEvaluator cpu;
  auto swept = gpu.evaluate(mirrored.secondary(), r);
  ASSERT_TRUE(swept.isOk()) << swept.status().message();
  r.sweptCollision = false;
  auto gpuOff = gpu.evaluate(mirrored.secondary(), r);
  auto cpuOff = cpu.evaluate(mirrored.primary(), r);
  ASSERT_TRUE(gpuOff.isOk()) << gpuOff.status().message();
  ASSERT_TRUE(cpuOff.isOk()) << cpuOff.status().message();
  const uint64_t targetRays = uint64_t(config.tracks.count) * config.tracks.steps * config.target.samples;
  const uint64_t probes = uint64_t(config.tracks.count) * config.tracks.steps;
  EXPECT_EQ(gpuOff.value().rayCount, targetRays + probes);
  EXPECT_EQ(cpuOff.value().rayCount, targetRays + probes);
  EXPECT_EQ(swept.value().rayCount, targetRays + 2 * probes);
  const std::vector<uint8_t>& offCrossed = gpuOff.value().visibilityTexture.crossed;
  const std::vector<uint8_t>& sweptCrossed = swept.value().visibilityTexture.crossed;
  ASSERT_EQ(offCrossed.size(), sweptCrossed.size());
  for (size_t i = 0; i < offCrossed.size(); ++i)
    if (offCrossed[i]) {
      EXPECT_EQ(sweptCrossed[i], 1) << "texel " << i;
    }
  EXPECT_EQ(gpuOff.value().crossedSteps,
            static_cast<uint64_t>(std::count(offCrossed.begin(), offCrossed.end(), uint8_t{1})));
  EXPECT_LT(gpuOff.value().crossedSteps, swept.value().crossedSteps);
  // The target rays are cast alike either way: the same texture and histograms.
  EXPECT_EQ(gpuOff.value().visibilityTexture.occluded, swept.value().visibilityTexture.occluded);
  EXPECT_EQ(gpuOff.value().visibilityTexture.collided, swept.value().visibilityTexture.collided);
  EXPECT_EQ(gpuOff.value().histograms.fail, swept.value().histograms.fail);
  for (size_t j = 0; j < tracks.size(); ++j)
    EXPECT_LE(gpuOff.value().costs[j].collision, swept.value().costs[j].collision + 1e-6) << j;
  ParityTally tally;
  compareEvaluations(r, cpuOff.value(), gpuOff.value(), *loaded.value().reference, tally,
                     probeTopOf(mirrored.primary(), r));
  EXPECT_EQ(tally.unexplainedTexels, 0u);
}

TEST_F(VulkanEvaluatorParity, ALostDeviceIsAStatusNotACrash) {
  auto own = newVulkanContext();
  ASSERT_TRUE(own.isOk()) << own.status().message();
  auto loaded = loadMirroredScene("dynamic.json", own.value());
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
  const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  PlannerConfig config = paritySizeConfig();
  config.tracks.count = 32;
  const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  const EvaluationRequest r = requestsAlong(loaded.value().waypoints, config, tracks, 1).front();

  VulkanTrackEvaluator gpu;
  ASSERT_TRUE(gpu.evaluate(mirrored.secondary(), r).isOk());
  own.value()->injectDeviceLossForTesting();
  auto lost = gpu.evaluate(mirrored.secondary(), r);
  ASSERT_FALSE(lost.isOk());
  EXPECT_EQ(lost.status().code(), StatusCode::DeviceLost) << lost.status().message();
  auto again = gpu.evaluate(mirrored.secondary(), r);
  EXPECT_EQ(again.status().code(), StatusCode::DeviceLost);
}

// A whole evaluation under VK_LAYER_KHRONOS_validation: not one error.
TEST_F(VulkanEvaluatorParity, ValidationLayerReportsNoError) {
  const ValidatedVulkanContext validated = createValidatedVulkanContext();
  if (!validated.context) GTEST_SKIP() << "no validated Vulkan device: " << validated.whyNot;
  auto loaded = loadMirroredScene("toy_maze.json", validated.context);
  ASSERT_TRUE(loaded.isOk()) << loaded.status().message();
  const SceneSnapshotPtr snapshot = loaded.value().scene->snapshot();
  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  PlannerConfig config = paritySizeConfig();
  config.tracks.count = 96;
  const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  const std::vector<EvaluationRequest> requests =
      requestsAlong(loaded.value().waypoints, config, tracks, 3);

  VulkanTrackEvaluator gpu;
  for (const EvaluationRequest& r : requests) {
    auto result = gpu.evaluate(mirrored.secondary(), r);
    ASSERT_TRUE(result.isOk()) << result.status().message();
  }
  for (const std::string& e : validated.log->errors()) ADD_FAILURE() << e;
  EXPECT_EQ(validated.context->validationErrorCount(), 0u);
  std::printf("validation: %zu errors, %zu warnings, %zu suppressed\n",
              validated.log->errors().size(), validated.log->warnings().size(),
              validated.log->suppressedCount());
}

// Motion slices: boxes flying across the view with linear and angular velocities, in one
// Scene over Embree and Vulkan; every slice is then a MirroredRaySnapshot. The CPU
// evaluator on the Embree slices and the GPU evaluator on the Vulkan ones see the same
// rays per step, and without the slices the GPU texture is another one (so the slices
// are traced, not ignored). 20 steps of 0.1 s: the steps trace 12 different slices.
TEST_F(VulkanEvaluatorParity, MotionSlicesMatchTheCpuEvaluator) {
  auto embree = EmbreeRayBackend::create(0);
  ASSERT_TRUE(embree.isOk());
  auto vulkan = VulkanRayBackend::create(context_);
  ASSERT_TRUE(vulkan.isOk()) << vulkan.status().message();
  Scene scene(
      std::make_unique<MirroredRayBackend>(std::move(embree).value(), std::move(vulkan).value()));
  const MeshData box = makeBox(Vec3(0.5, 0.5, 0.5));
  auto mesh = scene.addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                            box.triangleCount());
  ASSERT_TRUE(mesh.isOk());
  Mat4 floor = translation(Vec3(0, -0.5013, 0));
  floor.topLeftCorner<3, 3>() = Vec3(40, 1, 40).asDiagonal();
  ASSERT_TRUE(scene.addInstance(mesh.value(), floor, 0).isOk());
  for (int i = 0; i < 6; ++i) {
    const Vec3 at(-4.0 + 1.37 * i, 0.9 + 0.31 * i, 2.1 + 0.23 * i);
    auto id = scene.addInstance(mesh.value(), translation(at), kInstanceDynamic);
    ASSERT_TRUE(id.isOk());
    const Vec3 velocity((i % 2 ? -3.1 : 2.7), 0.4 * (i - 2), -0.6);
    ASSERT_TRUE(scene.setVelocity(id.value(), velocity, Vec3(0.3 * i, 1.1, -0.7)).isOk());
  }
  ASSERT_TRUE(scene.commit().isOk());
  const SceneSnapshotPtr snapshot = scene.snapshot();
  auto slices = scene.motionSlices(*snapshot, PlannerConfig{}.prediction.movingMarginM);
  ASSERT_TRUE(slices.isOk()) << slices.status().message();
  ASSERT_EQ(slices.value().size(), static_cast<size_t>(kMotionSlices));

  PlannerConfig config = paritySizeConfig();
  config.tracks.steps = 20;
  config.tracks.horizonS = 2.0;
  const TrackSet tracks = TrackSet::sample(config.tracks.count, config.tracks.tangentRadius, config.tracks.seed);
  EvaluationRequest cpuRequest =
      makeRequest(config, tracks, Vec3(0.3, 2.4, 5.6), Vec3(2.9, 2.2, 4.1), Vec3(0, 1.2, 0),
                  Vec3(0.2, 0, -1.1));
  EvaluationRequest gpuRequest = cpuRequest;
  for (const RaySnapshotPtr& slice : slices.value()) {
    const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(slice->traced());
    cpuRequest.motionSlices.push_back(mirrored.primary().shared_from_this());
    gpuRequest.motionSlices.push_back(mirrored.secondary().shared_from_this());
  }
  std::vector<int> slicesTraced;
  for (int k = 1; k <= config.tracks.steps; ++k) slicesTraced.push_back(cpuRequest.motionSliceOfStep(k));
  EXPECT_EQ(std::set<int>(slicesTraced.begin(), slicesTraced.end()).size(), 12u);

  const auto& mirrored = dynamic_cast<const MirroredRaySnapshot&>(snapshot->rays->traced());
  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;
  ASSERT_TRUE(gpu.tracesMotionSlices());
  auto expected = cpu.evaluate(mirrored.primary(), cpuRequest);
  ASSERT_TRUE(expected.isOk()) << expected.status().message();
  auto actual = gpu.evaluate(mirrored.secondary(), gpuRequest);
  ASSERT_TRUE(actual.isOk()) << actual.status().message();
  gpuRequest.motionSlices.clear();
  auto frozen = gpu.evaluate(mirrored.secondary(), gpuRequest);
  ASSERT_TRUE(frozen.isOk()) << frozen.status().message();

  const VisibilityTexture& a = expected.value().visibilityTexture;
  const VisibilityTexture& b = actual.value().visibilityTexture;
  const VisibilityTexture& f = frozen.value().visibilityTexture;
  ASSERT_EQ(a.occluded.size(), b.occluded.size());
  uint64_t differing = 0, differingFromFrozen = 0, blocked = 0;
  for (size_t t = 0; t < a.occluded.size(); ++t) {
    differing += std::abs(int(a.occluded[t]) - int(b.occluded[t])) +
                 std::abs(int(a.collided[t]) - int(b.collided[t])) + (a.crossed[t] != b.crossed[t]);
    differingFromFrozen += a.occluded[t] != f.occluded[t] || a.collided[t] != f.collided[t];
    blocked += a.occluded[t] + a.collided[t];
  }
  const uint64_t rays = expected.value().rayCount;
  std::printf(
      "motion slices: %llu rays, %llu blocked, %llu differing, %llu of %zu texels "
      "differ from the frozen scene\n",
      static_cast<unsigned long long>(rays), static_cast<unsigned long long>(blocked),
      static_cast<unsigned long long>(differing),
      static_cast<unsigned long long>(differingFromFrozen), a.occluded.size());
  EXPECT_LE(differing, rays / 1000);
  EXPECT_GE(blocked, rays / 50) << "the boxes must block the view";
  EXPECT_GE(differingFromFrozen, a.occluded.size() / 100) << "the slices were not traced";
  EXPECT_EQ(actual.value().bestTrack, expected.value().bestTrack);
  for (size_t j = 0; j < tracks.size(); ++j)
    EXPECT_NEAR(actual.value().costs[j].total, expected.value().costs[j].total, 2e-3) << j;
}

// The inside probe on both evaluators: a 3 m box on a floor holds the target sphere, and
// the candidates run from outside into it, so many camera points are inside the mesh the
// target stands in, where every ray to the target reads Visible and only the probe tells.
// Three Scenes in lockstep (Embree for the CPU, Vulkan for the GPU, the brute-force
// reference), so each evaluator's probes end at its own scene's surface top. Every
// camera point well inside the box must be crossed on both; all else as in
// compareEvaluations.
class VulkanEvaluatorInsideProbe : public VulkanEvaluatorParity {
 protected:
  static constexpr int kCpu = 0, kGpu = 1, kReference = 2;
  // The box: centre and half extent (a cube), lifted off the floor's top face.
  static constexpr double kHalf = 1.5;
  const Vec3 boxCentre_{0.1, 1.5137, -0.2};
  const Shape unitBox_ = Shape::box(Vec3(0.5, 0.5, 0.5));

  std::unique_ptr<LockstepScenes> makeScenes() {
    std::vector<std::unique_ptr<RayBackend>> backends;
    auto embree = EmbreeRayBackend::create(0);
    auto vulkan = VulkanRayBackend::create(context_);
    EXPECT_TRUE(embree.isOk() && vulkan.isOk());
    if (!embree.isOk() || !vulkan.isOk()) return nullptr;
    backends.push_back(std::move(embree).value());
    backends.push_back(std::move(vulkan).value());
    backends.push_back(std::make_unique<BruteForceRayBackend>());
    auto scenes = std::make_unique<LockstepScenes>(std::move(backends));
    mesh_ = scenes->addMesh(unitBox_);
    Mat4 floor = translation(Vec3(0, -0.5013, 0));
    floor.topLeftCorner<3, 3>() = Vec3(40, 1, 40).asDiagonal();
    scenes->addInstance(mesh_, floor, 0);
    return scenes;
  }
  static Mat4 cube(const Vec3& centre, double half) {
    Mat4 t = translation(centre);
    t.topLeftCorner<3, 3>() = Vec3::Constant(2 * half).asDiagonal();
    return t;
  }
  EvaluationRequest request(const TrackSet& tracks, bool swept, double horizonS) const {
    PlannerConfig config = paritySizeConfig();
    config.tracks.horizonS = horizonS;
    config.evaluation.continuityBlendS = std::min(config.evaluation.continuityBlendS, horizonS);
    config.evaluation.sweptCollision = swept;
    EvaluationRequest r = makeRequest(config, tracks, Vec3(0.3, 1.6, 5.5), Vec3(0.4, 1.5, 0.9),
                                      Vec3(0, 1.2, 0), Vec3::Zero());
    r.wantVisibilityTexture = true;
    return r;
  }
  // Camera points more than 1 mm inside the cube that step k traces (boxAt(k)) and above
  // the floor (a grown slice's cube reaches into it), and
  // whether every one of them is crossed in both textures though its rays to the target,
  // which stay inside the cube, all read Visible.
  template <typename BoxAt>
  size_t expectInsidePointsCrossed(const EvaluationRequest& r, const EvaluationResult& cpu,
                                   const EvaluationResult& gpu, BoxAt boxAt) const {
    size_t inside = 0;
    for (size_t j = 0; j < r.tracks->size(); ++j) {
      const WorldTrack world = WorldTrack::fromRequest(r, j);
      for (int k = 1; k <= r.steps; ++k) {
        const auto [centre, half] = boxAt(k);
        const Vec3 p = world.position(static_cast<double>(k) / r.steps);
        if ((p - centre).cwiseAbs().maxCoeff() > half - 1e-3 || p.y() < 1e-3) continue;
        ++inside;
        const size_t t = cpu.visibilityTexture.index(j, k);
        EXPECT_EQ(cpu.visibilityTexture.occluded[t] + cpu.visibilityTexture.collided[t], 0)
            << "track " << j << " step " << k;
        EXPECT_EQ(cpu.visibilityTexture.crossed[t], 1) << "cpu, track " << j << " step " << k;
        EXPECT_EQ(gpu.visibilityTexture.crossed[t], 1) << "gpu, track " << j << " step " << k;
      }
    }
    return inside;
  }

  MeshId mesh_ = kInvalidId;
};

TEST_F(VulkanEvaluatorInsideProbe, ACameraInTheStaticBoxTheTargetStandsInIsCrossed) {
  std::unique_ptr<LockstepScenes> scenes = makeScenes();
  ASSERT_TRUE(scenes);
  scenes->addInstance(mesh_, cube(boxCentre_, kHalf), 0);
  scenes->commit();
  ASSERT_FALSE(HasFatalFailure());
  EXPECT_NEAR(scenes->rays(kGpu)->surfaceTopY(), boxCentre_.y() + kHalf, 1e-12);
  const auto reference = scenes->raysAs<BruteForceRaySnapshot>(kReference);
  ASSERT_TRUE(reference);
  const TrackSet tracks = TrackSet::sample(paritySizeConfig().tracks.count, 5.0, 11);
  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;
  for (bool swept : {true, false}) {
    SCOPED_TRACE(swept ? "swept" : "not swept");
    const EvaluationRequest r = request(tracks, swept, 2.5);
    auto expected = cpu.evaluate(*scenes->rays(kCpu), r);
    auto actual = gpu.evaluate(*scenes->rays(kGpu), r);
    ASSERT_TRUE(expected.isOk()) << expected.status().message();
    ASSERT_TRUE(actual.isOk()) << actual.status().message();
    ParityTally tally;
    compareEvaluations(r, expected.value(), actual.value(), *reference, tally,
                       probeTopOf(*scenes->rays(kCpu), r));
    EXPECT_EQ(tally.unexplainedTexels, 0u);
    const size_t inside = expectInsidePointsCrossed(r, expected.value(), actual.value(), [&](int) {
      return std::make_pair(boxCentre_, kHalf);
    });
    std::printf("static box, %s: %zu of %zu camera points inside, %llu crossed steps\n",
                swept ? "swept" : "not swept", inside, tracks.size() * r.steps,
                static_cast<unsigned long long>(expected.value().crossedSteps));
    EXPECT_GE(inside, tracks.size() * r.steps / 10) << "the candidates must enter the box";
  }
}

// The same box, DYNAMIC, sliding along +x at 1 m/s with the target inside it all the
// way, traced in the motion slices (0.15 s steps over 1.5 s: ten different slices, each
// box grown by the default moving margin): each step's probes are cast against its own
// slice, where the box then is, on both evaluators.
TEST_F(VulkanEvaluatorInsideProbe, ACameraInTheSlicedBoxTheTargetStandsInIsCrossed) {
  std::unique_ptr<LockstepScenes> scenes = makeScenes();
  ASSERT_TRUE(scenes);
  const Vec3 start = boxCentre_ - Vec3(1.1, 0, 0);
  const Vec3 velocity(1.0, 0, 0);
  const InstanceId box = scenes->addInstance(mesh_, cube(start, kHalf), kInstanceDynamic);
  for (size_t i = 0; i < scenes->size(); ++i)
    ASSERT_TRUE(scenes->scene(i).setVelocity(box, velocity, Vec3::Zero()).isOk());
  scenes->commit();
  ASSERT_FALSE(HasFatalFailure());
  const double margin = PlannerConfig{}.prediction.movingMarginM;
  std::vector<std::vector<RaySnapshotPtr>> slices;
  for (size_t i = 0; i < scenes->size(); ++i) {
    auto built = scenes->scene(i).motionSlices(*scenes->scene(i).snapshot(), margin);
    ASSERT_TRUE(built.isOk()) << built.status().message();
    ASSERT_EQ(built.value().size(), static_cast<size_t>(kMotionSlices));
    slices.push_back(std::move(built).value());
  }
  std::vector<const BruteForceRaySnapshot*> sliceReferences;
  for (const RaySnapshotPtr& slice : slices[kReference]) {
    sliceReferences.push_back(dynamic_cast<const BruteForceRaySnapshot*>(&slice->traced()));
    ASSERT_TRUE(sliceReferences.back());
  }
  const auto reference = scenes->raysAs<BruteForceRaySnapshot>(kReference);
  ASSERT_TRUE(reference);

  const TrackSet tracks = TrackSet::sample(paritySizeConfig().tracks.count, 5.0, 12);
  EvaluationRequest cpuRequest = request(tracks, true, 1.5);
  EvaluationRequest gpuRequest = cpuRequest;
  cpuRequest.motionSlices = slices[kCpu];
  gpuRequest.motionSlices = slices[kGpu];
  std::set<int> slicesTraced;
  for (int k = 1; k <= cpuRequest.steps; ++k) slicesTraced.insert(cpuRequest.motionSliceOfStep(k));
  EXPECT_EQ(slicesTraced.size(), 10u);
  EXPECT_NEAR(slices[kGpu].back()->surfaceTopY(), start.y() + kHalf + margin, 1e-9);

  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;
  auto expected = cpu.evaluate(*scenes->rays(kCpu), cpuRequest);
  auto actual = gpu.evaluate(*scenes->rays(kGpu), gpuRequest);
  ASSERT_TRUE(expected.isOk()) << expected.status().message();
  ASSERT_TRUE(actual.isOk()) << actual.status().message();
  ParityTally tally;
  compareEvaluations(cpuRequest, expected.value(), actual.value(), *reference, tally,
                     probeTopOf(*scenes->rays(kCpu), cpuRequest), sliceReferences);
  EXPECT_EQ(tally.unexplainedTexels, 0u);
  const size_t inside =
      expectInsidePointsCrossed(cpuRequest, expected.value(), actual.value(), [&](int k) {
        const double t = cpuRequest.motionSliceOfStep(k) * kMotionSliceS;
        return std::make_pair(Vec3(start + t * velocity), kHalf + margin);
      });
  std::printf("sliced box: %zu of %zu camera points inside, %llu crossed steps\n", inside,
              tracks.size() * cpuRequest.steps,
              static_cast<unsigned long long>(expected.value().crossedSteps));
  EXPECT_GE(inside, tracks.size() * cpuRequest.steps / 10) << "the candidates must enter the box";
}

// The camera radius on both evaluators (sdk/ray/CameraClearance.h): a wall 0.2 m thick
// stands upright beside the candidates, so many of their camera points pass it closer
// than the radius without entering it, where only a clearance ray tells. Every camera
// point whose nearest feature of the wall is a face, between 1 mm and the radius less
// 1 mm away, must be crossed on both; all else as in compareEvaluations. At radius 0
// fewer steps are crossed.
class VulkanEvaluatorCameraRadius : public VulkanEvaluatorInsideProbe {
 protected:
  const Vec3 wallCentre_{1.1, 2.0, 3.0};
  const Vec3 wallHalf_{0.1, 2.0, 3.0};

  // The distance from p to the wall where its nearest feature is a face, else -1.
  double faceDistance(const Vec3& p) const {
    const Vec3 outside = ((p - wallCentre_).cwiseAbs() - wallHalf_).cwiseMax(0.0);
    int positive = 0;
    for (int a = 0; a < 3; ++a) positive += outside[a] > 0;
    return positive == 1 ? outside.maxCoeff() : -1.0;
  }
  // Camera points grazing the wall, each expected crossed in both textures.
  size_t expectGrazingPointsCrossed(const EvaluationRequest& r, const EvaluationResult& cpu,
                                    const EvaluationResult& gpu) const {
    size_t grazing = 0;
    for (size_t j = 0; j < r.tracks->size(); ++j) {
      const WorldTrack world = WorldTrack::fromRequest(r, j);
      for (int k = 1; k <= r.steps; ++k) {
        const double d = faceDistance(world.position(static_cast<double>(k) / r.steps));
        if (d < 1e-3 || d > r.cameraRadius - 1e-3) continue;
        ++grazing;
        const size_t t = cpu.visibilityTexture.index(j, k);
        EXPECT_EQ(cpu.visibilityTexture.crossed[t], 1) << "cpu, track " << j << " step " << k;
        EXPECT_EQ(gpu.visibilityTexture.crossed[t], 1) << "gpu, track " << j << " step " << k;
      }
    }
    return grazing;
  }
};

TEST_F(VulkanEvaluatorCameraRadius, ACameraGrazingAWallCloserThanTheRadiusIsCrossed) {
  std::unique_ptr<LockstepScenes> scenes = makeScenes();
  ASSERT_TRUE(scenes);
  Mat4 wall = translation(wallCentre_);
  wall.topLeftCorner<3, 3>() = Vec3(2 * wallHalf_).asDiagonal();
  scenes->addInstance(mesh_, wall, 0);
  scenes->commit();
  ASSERT_FALSE(HasFatalFailure());
  const auto reference = scenes->raysAs<BruteForceRaySnapshot>(kReference);
  ASSERT_TRUE(reference);
  const TrackSet tracks = TrackSet::sample(paritySizeConfig().tracks.count, 5.0, 13);
  CpuTrackEvaluator cpu;
  VulkanTrackEvaluator gpu;
  uint64_t crossed[2] = {0, 0};
  for (const float radius : {0.2f, 0.0f}) {
    SCOPED_TRACE(radius > 0 ? "radius 0.2 m" : "radius 0");
    EvaluationRequest r = request(tracks, true, 2.5);
    r.cameraRadius = radius;
    auto expected = cpu.evaluate(*scenes->rays(kCpu), r);
    auto actual = gpu.evaluate(*scenes->rays(kGpu), r);
    ASSERT_TRUE(expected.isOk()) << expected.status().message();
    ASSERT_TRUE(actual.isOk()) << actual.status().message();
    ParityTally tally;
    compareEvaluations(r, expected.value(), actual.value(), *reference, tally,
                       probeTopOf(*scenes->rays(kCpu), r));
    EXPECT_EQ(tally.unexplainedTexels, 0u);
    crossed[radius > 0 ? 0 : 1] = expected.value().crossedSteps;
    if (radius > 0) {
      const size_t grazing = expectGrazingPointsCrossed(r, expected.value(), actual.value());
      std::printf("wall: %zu of %zu camera points grazing it, %llu crossed steps\n", grazing,
                  tracks.size() * r.steps,
                  static_cast<unsigned long long>(expected.value().crossedSteps));
      EXPECT_GE(grazing, 20u) << "the candidates must pass the wall closer than the radius";
    }
  }
  EXPECT_GT(crossed[0], crossed[1]);
}

// Needs no device: the evaluator refuses what it cannot trace before touching one.
TEST(VulkanTrackEvaluator, RefusesASnapshotOfAnotherBackendAndABadRequest) {
  auto embree = EmbreeRayBackend::create(0);
  ASSERT_TRUE(embree.isOk()) << embree.status().message();
  auto snapshot = embree.value()->commit();
  ASSERT_TRUE(snapshot.isOk());
  const PlannerConfig config = paritySizeConfig();
  const TrackSet tracks = TrackSet::sample(16, config.tracks.tangentRadius, config.tracks.seed);
  EvaluationRequest r = requestsAlong({Vec3(0, 0, 0), Vec3(0, 0, -5)}, config, tracks, 1).front();

  VulkanTrackEvaluator gpu;
  auto refused = gpu.evaluate(*snapshot.value(), r);
  EXPECT_EQ(refused.status().code(), StatusCode::InvalidArgument);
  EXPECT_NE(refused.status().message().find("VulkanRaySnapshot"), std::string::npos)
      << refused.status().message();
  r.sphereCentres.pop_back();
  EXPECT_EQ(gpu.evaluate(*snapshot.value(), r).status().code(), StatusCode::InvalidArgument);
  EXPECT_EQ(gpu.preparationCount(), 0u);
}

#else

TEST(VulkanTrackEvaluator, ParityTests) {
  GTEST_SKIP() << "built without the Vulkan backend or the samples' scene loader";
}

#endif  // CINETRACK_VULKAN_PARITY_TESTS

}  // namespace
}  // namespace cinetrack::test
