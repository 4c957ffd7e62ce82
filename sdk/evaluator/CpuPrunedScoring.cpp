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
// The adaptive-scale histograms count every histogramStride-th target ray of every step
// of every track (EvaluationRequest::isHistogramRay), traced first. The rays of one step
// leave one camera point and mostly agree, and the bins are by camera point, so this
// subsample follows the exhaustive histograms far more closely than whole steps or whole
// tracks taken every stride-th, for the same number of rays (the four scenes' replayed
// plans at 300 x 50, FourScenes/PruningReplay.*: at stride 8 the next scales within 5 %
// in 112 of 120, against 93 for every 8th step and 107 for every 4th;
// docs/BENCHMARKS.md). Those rays also start every track's bound: a step's counts among
// the n of its rays traced so far are a lower bound of its full counts, and so of its
// ray costs (TrackCostAccumulator::occlusionCount with n samples: near the target, the n
// traced rays less their collided ones). A step's crossing rays (its sweep, probe and
// clearance rays: 16 of 36 at the default camera radius) can only raise its collision
// count from the collided target rays to N (TrackCostAccumulator::collisionCount), so a
// step whose crossing rays are not yet traced counts as not crossed, a lower bound too.
// In phase two a track traces the rest of its target rays, then every step's crossing
// rays, a chunk at a time, for as long as its bound allows; it is exact only when every
// ray of every step is known.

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
    if (!step.crossingKnown || step.knownRays < plan.samples) complete = false;
    const int collided = step.collided;
    // With every ray known, TrackCostAccumulator::addStep's own terms; before, lower
    // ones (a step with none known adds zero, which leaves the sum as it is).
    sums.occlusion += TrackCostAccumulator::occlusionCount(step.occluded, collided,
                                                           step.nearTarget != 0, step.knownRays) *
                      inverseSamples * plan.weightDt[k];
    sums.collision +=
        TrackCostAccumulator::collisionCount(collided, step.crossed != 0, plan.samples) *
        inverseSamples * plan.weightDt[k];
  }
  return sums;
}

// Which target rays of a step a traceSteps call traces: its histogram rays
// (EvaluationRequest::isHistogramRay), or the others once those are known.
enum class TargetRays { Histogram, Remaining };

// What one traceSteps call traces of one track: those target rays of targetSteps and the
// sweep, probe and clearance rays (the crossing rays) of crossingSteps, each list ascending.
struct StepLists {
  const int* targetSteps = nullptr;
  int targetCount = 0;
  TargetRays targetRays = TargetRays::Histogram;
  const int* crossingSteps = nullptr;
  int crossingCount = 0;
};

// Where each part of a packed batch starts (traceSteps); the target rays of the i-th
// target step are targets[targetStart[i]] up to targets[targetStart[i + 1]].
struct PackedSteps {
  RayQuery* targets;
  const int* targetStart;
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
  const auto clearance = static_cast<size_t>(plan.clearanceRays);
  const auto classify = [&](const RaySnapshot& slice, RayQuery* rays, size_t n) {
    if (n > 0) slice.classifyOnCallingThread(rays, n, epsilon, classes + (rays - batch.targets));
  };
  for (const EvaluationRequest::SliceRun& run : plan.sliceRuns) {
    const RaySnapshot& slice = plan.sceneOf(run);
    const auto [t0, t1] = stepsWithin(lists.targetSteps, lists.targetCount, run.first, run.last);
    classify(slice, batch.targets + batch.targetStart[t0],
             static_cast<size_t>(batch.targetStart[t1] - batch.targetStart[t0]));
    const auto [c0, c1] =
        stepsWithin(lists.crossingSteps, lists.crossingCount, run.first, run.last);
    if (plan.swept) classify(slice, batch.sweeps + c0, c1 - c0);
    classify(slice, batch.probes + c0, c1 - c0);
    classify(slice, batch.clearances + c0 * clearance, (c1 - c0) * clearance);
  }
}

// Packs the lists' target rays of step k, from its slot (whose targets are in place,
// CpuScratch::prepareFor), with the step's camera point as their origin; returns how many.
int packTargetRays(const PlanContext& plan, const Vec3* positions, int k, TargetRays which,
                   const RayQuery* slot, RayQuery* packed) {
  float camera[3];
  roundToFloat(positions[k], camera);
  int n = 0;
  const auto pack = [&](int s) {
    packed[n] = slot[s];
    std::memcpy(packed[n].origin, camera, sizeof camera);
    ++n;
  };
  const int stride = plan.request.answeredHistogramStride();
  const int first = EvaluationRequest::firstHistogramRay(k, stride);
  if (which == TargetRays::Histogram) {
    for (int s = first; s < plan.samples; s += stride) pack(s);
    return n;
  }
  for (int s = 0, next = first; s < plan.samples; ++s) {
    if (s == next)
      next += stride;
    else
      pack(s);
  }
  return n;
}

// Traces the lists' rays (classifyPacked), packed as CpuScratch's batches are: the
// target rays step by step, then the sweeps, the probes and the clearance rays of the
// crossing steps. Adds the target rays' counts to the steps' known ones, and with
// binsForHistograms counts them in the histograms.
void traceSteps(const PlanContext& plan, const Vec3* positions, const StepLists& lists,
                CpuScratch& scratch, Tally& tally, KnownStep* known,
                const StepBins* binsForHistograms) {
  const int nTargets = lists.targetCount, nCrossings = lists.crossingCount;
  RayQuery* packed = scratch.gathered.data();
  int* targetStart = scratch.stepRayStart.data();
  int nTargetRays = 0;
  for (int i = 0; i < nTargets; ++i) {
    const int k = lists.targetSteps[i];
    const RayQuery* slot = scratch.rays.data() + static_cast<size_t>(k - 1) * plan.samples;
    targetStart[i] = nTargetRays;
    nTargetRays += packTargetRays(plan, positions, k, lists.targetRays, slot, packed + nTargetRays);
  }
  targetStart[nTargets] = nTargetRays;
  RayQuery* sweeps = packed + nTargetRays;
  RayQuery* probes = sweeps + (plan.swept ? nCrossings : 0);
  RayQuery* clearances = probes + nCrossings;
  for (int i = 0; i < nCrossings; ++i) {
    const int k = lists.crossingSteps[i];
    if (plan.swept) writeSweep(plan, positions, k, sweeps[i]);
    writeProbe(plan, positions, k, probes[i]);
    writeClearance(plan, positions, k, clearances + static_cast<size_t>(i) * plan.clearanceRays);
  }
  const size_t count = static_cast<size_t>(nTargetRays) +
                       static_cast<size_t>(nCrossings) * (plan.raysPerStep - plan.samples);
  const PackedSteps batch{packed, targetStart, sweeps, probes, clearances};
  classifyPacked(plan, lists, batch, count, scratch.classes.data());
  tally.rays += count;
  const RayClass* classes = scratch.classes.data();
  for (int i = 0; i < nTargets; ++i) {
    const int k = lists.targetSteps[i];
    const int n = targetStart[i + 1] - targetStart[i];
    // A few rays a step in phase one: a plain loop, inlined, beats countTargetRays' call.
    StepClasses c;
    for (const RayClass* ray = classes + targetStart[i]; ray != classes + targetStart[i + 1];
         ++ray) {
      c.occluded += *ray == RayClass::Occluded;
      c.collided += *ray == RayClass::Collided;
    }
    tally.occluded += c.occluded;
    tally.collided += c.collided;
    KnownStep& step = known[k - 1];
    step.occluded = static_cast<uint8_t>(step.occluded + c.occluded);
    step.collided = static_cast<uint8_t>(step.collided + c.collided);
    step.knownRays = static_cast<uint8_t>(step.knownRays + n);
    if (binsForHistograms) addToHistograms(binsForHistograms[k - 1], c, n, tally);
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
// non-ray costs; then its histogram rays, traced, which make its first bound.
void placeAndSampleTrack(const PlanContext& plan, size_t track, PrunedBuffers& buffers,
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

  int* everyStep = scratch.stepList.data();
  for (int k = 1; k <= steps; ++k) everyStep[k - 1] = k;
  StepLists lists;
  lists.targetSteps = everyStep;
  lists.targetCount = steps;
  lists.targetRays = TargetRays::Histogram;
  traceSteps(plan, positions, lists, scratch, tally, known,
             &plan.prepared.bins[track * static_cast<size_t>(steps)]);
  bool complete = false;
  plan.result.costs[track] =
      withRaySums(buffers.nonRay[track], knownRaySums(plan, known, complete), r.costs.weights);
}

// Phase two: traces the target rays not yet traced (every step's histogram rays are, by
// phase one), then the crossing rays, chunk by chunk in step order, and stops once the
// track's bound exceeds the fifth-cheapest exact total. Marks the track exact when every
// ray of every step is known.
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
      lists.targetRays = TargetRays::Remaining;
      int& n = crossingPass ? lists.crossingCount : lists.targetCount;
      (crossingPass ? lists.crossingSteps : lists.targetSteps) = chunk;
      for (int k = first; k <= last; ++k) {
        const KnownStep& step = known[k - 1];
        if (crossingPass ? !step.crossingKnown : step.knownRays < plan.samples) chunk[n++] = k;
      }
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
