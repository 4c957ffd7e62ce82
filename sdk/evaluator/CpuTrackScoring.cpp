// SPDX-License-Identifier: MIT
// A whole track traced and scored: the exhaustive evaluation, and the pieces the pruned
// one shares (camera points, the rays of a step, the classes of a step).
#include <cstring>

#include "sdk/costs/CostTerms.h"
#include "sdk/costs/TrackCostAccumulator.h"
#include "sdk/evaluator/CpuEvaluation.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"

namespace cinetrack {
namespace detail {
namespace {

// Occluded and collided among n classes. The classes are the bytes 0, 1, 2, so bit 0
// marks occluded and bit 1 collided; eight at a time, a multiply adds up the eight
// masked bytes (each 0 or 1) into the top byte.
void countClasses(const RayClass* classes, int n, int& occluded, int& collided) {
  static_assert(sizeof(RayClass) == 1 && static_cast<int>(RayClass::Occluded) == 1 &&
                    static_cast<int>(RayClass::Collided) == 2,
                "countClasses reads classes as the bytes 0, 1, 2");
  constexpr uint64_t kLowBits = 0x0101010101010101ull;
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t bytes = 0;
    std::memcpy(&bytes, classes + i, 8);
    occluded += static_cast<int>(((bytes & kLowBits) * kLowBits) >> 56);
    collided += static_cast<int>((((bytes >> 1) & kLowBits) * kLowBits) >> 56);
  }
  for (; i < n; ++i) {
    occluded += classes[i] == RayClass::Occluded;
    collided += classes[i] == RayClass::Collided;
  }
}

}  // namespace

// What changes from track to track in step k's rays: the origins of its N target rays
// (their targets are in place, CpuScratch::prepareFor), its sweep ray, from the camera
// point before the step to the step's own, and its inside probe, up from the step's
// camera point; all rounded to float exactly as the target rays' origins are.
void writeTargetOrigins(const PlanContext& plan, const Vec3* positions, int k, RayQuery* rays) {
  float camera[3];
  roundToFloat(positions[k], camera);
  for (int s = 0; s < plan.samples; ++s) std::memcpy(rays[s].origin, camera, sizeof camera);
}
void writeSweep(const PlanContext& plan, const Vec3* positions, int k, RayQuery& ray) {
  roundToFloat(positions[k - 1], ray.origin);
  roundToFloat(positions[k], ray.target);
  sweptEndWithRadius(ray.origin, ray.target, plan.cameraRadius);
}
void writeProbe(const PlanContext& plan, const Vec3* positions, int k, RayQuery& ray) {
  float camera[3];
  roundToFloat(positions[k], camera);
  ray = insideProbe(camera, plan.probeTopY);
}
void writeClearance(const PlanContext& plan, const Vec3* positions, int k, RayQuery* rays) {
  float camera[3];
  roundToFloat(positions[k], camera);
  for (int i = 0; i < plan.clearanceRays; ++i) rays[i] = clearanceRay(camera, i, plan.cameraRadius);
}

StepClasses countTargetRays(const RayClass* targetClasses, int count) {
  StepClasses c;
  countClasses(targetClasses, count, c.occluded, c.collided);
  return c;
}

bool isCrossed(const PlanContext& plan, const RayClass* sweepClass, RayClass probeClass,
               const RayClass* clearanceClasses) {
  bool crossed = (sweepClass && *sweepClass != RayClass::Visible) || probeSaysInside(probeClass);
  for (int i = 0; i < plan.clearanceRays; ++i)
    crossed = crossed || clearanceSaysTouching(clearanceClasses[i]);
  return crossed;
}

StepClasses countStep(const PlanContext& plan, const RayClass* targetClasses,
                      const RayClass* sweepClass, RayClass probeClass,
                      const RayClass* clearanceClasses) {
  StepClasses c = countTargetRays(targetClasses, plan.samples);
  c.crossed = isCrossed(plan, sweepClass, probeClass, clearanceClasses);
  return c;
}

// Target rays only (docs/DESIGN.md#adaptive-scale, the paper's rule): a crossing is not a ray to
// the target, and says nothing about how far out along a half-axis the target stays visible.
void addToHistograms(const StepBins& bins, const StepClasses& c, int rays, Tally& tally) {
  const auto fails = static_cast<uint64_t>(c.occluded + c.collided);
  const uint64_t successes = static_cast<uint64_t>(rays) - fails;
  if (bins.x >= 0) {
    tally.fail[bins.x] += fails;
    tally.success[bins.x] += successes;
  }
  if (bins.y >= 0) {
    tally.fail[bins.y] += fails;
    tally.success[bins.y] += successes;
  }
}

// Camera points k = 0..steps: M(p(u_k)) plus the continuity rule's correction, by
// WorldTrack::position's own expression. Returns the sampled start tangent,
// which the transition cost needs.
Vec3 placeCameraPoints(const PlanContext& plan, size_t track, Vec3* positions) {
  const EvaluationRequest& r = plan.request;
  const CpuPreparedTracks& prepared = plan.prepared;
  const Vec3* canonical = &prepared.canonicalPositions[track * (plan.steps + 1)];
  const CanonicalTrack& sampled = prepared.key.tracks[track];
  const StartContinuity::Corrections c =
      plan.continuity.corrections(sampled, r.transform, r.playedVelocity, r.playedAcceleration);
  for (int k = 0; k <= plan.steps; ++k)
    positions[k] =
        StartContinuity::corrected(r.transform.toWorld(canonical[k]), plan.continuityWeights[k], c);
  return WorldTrack::sampledStartTangent(sampled, r.transform);
}

double transitionOf(const PlanContext& plan, const Vec3& sampledTangent) {
  return plan.scoreTransition
             ? startCost(plan.request.playedVelocity, sampledTangent / plan.horizon,
                         plan.request.costs.weights.transition,
                         plan.request.costs.weights.velocityChange)
             : 0.0;
}

namespace {

// Step k's target rays, its sweep, its probe and its clearance rays in the scratch's
// layout (CpuScratch).
struct TrackRays {
  RayQuery* targets;
  RayQuery* sweeps;
  RayQuery* probes;
  RayQuery* clearances;
};

TrackRays writeTrackRays(const PlanContext& plan, const Vec3* positions, CpuScratch& scratch) {
  const int steps = plan.steps;
  RayQuery* rays = scratch.rays.data();
  RayQuery* sweeps = rays + static_cast<size_t>(steps) * plan.samples;
  RayQuery* probes = sweeps + (plan.swept ? steps : 0);
  RayQuery* clearances = probes + steps;
  for (int k = 1; k <= steps; ++k) {
    writeTargetOrigins(plan, positions, k, rays + static_cast<size_t>(k - 1) * plan.samples);
    if (plan.swept) writeSweep(plan, positions, k, sweeps[k - 1]);
    writeProbe(plan, positions, k, probes[k - 1]);
    writeClearance(plan, positions, k,
                   clearances + static_cast<size_t>(k - 1) * plan.clearanceRays);
  }
  return {rays, sweeps, probes, clearances};
}

// Classifies a track's rays into scratch.classes, laid out as the rays are.
void classifyTrack(const PlanContext& plan, const TrackRays& rays, CpuScratch& scratch) {
  const float epsilon = plan.request.rayEpsilon;
  const int steps = plan.steps;
  if (plan.sliceRuns.size() == 1) {
    // One run, which is the scene itself unless every step traces one motion slice.
    plan.sceneOf(plan.sliceRuns.front())
        .classifyOnCallingThread(rays.targets, static_cast<size_t>(steps) * plan.raysPerStep,
                                 epsilon, scratch.classes.data());
    return;
  }
  // The same rays and classes, a run of steps at a time: target rays, then the run's
  // sweep rays, then its probes, then its clearance rays, each against the run's slice.
  RayClass* targetOut = scratch.classes.data();
  RayClass* sweepOut = targetOut + (rays.sweeps - rays.targets);
  RayClass* probeOut = targetOut + (rays.probes - rays.targets);
  RayClass* clearanceOut = targetOut + (rays.clearances - rays.targets);
  const size_t perStep = static_cast<size_t>(plan.clearanceRays);
  for (const EvaluationRequest::SliceRun& run : plan.sliceRuns) {
    const RaySnapshot& slice = plan.sceneOf(run);
    const size_t first = static_cast<size_t>(run.first - 1);
    const size_t count = static_cast<size_t>(run.last - run.first + 1);
    slice.classifyOnCallingThread(rays.targets + first * plan.samples, count * plan.samples,
                                  epsilon, targetOut + first * plan.samples);
    if (plan.swept)
      slice.classifyOnCallingThread(rays.sweeps + first, count, epsilon, sweepOut + first);
    slice.classifyOnCallingThread(rays.probes + first, count, epsilon, probeOut + first);
    if (perStep > 0)
      slice.classifyOnCallingThread(rays.clearances + first * perStep, count * perStep, epsilon,
                                    clearanceOut + first * perStep);
  }
}

}  // namespace

void scoreTrack(const PlanContext& plan, size_t track, CpuScratch& scratch, Tally& tally) {
  const EvaluationRequest& r = plan.request;
  const int steps = plan.steps;
  const StepBins* bins = &plan.prepared.bins[track * steps];
  Vec3* positions = scratch.positions.data();
  const Vec3 sampledTangent = placeCameraPoints(plan, track, positions);
  const TrackRays rays = writeTrackRays(plan, positions, scratch);
  classifyTrack(plan, rays, scratch);

  const RayClass* classes = scratch.classes.data();
  const RayClass* sweepClasses = classes + (rays.sweeps - rays.targets);
  const RayClass* probeClasses = classes + (rays.probes - rays.targets);
  const RayClass* clearanceClasses = classes + (rays.clearances - rays.targets);
  VisibilityTexture& texture = plan.result.visibilityTexture;
  TrackCostAccumulator costs(r.costs, plan.samples);
  costs.start(r.sphereCentres[0] - positions[0]);
  for (int k = 1; k <= steps; ++k, classes += plan.samples) {
    const StepClasses c =
        countStep(plan, classes, plan.swept ? &sweepClasses[k - 1] : nullptr, probeClasses[k - 1],
                  clearanceClasses + static_cast<size_t>(k - 1) * plan.clearanceRays);
    if (r.wantVisibilityTexture) {
      const size_t texel = texture.index(track, k);
      texture.occluded[texel] = static_cast<uint8_t>(c.occluded);
      texture.collided[texel] = static_cast<uint8_t>(c.collided);
      texture.crossed[texel] = c.crossed ? 1 : 0;
    }
    addToHistograms(bins[k - 1], c, plan.samples, tally);
    tally.occluded += c.occluded;
    tally.collided += c.collided;
    tally.crossed += c.crossed;
    costs.addStep(r.sphereCentres[k] - positions[k], c.occluded, c.collided, c.crossed,
                  plan.weightDt[k]);
  }
  plan.result.costs[track] = costs.finish(transitionOf(plan, sampledTangent));
}

}  // namespace detail
}  // namespace cinetrack
