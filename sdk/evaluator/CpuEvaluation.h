/* SPDX-License-Identifier: MIT */
#pragma once
// The CPU evaluator's internals, shared by its three files: CpuTrackEvaluator.cpp (the
// plan: preparation, tasks, sums), CpuTrackScoring.cpp (a whole track traced and
// scored) and CpuPrunedScoring.cpp (tracks traced step chunk by chunk against a bound).
// Nothing outside sdk/evaluator includes it.

#include <tbb/enumerable_thread_specific.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>
#include <vector>

#include "sdk/costs/CostBreakdown.h"
#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/evaluator/PreparedTrackSetKey.h"
#include "sdk/evaluator/StartContinuity.h"
#include "sdk/evaluator/TrackEvaluator.h"
#include "sdk/ray/RayBackend.h"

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
  PreparedTrackSetKey key;               // what the preparation is valid for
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
// order, then with a camera radius kClearanceRays clearance rays per step. Kept apart because a
// 16-ray packet of target rays shares one origin and a narrow cone of directions, which Embree
// traverses far faster than a packet that mixes in a sweep (interleaved, the sweeps cost 23 % of
// plan time for 5 % of the rays; docs/BENCHMARKS.md); the probes, all parallel, make coherent
// packets of their own. `rays` holds a whole track so laid out; the pruned path packs the steps it
// traces into `gathered` the same way.
struct CpuScratch {
  std::vector<Vec3> positions;     // k = 0..steps
  std::vector<RayQuery> rays;      // steps * raysPerStep
  std::vector<RayQuery> gathered;  // pruned plans: the steps traced together, packed
  std::vector<int> stepList;       // pruned plans: which steps those are
  std::vector<int> stepRayStart;   // pruned plans: where each one's target rays start
  std::vector<RayClass> classes;
  uint64_t targetsOfPlan = 0;  // the plan whose targets `rays` holds, 0 = none

  void prepareFor(uint64_t plan, const std::vector<float>& targets, int steps, int samples,
                  int raysPerStep) {
    const size_t rayCount = static_cast<size_t>(steps) * raysPerStep;
    if (positions.size() < static_cast<size_t>(steps) + 1) positions.resize(steps + 1);
    if (rays.size() < rayCount) rays.resize(rayCount);
    if (gathered.size() < rayCount) gathered.resize(rayCount);
    if (stepList.size() < static_cast<size_t>(steps)) stepList.resize(steps);
    if (stepRayStart.size() < static_cast<size_t>(steps) + 1) stepRayStart.resize(steps + 1);
    if (classes.size() < rayCount) classes.resize(rayCount);
    if (targetsOfPlan == plan) return;
    const float* target = targets.data();
    for (int k = 0; k < steps; ++k)
      for (int s = 0; s < samples; ++s, target += 3)
        std::memcpy(rays[static_cast<size_t>(k) * samples + s].target, target, 3 * sizeof(float));
    targetsOfPlan = plan;
  }
};

// One step of one track in a pruned plan: whether its camera point is near the target
// (TrackCostAccumulator::occlusionCount), known before any ray, the counts of its target
// rays traced so far (knownRays of them: none, its histogram rays, or all N), and whether
// it is crossed once its sweep, probe and clearance rays are traced (crossingKnown).
// Until then the step counts as not crossed, which only lowers its collision count: the
// bound stays a bound.
struct KnownStep {
  uint8_t occluded = 0;
  uint8_t collided = 0;
  uint8_t crossed = 0;
  uint8_t knownRays = 0;
  uint8_t crossingKnown = 0;
  uint8_t nearTarget = 0;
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

// One task's share of the plan-wide integer sums.
struct Tally {
  std::vector<uint64_t> fail;
  std::vector<uint64_t> success;
  uint64_t occluded = 0;
  uint64_t collided = 0;
  uint64_t crossed = 0;  // steps whose sweep ray hit or whose probe read inside
  uint64_t rays = 0;     // cast (pruned plans; the exhaustive count is known in advance)
};

// What every track's scoring reads, shared by all tasks, and where it writes.
struct PlanContext {
  uint64_t serial;  // unique per evaluate() call
  const EvaluationRequest& request;
  const CpuPreparedTracks& prepared;
  const RaySnapshot& scene;
  int steps = 0;
  int samples = 0;
  bool swept = false;     // one sweep ray per step, after its target rays
  int raysPerStep = 0;    // samples, plus 1 when swept, plus the inside probe, plus clearance
  int clearanceRays = 0;  // per step: kClearanceRays with a camera radius, else 0
  float cameraRadius = 0;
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
  std::vector<EvaluationRequest::SliceRun> sliceRuns;  // request.motionSliceRuns()
  // The snapshot the steps of a run trace.
  const RaySnapshot& sceneOf(const EvaluationRequest::SliceRun& run) const {
    return request.sceneOfSlice(run.slice, scene);
  }
};

// A whole track: its rays in one classify call per slice run, its costs into
// plan.result.costs[track], its counts into tally.
void scoreTrack(const PlanContext& plan, size_t track, CpuScratch& scratch, Tally& tally);

// Camera points k = 0..steps of a track; returns the sampled start tangent.
Vec3 placeCameraPoints(const PlanContext& plan, size_t track, Vec3* positions);
// The transition cost of a track with that start tangent (0 where it is not scored).
double transitionOf(const PlanContext& plan, const Vec3& sampledTangent);
// Rewrites the parts of step k's rays that change from track to track.
void writeTargetOrigins(const PlanContext& plan, const Vec3* positions, int k, RayQuery* rays);
void writeSweep(const PlanContext& plan, const Vec3* positions, int k, RayQuery& ray);
void writeProbe(const PlanContext& plan, const Vec3* positions, int k, RayQuery& ray);
// Step k's plan.clearanceRays clearance rays (sdk/ray/CameraClearance.h) into rays.
void writeClearance(const PlanContext& plan, const Vec3* positions, int k, RayQuery* rays);

// One step's classes: its target rays, its sweep ray if there is one, its probe and its
// clearance rays (plan.clearanceRays of them, none without a camera radius).
// Crossed: the sweep hit anything, the probe left through a back face, or a clearance
// ray hit anything.
struct StepClasses {
  int occluded = 0;
  int collided = 0;
  bool crossed = false;
};
StepClasses countStep(const PlanContext& plan, const RayClass* targetClasses,
                      const RayClass* sweepClass, RayClass probeClass,
                      const RayClass* clearanceClasses);
// countStep's two halves: the counts of a step's target rays (count of them, its N or
// the part traced; crossed false), and whether the sweep, probe and clearance rays mark
// the step crossed.
StepClasses countTargetRays(const RayClass* targetClasses, int count);
bool isCrossed(const PlanContext& plan, const RayClass* sweepClass, RayClass probeClass,
               const RayClass* clearanceClasses);
// Counts rays target rays of a step, with c's fails among them, in the step's bins.
void addToHistograms(const StepBins& bins, const StepClasses& c, int rays, Tally& tally);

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

// Phase one of a pruned plan (CpuPrunedScoring.cpp): camera points, non-ray costs and
// the histogram rays of one track. Phase two: the rest of its rays, until its bound
// passes the fifth-cheapest exact total.
void placeAndSampleTrack(const PlanContext& plan, size_t track, PrunedBuffers& buffers,
                         CpuScratch& scratch, Tally& tally);
void traceRestOfTrack(const PlanContext& plan, size_t track, PrunedBuffers& buffers,
                      CpuScratch& scratch, Tally& tally, FiveCheapest& fiveCheapest,
                      std::vector<uint8_t>& exact);
// The argmin over exact costs only, ties to the lowest index.
size_t lowestExactCostTrack(const std::vector<CostBreakdown>& costs,
                            const std::vector<uint8_t>& exact);

}  // namespace detail
}  // namespace cinetrack
