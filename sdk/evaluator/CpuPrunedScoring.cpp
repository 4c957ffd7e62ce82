// SPDX-License-Identifier: MIT
// The pruned evaluation: tracks traced a chunk of steps at a time against the bound of
// the five cheapest exact totals.
#include <algorithm>
#include <cstring>
#include <utility>

#include "sdk/costs/TrackCostAccumulator.h"
#include "sdk/evaluator/CpuEvaluation.h"

namespace cinetrack {
namespace detail {
namespace {

// ---- Pruned evaluation --------------------------------------------------------------
//
// A track's total is the sum of its ray costs (occlusion, collision: non-negative) and
// its other costs (distance range, view angle, distance change, transition), which need
// no ray. A crossed step (its sweep ray hit, or its inside probe read Collided) raises
// the step's collision count, a ray cost traced with the step's target rays, so it is
// non-negative too; so does a step near the target its occlusion count (known before
// its rays, counted once they are traced). So the other costs alone bound the total
// from below, and so does the sum over any set of traced steps taken in step order:
// rounded addition is monotonic in each operand, so putting the missing non-negative
// terms back into the running sum never lowers it, and the final total is computed by
// exactly the expression the exhaustive path uses
// (TrackCostAccumulator's order of operations, split into its ray and non-ray
// accumulators, which never mix before finish()). A track whose bound exceeds the
// fifth-cheapest exact total found so far cannot be among the five cheapest, and tracing
// it stops. Strictly exceeds: a track that ties is traced in full, so ties still go to
// the lowest index. The argmin and the five cheapest totals are therefore exactly the
// exhaustive ones, whatever the order in which workers finish; only how many rays were
// saved depends on it.
//
// The adaptive-scale histograms count every histogramStride-th step (k % stride == 0)
// of every track, traced first. Steps along one track are strongly correlated and
// tracks are not, so this subsample follows the exhaustive histograms far more closely
// than every stride-th track traced in full, for the same number of rays (stride 4, the
// four scenes' replayed plans at 300 x 50, FourScenes/PruningReplay.*: the next scales
// within 5 % in 107 of 120, against 60 of 120 for every 4th track; docs/BENCHMARKS.md).
// Those steps also start every track's bound, with their target rays alone. A step's
// crossing rays (its sweep, probe and clearance rays: 16 of 36 at the default camera
// radius) can only raise its collision count from the collided target rays to N
// (TrackCostAccumulator::collisionCount), so a step whose crossing rays are not yet
// traced counts as not crossed, a lower bound. In phase two a track traces the target
// rays of its other steps, then every step's crossing rays, a chunk at a time, for as
// long as its bound allows; it is exact only when every ray of every step is known.

// Steps looked at between two looks at the bound: 4 steps' target rays (80) or crossing
// rays (64 at the default radius), enough to fill packets, few enough to stop soon after
// the bound is passed. DefaultPlanVsFloor's plan (stride 4, one thread) casts 1.287 M
// rays with 8 steps, 1.270 M with 4 and 1.265 M with 2, which looks twice as often.
constexpr int kStepsPerChunk = 4;

// The ray half of TrackCostAccumulator, summed the same way.
struct RaySums {
  double occlusion = 0;
  double collision = 0;
};

// TrackCostAccumulator::finish() with the ray sums put back into the non-ray breakdown.
CostBreakdown withRaySums(const CostBreakdown& nonRay, const RaySums& sums, const CostWeights& w) {
  CostBreakdown c = nonRay;
  c.occlusion = w.occlusion * sums.occlusion;
  c.collision = w.collision * sums.collision;
  c.total = c.sum();
  return c;
}

// The ray sums over the traced steps, in step order, with TrackCostAccumulator::addStep's
// expressions; complete says whether every step was traced (the sums are then exact).
RaySums knownRaySums(const PlanContext& plan, const KnownStep* known, bool& complete) {
  const double inverseSamples = 1.0 / plan.samples;
  RaySums sums;
  complete = true;
  for (int k = 1; k <= plan.steps; ++k) {
    const KnownStep& step = known[k - 1];
    if (!step.crossingKnown) complete = false;
    if (!step.known) {
      complete = false;
      continue;
    }
    const int collided = step.collided;
    sums.occlusion += TrackCostAccumulator::occlusionCount(step.occluded, collided,
                                                           step.nearTarget != 0, plan.samples) *
                      inverseSamples * plan.weightDt[k];
    sums.collision +=
        TrackCostAccumulator::collisionCount(collided, step.crossed != 0, plan.samples) *
        inverseSamples * plan.weightDt[k];
  }
  return sums;
}

// What one traceSteps call traces of one track: the target rays of targetSteps and the
// sweep, probe and clearance rays (the crossing rays) of crossingSteps, each list ascending.
struct StepLists {
  const int* targetSteps = nullptr;
  int targetCount = 0;
  const int* crossingSteps = nullptr;
  int crossingCount = 0;
};

// Where each part of a packed batch starts (traceSteps).
struct PackedSteps {
  RayQuery* targets;
  RayQuery* sweeps;
  RayQuery* probes;
  RayQuery* clearances;
};

// The index range [begin, end) of an ascending step list that falls in [first, last].
std::pair<int, int> stepsWithin(const int* steps, int n, int first, int last) {
  const int* begin = std::lower_bound(steps, steps + n, first);
  const int* end = std::upper_bound(begin, steps + n, last);
  return {static_cast<int>(begin - steps), static_cast<int>(end - steps)};
}

// Classifies a packed batch of count rays into classes, laid out as the rays are: in one
// call when every step traces one snapshot, else each motion-slice run's steps against
// its slice. A run's steps are contiguous in every part of the batch, the lists being
// ascending, so each ray meets the snapshot the exhaustive evaluation traces it against.
void classifyPacked(const PlanContext& plan, const StepLists& lists, const PackedSteps& batch,
                    size_t count, RayClass* classes) {
  const float epsilon = plan.request.rayEpsilon;
  if (plan.sliceRuns.size() == 1) {
    plan.sceneOf(plan.sliceRuns.front())
        .classifyOnCallingThread(batch.targets, count, epsilon, classes);
    return;
  }
  const auto samples = static_cast<size_t>(plan.samples);
  const auto clearance = static_cast<size_t>(plan.clearanceRays);
  const auto classify = [&](const RaySnapshot& slice, RayQuery* rays, size_t n) {
    if (n > 0) slice.classifyOnCallingThread(rays, n, epsilon, classes + (rays - batch.targets));
  };
  for (const EvaluationRequest::SliceRun& run : plan.sliceRuns) {
    const RaySnapshot& slice = plan.sceneOf(run);
    const auto [t0, t1] = stepsWithin(lists.targetSteps, lists.targetCount, run.first, run.last);
    classify(slice, batch.targets + t0 * samples, (t1 - t0) * samples);
    const auto [c0, c1] =
        stepsWithin(lists.crossingSteps, lists.crossingCount, run.first, run.last);
    if (plan.swept) classify(slice, batch.sweeps + c0, c1 - c0);
    classify(slice, batch.probes + c0, c1 - c0);
    classify(slice, batch.clearances + c0 * clearance, (c1 - c0) * clearance);
  }
}

// Traces the lists' rays (classifyPacked), packed as CpuScratch's batches are: the
// target rays step by step (written in place, where their targets already are), then
// the sweeps, the probes and the clearance rays of the crossing steps.
void traceSteps(const PlanContext& plan, const Vec3* positions, const StepLists& lists,
                CpuScratch& scratch, Tally& tally, KnownStep* known,
                const StepBins* binsForHistograms) {
  const int samples = plan.samples;
  const int nTargets = lists.targetCount, nCrossings = lists.crossingCount;
  RayQuery* packed = scratch.gathered.data();
  RayQuery* sweeps = packed + static_cast<size_t>(nTargets) * samples;
  RayQuery* probes = sweeps + (plan.swept ? nCrossings : 0);
  RayQuery* clearances = probes + nCrossings;
  for (int i = 0; i < nTargets; ++i) {
    const int k = lists.targetSteps[i];
    RayQuery* slot = scratch.rays.data() + static_cast<size_t>(k - 1) * samples;
    writeTargetOrigins(plan, positions, k, slot);
    std::memcpy(packed + static_cast<size_t>(i) * samples, slot, samples * sizeof(RayQuery));
  }
  for (int i = 0; i < nCrossings; ++i) {
    const int k = lists.crossingSteps[i];
    if (plan.swept) writeSweep(plan, positions, k, sweeps[i]);
    writeProbe(plan, positions, k, probes[i]);
    writeClearance(plan, positions, k, clearances + static_cast<size_t>(i) * plan.clearanceRays);
  }
  const size_t count = static_cast<size_t>(nTargets) * samples +
                       static_cast<size_t>(nCrossings) * (plan.raysPerStep - samples);
  const PackedSteps batch{packed, sweeps, probes, clearances};
  classifyPacked(plan, lists, batch, count, scratch.classes.data());
  tally.rays += count;
  const RayClass* classes = scratch.classes.data();
  for (int i = 0; i < nTargets; ++i) {
    const int k = lists.targetSteps[i];
    const StepClasses c = countTargetRays(plan, classes + static_cast<size_t>(i) * samples);
    tally.occluded += c.occluded;
    tally.collided += c.collided;
    KnownStep& step = known[k - 1];
    step.occluded = static_cast<uint8_t>(c.occluded);
    step.collided = static_cast<uint8_t>(c.collided);
    step.known = 1;
    if (binsForHistograms) addToHistograms(plan, binsForHistograms[k - 1], c, tally);
  }
  const RayClass* sweepClasses = classes + (sweeps - packed);
  const RayClass* probeClasses = classes + (probes - packed);
  const RayClass* clearanceClasses = classes + (clearances - packed);
  for (int i = 0; i < nCrossings; ++i) {
    const bool crossed = isCrossed(plan, plan.swept ? &sweepClasses[i] : nullptr, probeClasses[i],
                                   clearanceClasses + static_cast<size_t>(i) * plan.clearanceRays);
    tally.crossed += crossed ? 1 : 0;
    KnownStep& step = known[lists.crossingSteps[i] - 1];
    step.crossed = crossed ? 1 : 0;
    step.crossingKnown = 1;
  }
}

}  // namespace

// Phase one of a pruned plan: a track's camera points, kept for its tracing, and its
// non-ray costs; then its histogram steps, traced, which make its first bound.
void placeAndSampleTrack(const PlanContext& plan, size_t track, PrunedBuffers& buffers, int stride,
                         CpuScratch& scratch, Tally& tally) {
  const EvaluationRequest& r = plan.request;
  const int steps = plan.steps;
  Vec3* positions = &buffers.positions[track * (static_cast<size_t>(steps) + 1)];
  KnownStep* known = &buffers.steps[track * static_cast<size_t>(steps)];
  const Vec3 sampledTangent = placeCameraPoints(plan, track, positions);
  TrackCostAccumulator costs(r.costs, plan.samples);
  costs.start(r.sphereCentres[0] - positions[0]);
  for (int k = 1; k <= steps; ++k) {
    const Vec3 view = r.sphereCentres[k] - positions[k];
    costs.addStep(view, 0, 0, false, plan.weightDt[k]);
    known[k - 1] = KnownStep{};
    known[k - 1].nearTarget = costs.isNearTarget(view.norm()) ? 1 : 0;
  }
  buffers.nonRay[track] = costs.finish(transitionOf(plan, sampledTangent));

  int* sampled = scratch.stepList.data();
  int n = 0;
  for (int k = stride; k <= steps; k += stride) sampled[n++] = k;
  if (n > 0) {
    StepLists lists;
    lists.targetSteps = sampled;
    lists.targetCount = n;
    traceSteps(plan, positions, lists, scratch, tally, known,
               &plan.prepared.bins[track * static_cast<size_t>(steps)]);
  }
  bool complete = false;
  plan.result.costs[track] =
      withRaySums(buffers.nonRay[track], knownRaySums(plan, known, complete), r.costs.weights);
}

// Phase two: traces the target rays not yet traced, then the crossing rays, chunk by
// chunk in step order, and stops once the track's bound exceeds the fifth-cheapest exact
// total. Marks the track exact when every ray of every step is known.
void traceRestOfTrack(const PlanContext& plan, size_t track, PrunedBuffers& buffers,
                      CpuScratch& scratch, Tally& tally, FiveCheapest& fiveCheapest,
                      std::vector<uint8_t>& exact) {
  const int steps = plan.steps;
  const CostWeights& w = plan.request.costs.weights;
  const Vec3* positions = &buffers.positions[track * (static_cast<size_t>(steps) + 1)];
  KnownStep* known = &buffers.steps[track * static_cast<size_t>(steps)];
  const CostBreakdown& nonRay = buffers.nonRay[track];
  // Phase one never traces a crossing ray, so no track is exact yet.
  if (plan.result.costs[track].total > fiveCheapest.bound()) return;

  // The target rays first, then the crossing rays: most tracks that cannot win are
  // told by their occlusion, and never cast their crossing rays. The last chunk traced
  // completes the track, and its sum is the exact total.
  int chunk[kStepsPerChunk];
  for (const bool crossingPass : {false, true}) {
    for (int first = 1; first <= steps; first += kStepsPerChunk) {
      const int last = std::min(steps, first + kStepsPerChunk - 1);
      StepLists lists;
      int& n = crossingPass ? lists.crossingCount : lists.targetCount;
      (crossingPass ? lists.crossingSteps : lists.targetSteps) = chunk;
      for (int k = first; k <= last; ++k)
        if (!(crossingPass ? known[k - 1].crossingKnown : known[k - 1].known)) chunk[n++] = k;
      if (n == 0) continue;
      traceSteps(plan, positions, lists, scratch, tally, known, nullptr);
      bool complete = false;
      const CostBreakdown sum = withRaySums(nonRay, knownRaySums(plan, known, complete), w);
      plan.result.costs[track] = sum;
      if (complete) {
        exact[track] = 1;
        fiveCheapest.offer(sum.total);
        return;
      }
      if (sum.total > fiveCheapest.bound()) return;
    }
  }
}

// The argmin over exact costs only, ties to the lowest index: the exhaustive rule on the
// tracks whose cost is known (the true argmin always is, see above).
size_t lowestExactCostTrack(const std::vector<CostBreakdown>& costs,
                            const std::vector<uint8_t>& exact) {
  size_t best = costs.size();
  for (size_t j = 0; j < costs.size(); ++j)
    if (exact[j] && (best == costs.size() || costs[j].total < costs[best].total)) best = j;
  return best == costs.size() ? 0 : best;
}

}  // namespace detail
}  // namespace cinetrack
