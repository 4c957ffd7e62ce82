// SPDX-License-Identifier: MIT
#include "sdk/evaluator/CpuTrackEvaluator.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include "sdk/costs/CostTerms.h"
#include "sdk/costs/TimeWeight.h"
#include "sdk/costs/TrackCostAccumulator.h"
#include "sdk/evaluator/PreparedTrackSetKey.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/ray/InsideProbe.h"

namespace cinetrack {
namespace detail {

// Where one step's rays are counted in the histograms: flat index (halfAxis * R + bin)
// on an x and on a y half-axis, -1 for a point on that axis.
struct StepBins {
  int16_t x;
  int16_t y;
};

// What depends only on the track set, the step count and the histogram binning:
// canonical coordinates do not move with the transform, so neither do their bins.
struct CpuPreparedTracks {
  PreparedTrackSetKey key;  // what the preparation is valid for
  std::vector<Vec3> canonicalPositions;  // track-major, k = 0..steps
  std::vector<StepBins> bins;            // track-major, k = 1..steps
};

// One worker's buffers for one track, grown to the largest plan seen and then reused:
// the hot loop allocates nothing. Every track of a plan casts to the same targets, so
// they are written into the ray buffer once per plan and each track only rewrites the
// origins (and both ends of its sweep rays and inside probes).
//
// Layout of a batch: the target rays of its steps, step-major, then with swept collision
// one sweep ray per step in the same order, then one inside probe per step in the same
// order. Kept apart because a 16-ray packet of target rays shares one origin and a
// narrow cone of directions, which Embree traverses far faster than a packet that mixes
// in a sweep (interleaved, the sweeps cost 23 % of plan time for 5 % of the rays;
// docs/BENCHMARKS.md); the probes, all parallel, make coherent packets of their own.
// `rays` holds a whole track so laid out; the pruned path packs the steps it traces into
// `gathered` the same way.
struct CpuScratch {
  std::vector<Vec3> positions;     // k = 0..steps
  std::vector<RayQuery> rays;      // steps * raysPerStep
  std::vector<RayQuery> gathered;  // pruned plans: the steps traced together, packed
  std::vector<int> stepList;       // pruned plans: which steps those are
  std::vector<RayClass> classes;
  uint64_t targetsOfPlan = 0;  // the plan whose targets `rays` holds, 0 = none

  void prepareFor(uint64_t plan, const std::vector<float>& targets, int steps, int samples,
                  int raysPerStep) {
    const size_t rayCount = static_cast<size_t>(steps) * raysPerStep;
    if (positions.size() < static_cast<size_t>(steps) + 1) positions.resize(steps + 1);
    if (rays.size() < rayCount) rays.resize(rayCount);
    if (gathered.size() < rayCount) gathered.resize(rayCount);
    if (stepList.size() < static_cast<size_t>(steps)) stepList.resize(steps);
    if (classes.size() < rayCount) classes.resize(rayCount);
    if (targetsOfPlan == plan) return;
    const float* target = targets.data();
    for (int k = 0; k < steps; ++k)
      for (int s = 0; s < samples; ++s, target += 3)
        std::memcpy(rays[static_cast<size_t>(k) * samples + s].target, target, 3 * sizeof(float));
    targetsOfPlan = plan;
  }
};

// One step of one track in a pruned plan, once traced.
struct KnownStep {
  uint8_t occluded = 0;
  uint8_t collided = 0;
  uint8_t crossed = 0;
  uint8_t known = 0;
};

// What a pruned plan keeps per track, track-major: camera points (k = 0..steps), the
// steps traced so far (k = 1..steps) and the non-ray costs.
struct PrunedBuffers {
  std::vector<Vec3> positions;
  std::vector<KnownStep> steps;
  std::vector<CostBreakdown> nonRay;
};

struct CpuWorkspace {
  tbb::enumerable_thread_specific<CpuScratch> scratch;
  // One set of pruned-plan buffers per concurrent plan, kept for the next.
  std::mutex pruneMutex;
  std::vector<PrunedBuffers> spareBuffers;

  PrunedBuffers takeBuffers() {
    std::lock_guard<std::mutex> lock(pruneMutex);
    if (spareBuffers.empty()) return {};
    PrunedBuffers out = std::move(spareBuffers.back());
    spareBuffers.pop_back();
    return out;
  }
  void giveBuffers(PrunedBuffers&& buffers) {
    std::lock_guard<std::mutex> lock(pruneMutex);
    spareBuffers.push_back(std::move(buffers));
  }
};

}  // namespace detail

namespace {

using detail::CpuPreparedTracks;
using detail::CpuScratch;
using detail::KnownStep;
using detail::PrunedBuffers;
using detail::StepBins;

// One worker's share of the plan-wide integer sums.
struct Tally {
  std::vector<uint64_t> fail;
  std::vector<uint64_t> success;
  uint64_t occluded = 0;
  uint64_t collided = 0;
  uint64_t crossed = 0;  // steps whose sweep ray hit or whose probe read inside
  uint64_t rays = 0;     // cast (pruned plans; the exhaustive count is known in advance)
};

// What every track's scoring reads, shared by all workers, and where it writes.
struct PlanContext {
  uint64_t serial;  // unique per evaluate() call
  const EvaluationRequest& request;
  const CpuPreparedTracks& prepared;
  const RaySnapshot& scene;
  int steps = 0;
  int samples = 0;
  bool swept = false;   // one sweep ray per step, after its target rays
  int raysPerStep = 0;  // samples, plus 1 when swept, plus the inside probe
  // Where every inside probe ends: above the scene and every motion slice the plan
  // traces, so a step's probe is the same ray whichever of them it is cast against.
  float probeTopY = 0;
  double horizon = 0;
  StartContinuity continuity;
  bool scoreTransition = false;
  std::vector<StartContinuityWeights> continuityWeights;  // k = 0..steps
  std::vector<float> targets;                             // steps * N * xyz, k = 1..steps, world
  std::vector<double> weightDt;  // weight(t_k) * dt, k = 0..steps (0 unused)
  EvaluationResult& result;
  // EvaluationRequest::motionSliceRuns, each with the snapshot its steps trace.
  struct SliceRun {
    int first, last;  // steps, 1..steps
    const RaySnapshot* scene;
  };
  std::vector<SliceRun> sliceRuns;
};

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

// What changes from track to track in step k's rays: the origins of its N target rays
// (their targets are in place, CpuScratch::prepareFor), its sweep ray, from the camera
// point before the step to the step's own, and its inside probe, up from the step's
// camera point; all rounded to float exactly as the target rays' origins are.
void writeTargetOrigins(const PlanContext& plan, const Vec3* positions, int k, RayQuery* rays) {
  float camera[3];
  roundToFloat(positions[k], camera);
  for (int s = 0; s < plan.samples; ++s) std::memcpy(rays[s].origin, camera, sizeof camera);
}
void writeSweep(const Vec3* positions, int k, RayQuery& ray) {
  roundToFloat(positions[k - 1], ray.origin);
  roundToFloat(positions[k], ray.target);
}
void writeProbe(const PlanContext& plan, const Vec3* positions, int k, RayQuery& ray) {
  float camera[3];
  roundToFloat(positions[k], camera);
  ray = insideProbe(camera, plan.probeTopY);
}

// One step's classes: its target rays, its sweep ray if there is one, and its probe.
// Crossed: the sweep hit anything, or the probe left through a back face.
struct StepClasses {
  int occluded = 0;
  int collided = 0;
  bool crossed = false;
};

StepClasses countStep(const PlanContext& plan, const RayClass* targetClasses,
                      const RayClass* sweepClass, RayClass probeClass) {
  StepClasses c;
  countClasses(targetClasses, plan.samples, c.occluded, c.collided);
  c.crossed = (sweepClass && *sweepClass != RayClass::Visible) || probeSaysInside(probeClass);
  return c;
}

// Target rays only (docs/DESIGN.md#adaptive-scale, the paper's rule): a crossing is not a ray to the
// target, and says nothing about how far out along a half-axis the target stays visible.
void addToHistograms(const PlanContext& plan, const StepBins& bins, const StepClasses& c,
                     Tally& tally) {
  const auto fails = static_cast<uint64_t>(c.occluded + c.collided);
  const uint64_t successes = static_cast<uint64_t>(plan.samples) - fails;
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
             ? transitionCost(plan.request.playedVelocity, sampledTangent / plan.horizon,
                              plan.request.costs.weights.transition)
             : 0.0;
}

void scoreTrack(const PlanContext& plan, size_t track, CpuScratch& scratch, Tally& tally) {
  const EvaluationRequest& r = plan.request;
  const int steps = plan.steps;
  const StepBins* bins = &plan.prepared.bins[track * steps];
  Vec3* positions = scratch.positions.data();
  const Vec3 sampledTangent = placeCameraPoints(plan, track, positions);

  RayQuery* rays = scratch.rays.data();
  RayQuery* sweeps = rays + static_cast<size_t>(steps) * plan.samples;
  RayQuery* probes = sweeps + (plan.swept ? steps : 0);
  for (int k = 1; k <= steps; ++k) {
    writeTargetOrigins(plan, positions, k, rays + static_cast<size_t>(k - 1) * plan.samples);
    if (plan.swept) writeSweep(positions, k, sweeps[k - 1]);
    writeProbe(plan, positions, k, probes[k - 1]);
  }
  const size_t probeOffset = static_cast<size_t>(probes - rays);
  if (plan.sliceRuns.size() == 1) {
    // One run, which is the scene itself unless every step traces one motion slice.
    plan.sliceRuns.front().scene->classifyOnCallingThread(
        rays, static_cast<size_t>(steps) * plan.raysPerStep, r.rayEpsilon, scratch.classes.data());
  } else {
    // The same rays and classes as above, a run of steps at a time: target rays, then
    // the run's sweep rays, then its probes, each against the run's slice.
    RayClass* allClasses = scratch.classes.data();
    RayClass* sweepOut = allClasses + static_cast<size_t>(steps) * plan.samples;
    RayClass* probeOut = allClasses + probeOffset;
    for (const PlanContext::SliceRun& run : plan.sliceRuns) {
      const size_t first = static_cast<size_t>(run.first - 1);
      const size_t count = static_cast<size_t>(run.last - run.first + 1);
      run.scene->classifyOnCallingThread(rays + first * plan.samples, count * plan.samples,
                                         r.rayEpsilon, allClasses + first * plan.samples);
      if (plan.swept)
        run.scene->classifyOnCallingThread(sweeps + first, count, r.rayEpsilon, sweepOut + first);
      run.scene->classifyOnCallingThread(probes + first, count, r.rayEpsilon, probeOut + first);
    }
  }
  const RayClass* classes = scratch.classes.data();
  const RayClass* sweepClasses = classes + static_cast<size_t>(steps) * plan.samples;
  const RayClass* probeClasses = scratch.classes.data() + probeOffset;

  VisibilityTexture& texture = plan.result.visibilityTexture;
  const bool writeTexture = r.wantVisibilityTexture;
  TrackCostAccumulator costs(r.costs, plan.samples);
  costs.start(r.sphereCentres[0] - positions[0]);
  uint64_t trackOccluded = 0, trackCollided = 0, trackCrossed = 0;
  for (int k = 1; k <= steps; ++k, classes += plan.samples) {
    const StepClasses c =
        countStep(plan, classes, plan.swept ? &sweepClasses[k - 1] : nullptr, probeClasses[k - 1]);
    if (writeTexture) {
      const size_t texel = texture.index(track, k);
      texture.occluded[texel] = static_cast<uint8_t>(c.occluded);
      texture.collided[texel] = static_cast<uint8_t>(c.collided);
      texture.crossed[texel] = c.crossed ? 1 : 0;
    }
    addToHistograms(plan, bins[k - 1], c, tally);
    trackOccluded += c.occluded;
    trackCollided += c.collided;
    trackCrossed += c.crossed;
    costs.addStep(r.sphereCentres[k] - positions[k], c.occluded, c.collided, c.crossed,
                  plan.weightDt[k]);
  }
  tally.occluded += trackOccluded;
  tally.collided += trackCollided;
  tally.crossed += trackCrossed;

  plan.result.costs[track] = costs.finish(transitionOf(plan, sampledTangent));
}

// ---- Pruned evaluation --------------------------------------------------------------
//
// A track's total is the sum of its ray costs (occlusion, collision: non-negative) and
// its other costs (distance range, view angle, distance change, transition), which need
// no ray. A crossed step (its sweep ray hit, or its inside probe read Collided) raises
// the step's collision count, a ray cost traced with the step's target rays, so it is
// non-negative too. So the other costs alone bound the total from below, and so does
// the sum over any set of traced steps taken in step order: rounded addition is
// monotonic in each operand, so putting the missing non-negative terms back into the
// running sum never lowers it, and the final total is computed by exactly the
// expression the exhaustive path uses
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
// four scenes' replayed plans at 300 x 50: the next scales within 5 % in 102 of 120
// against 60 of 120; docs/BENCHMARKS.md). Those steps also start every track's bound.

// Steps looked at between two looks at the bound: 8 steps x 21 rays, enough to keep
// packets full, few enough to stop soon after the bound is hit.
constexpr int kStepsPerChunk = 8;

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
    if (!step.known) {
      complete = false;
      continue;
    }
    const int occluded = step.occluded, collided = step.collided;
    sums.occlusion += occluded * inverseSamples * plan.weightDt[k];
    sums.collision +=
        TrackCostAccumulator::collisionCount(collided, step.crossed != 0, plan.samples) *
        inverseSamples * plan.weightDt[k];
  }
  return sums;
}

// Traces steps[0..n) of one track (ascending) in one classify call: each step's target
// rays are written in place, where their targets already are, and packed into one batch
// laid out as CpuScratch's.
void traceSteps(const PlanContext& plan, const Vec3* positions, const int* steps, int n,
                CpuScratch& scratch, Tally& tally, KnownStep* known,
                const StepBins* binsForHistograms) {
  const int samples = plan.samples;
  RayQuery* packed = scratch.gathered.data();
  RayQuery* sweeps = packed + static_cast<size_t>(n) * samples;
  RayQuery* probes = sweeps + (plan.swept ? n : 0);
  for (int i = 0; i < n; ++i) {
    RayQuery* slot = scratch.rays.data() + static_cast<size_t>(steps[i] - 1) * samples;
    writeTargetOrigins(plan, positions, steps[i], slot);
    std::memcpy(packed + static_cast<size_t>(i) * samples, slot, samples * sizeof(RayQuery));
    if (plan.swept) writeSweep(positions, steps[i], sweeps[i]);
    writeProbe(plan, positions, steps[i], probes[i]);
  }
  const size_t count = static_cast<size_t>(n) * plan.raysPerStep;
  plan.scene.classifyOnCallingThread(packed, count, plan.request.rayEpsilon,
                                     scratch.classes.data());
  tally.rays += count;
  const RayClass* classes = scratch.classes.data();
  const RayClass* sweepClasses = classes + static_cast<size_t>(n) * samples;
  const RayClass* probeClasses = scratch.classes.data() + (probes - packed);
  for (int i = 0; i < n; ++i, classes += samples) {
    const StepClasses c =
        countStep(plan, classes, plan.swept ? &sweepClasses[i] : nullptr, probeClasses[i]);
    tally.occluded += c.occluded;
    tally.collided += c.collided;
    tally.crossed += c.crossed;
    KnownStep& step = known[steps[i] - 1];
    step.occluded = static_cast<uint8_t>(c.occluded);
    step.collided = static_cast<uint8_t>(c.collided);
    step.crossed = c.crossed ? 1 : 0;
    step.known = 1;
    if (binsForHistograms) addToHistograms(plan, binsForHistograms[steps[i] - 1], c, tally);
  }
}

// The five smallest exact totals seen so far, shared by the workers. bound() is the
// fifth (infinity until five are known): a track whose lower bound exceeds it can be
// dropped. Reads are lock-free; the rare improvements take the mutex.
class FiveCheapest {
 public:
  double bound() const { return bound_.load(std::memory_order_acquire); }

  void offer(double total) {
    if (!(total < bound())) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_ < kCount) {
      totals_[count_++] = total;
    } else if (total < totals_[kCount - 1]) {
      totals_[kCount - 1] = total;
    } else {
      return;
    }
    std::sort(totals_.begin(), totals_.begin() + count_);
    if (count_ == kCount) bound_.store(totals_[kCount - 1], std::memory_order_release);
  }

 private:
  static constexpr int kCount = 5;
  std::mutex mutex_;
  std::array<double, kCount> totals_{};
  int count_ = 0;
  std::atomic<double> bound_{std::numeric_limits<double>::infinity()};
};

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
    costs.addStep(r.sphereCentres[k] - positions[k], 0, 0, false, plan.weightDt[k]);
    known[k - 1] = KnownStep{};
  }
  buffers.nonRay[track] = costs.finish(transitionOf(plan, sampledTangent));

  int* sampled = scratch.stepList.data();
  int n = 0;
  for (int k = stride; k <= steps; k += stride) sampled[n++] = k;
  if (n > 0)
    traceSteps(plan, positions, sampled, n, scratch, tally, known,
               &plan.prepared.bins[track * static_cast<size_t>(steps)]);
  bool complete = false;
  plan.result.costs[track] =
      withRaySums(buffers.nonRay[track], knownRaySums(plan, known, complete), r.costs.weights);
}

// Phase two: traces the steps not yet traced, chunk by chunk in step order, and stops
// once the track's bound exceeds the fifth-cheapest exact total. Marks the track exact
// when every step is known.
void traceRestOfTrack(const PlanContext& plan, size_t track, PrunedBuffers& buffers,
                      CpuScratch& scratch, Tally& tally, FiveCheapest& fiveCheapest,
                      std::vector<uint8_t>& exact) {
  const int steps = plan.steps;
  const CostWeights& w = plan.request.costs.weights;
  const Vec3* positions = &buffers.positions[track * (static_cast<size_t>(steps) + 1)];
  KnownStep* known = &buffers.steps[track * static_cast<size_t>(steps)];
  const CostBreakdown& nonRay = buffers.nonRay[track];
  bool traced = false;  // every step already known (histogram stride 1): the cost is exact
  knownRaySums(plan, known, traced);
  if (!traced && plan.result.costs[track].total > fiveCheapest.bound()) return;

  int chunk[kStepsPerChunk];
  for (int first = 1; first <= steps; first += kStepsPerChunk) {
    const int last = std::min(steps, first + kStepsPerChunk - 1);
    int n = 0;
    for (int k = first; k <= last; ++k)
      if (!known[k - 1].known) chunk[n++] = k;
    if (n == 0) continue;
    traceSteps(plan, positions, chunk, n, scratch, tally, known, nullptr);
    if (last < steps) {
      bool complete = false;
      const CostBreakdown partial = withRaySums(nonRay, knownRaySums(plan, known, complete), w);
      if (partial.total > fiveCheapest.bound()) {
        plan.result.costs[track] = partial;
        return;
      }
    }
  }
  bool complete = false;
  const CostBreakdown total = withRaySums(nonRay, knownRaySums(plan, known, complete), w);
  plan.result.costs[track] = total;
  exact[track] = 1;
  fiveCheapest.offer(total.total);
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

}  // namespace

CpuTrackEvaluator::CpuTrackEvaluator() : workspace_(std::make_unique<detail::CpuWorkspace>()) {}
CpuTrackEvaluator::~CpuTrackEvaluator() = default;

uint64_t CpuTrackEvaluator::preparationCount() const {
  std::lock_guard<std::mutex> lock(prepareMutex_);
  return preparationCount_;
}

std::shared_ptr<const CpuPreparedTracks> CpuTrackEvaluator::prepare(
    const EvaluationRequest& request) {
  std::lock_guard<std::mutex> lock(prepareMutex_);
  if (prepared_ && prepared_->key.matches(request)) return prepared_;

  auto p = std::make_shared<CpuPreparedTracks>();
  const int steps = request.steps;
  const size_t trackCount = request.tracks->size();
  p->key = PreparedTrackSetKey::of(request);
  const PreparedTrackSetKey& key = p->key;
  p->canonicalPositions.resize(trackCount * (steps + 1));
  p->bins.resize(trackCount * steps);

  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, trackCount), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t j = range.begin(); j != range.end(); ++j) {
          Vec3* positions = &p->canonicalPositions[j * (steps + 1)];
          for (int k = 0; k <= steps; ++k) {
            // The same expression as WorldTrack::position(k / steps), bit for bit.
            positions[k] = key.tracks[j].position(static_cast<double>(k) / steps);
            if (k == 0) continue;
            StepBins& b = p->bins[j * steps + (k - 1)];
            b.x = static_cast<int16_t>(
                HalfAxisHistograms::xBinIndex(positions[k], key.extents, key.resolution));
            b.y = static_cast<int16_t>(
                HalfAxisHistograms::yBinIndex(positions[k], key.extents, key.resolution));
          }
        }
      });
  prepared_ = std::move(p);
  ++preparationCount_;
  return prepared_;
}

Result<EvaluationResult> CpuTrackEvaluator::evaluate(const RaySnapshot& scene,
                                                     const EvaluationRequest& request) {
  if (Status s = request.validate(); !s) return s;
  try {
    const std::shared_ptr<const CpuPreparedTracks> prepared = prepare(request);
    const int steps = request.steps;
    const int samples = request.targetSamples();
    const int resolution = request.histogramResolution;
    const size_t trackCount = request.tracks->size();

    EvaluationResult result;
    result.costs.resize(trackCount);
    if (request.wantVisibilityTexture) {
      result.visibilityTexture.tracks = static_cast<int>(trackCount);
      result.visibilityTexture.steps = steps;
      result.visibilityTexture.occluded.assign(trackCount * steps, 0);
      result.visibilityTexture.collided.assign(trackCount * steps, 0);
      result.visibilityTexture.crossed.assign(trackCount * steps, 0);
    }

    PlanContext plan{nextPlanSerial_.fetch_add(1) + 1,
                     request,
                     *prepared,
                     scene,
                     steps,
                     samples,
                     request.sweptCollision,
                     request.raysPerStep(),
                     insideProbeTopY(scene),
                     request.horizon(),
                     request.startContinuity(),
                     request.scoresTransition(),
                     {},
                     {},
                     {},
                     result,
                     {}};
    // The target samples are the same for every track: converted to float once.
    request.floatTargetsInto(plan.targets);
    plan.continuityWeights.resize(steps + 1);
    for (int k = 0; k <= steps; ++k)
      plan.continuityWeights[k] = plan.continuity.weights(static_cast<double>(k) / steps);
    request.weightDtInto(plan.weightDt);

    const size_t binCount = 4 * static_cast<size_t>(resolution);
    tbb::enumerable_thread_specific<Tally> tallies([binCount] {
      Tally t;
      t.fail.assign(binCount, 0);
      t.success.assign(binCount, 0);
      return t;
    });

    for (const EvaluationRequest::SliceRun& run : request.motionSliceRuns())
      plan.sliceRuns.push_back(
          {run.first, run.last,
           run.slice == 0 ? &scene : request.motionSlices[run.slice - 1].get()});
    for (const RaySnapshotPtr& slice : request.motionSlices)
      plan.probeTopY = std::max(plan.probeTopY, insideProbeTopY(*slice));
    // The pruned order of tracing packs rays of many steps into one call; with slices
    // the exhaustive answer, always a valid one, is given instead.
    const bool pruned = request.mode == EvaluationMode::Pruned && !request.wantVisibilityTexture &&
                        request.motionSlices.empty();
    const size_t stride = static_cast<size_t>(std::max(1, request.histogramStride));
    std::vector<uint8_t> exact;
    // Every track once, in parallel, each worker with its own scratch and tally.
    auto forEachTrack = [&](const auto& work) {
      tbb::parallel_for(
          tbb::blocked_range<size_t>(0, trackCount), [&](const tbb::blocked_range<size_t>& range) {
            // Isolated so that a backend that parallelises classify() internally
            // cannot have this thread pick up another chunk of tracks mid-track and
            // reuse its scratch.
            tbb::this_task_arena::isolate([&] {
              CpuScratch& scratch = workspace_->scratch.local();
              scratch.prepareFor(plan.serial, plan.targets, steps, samples, plan.raysPerStep);
              Tally& tally = tallies.local();
              for (size_t j = range.begin(); j != range.end(); ++j) work(j, scratch, tally);
            });
          });
    };
    if (!pruned) {
      forEachTrack([&](size_t j, CpuScratch& scratch, Tally& tally) {
        scoreTrack(plan, j, scratch, tally);
      });
    } else {
      // Phase one: every track's camera points, non-ray costs and histogram steps.
      PrunedBuffers buffers = workspace_->takeBuffers();
      const size_t perTrack = static_cast<size_t>(steps) + 1;
      if (buffers.positions.size() < trackCount * perTrack)
        buffers.positions.resize(trackCount * perTrack);
      if (buffers.steps.size() < trackCount * steps) buffers.steps.resize(trackCount * steps);
      if (buffers.nonRay.size() < trackCount) buffers.nonRay.resize(trackCount);
      const int strideSteps = static_cast<int>(stride);
      forEachTrack([&](size_t j, CpuScratch& scratch, Tally& tally) {
        placeAndSampleTrack(plan, j, buffers, strideSteps, scratch, tally);
      });
      // Phase two, the most promising first, so the bound tightens early. Workers take
      // the next few tracks of that order from a shared cursor rather than halves of
      // it, which would send one worker to the least promising tracks first.
      std::vector<uint32_t> order(trackCount);
      for (size_t j = 0; j < trackCount; ++j) order[j] = static_cast<uint32_t>(j);
      std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        const double ta = result.costs[a].total, tb = result.costs[b].total;
        return ta < tb || (ta == tb && a < b);
      });
      exact.assign(trackCount, 0);
      FiveCheapest fiveCheapest;
      std::atomic<size_t> cursor{0};
      constexpr size_t kTracksPerGrab = 4;
      const int workers = std::max(1, tbb::this_task_arena::max_concurrency());
      tbb::parallel_for(0, workers, [&](int) {
        tbb::this_task_arena::isolate([&] {
          CpuScratch& scratch = workspace_->scratch.local();
          scratch.prepareFor(plan.serial, plan.targets, steps, samples, plan.raysPerStep);
          Tally& tally = tallies.local();
          for (;;) {
            const size_t begin = cursor.fetch_add(kTracksPerGrab);
            if (begin >= trackCount) break;
            const size_t end = std::min(trackCount, begin + kTracksPerGrab);
            for (size_t i = begin; i < end; ++i)
              traceRestOfTrack(plan, order[i], buffers, scratch, tally, fiveCheapest, exact);
          }
        });
      });
      workspace_->giveBuffers(std::move(buffers));
    }

    result.histograms = HalfAxisHistograms::zeros(resolution);
    std::vector<uint64_t> fail(binCount, 0), success(binCount, 0);
    for (const Tally& t : tallies) {
      for (size_t i = 0; i < binCount; ++i) {
        fail[i] += t.fail[i];
        success[i] += t.success[i];
      }
      result.occludedRays += t.occluded;
      result.collidedRays += t.collided;
      result.crossedSteps += t.crossed;
    }
    // validate() bounds the total ray count by 2^32 - 1, so every bin fits.
    for (size_t i = 0; i < binCount; ++i) {
      result.histograms.fail[i] = static_cast<uint32_t>(fail[i]);
      result.histograms.success[i] = static_cast<uint32_t>(success[i]);
    }
    if (!pruned) {
      result.rayCount = static_cast<uint64_t>(trackCount) * steps * plan.raysPerStep;
      result.bestTrack = lowestCostTrack(result.costs);
      return result;
    }
    result.rayCount = 0;
    for (const Tally& t : tallies) result.rayCount += t.rays;
    result.bestTrack = lowestExactCostTrack(result.costs, exact);
    result.exactCost = std::move(exact);
    result.histogramStride = static_cast<uint32_t>(stride);
    return result;
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::OutOfMemory, "cpu track evaluator: out of memory");
  } catch (const std::exception& e) {
    return Status(StatusCode::Internal, std::string("cpu track evaluator: ") + e.what());
  }
}

}  // namespace cinetrack
