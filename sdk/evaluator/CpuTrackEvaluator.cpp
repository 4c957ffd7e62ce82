// SPDX-License-Identifier: MIT
// The CPU evaluator's plan: the per-set preparation, the tasks on the worker pool and the
// plan-wide sums. How one track is traced and scored is in CpuTrackScoring.cpp (whole)
// and CpuPrunedScoring.cpp (against the bound).
#include "sdk/evaluator/CpuTrackEvaluator.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "sdk/evaluator/CpuEvaluation.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/threads/TbbWorkerPool.h"

namespace cinetrack {
namespace {

using detail::CpuPreparedTracks;
using detail::CpuScratch;
using detail::FiveCheapest;
using detail::PlanContext;
using detail::PrunedBuffers;
using detail::StepBins;
using detail::Tally;

EvaluationResult emptyResultFor(const EvaluationRequest& request) {
  const size_t trackCount = request.tracks->size();
  EvaluationResult result;
  result.costs.resize(trackCount);
  if (request.wantVisibilityTexture) {
    VisibilityTexture& texture = result.visibilityTexture;
    texture.tracks = static_cast<int>(trackCount);
    texture.steps = request.steps;
    texture.occluded.assign(trackCount * request.steps, 0);
    texture.collided.assign(trackCount * request.steps, 0);
    texture.crossed.assign(trackCount * request.steps, 0);
  }
  return result;
}

PlanContext planContextFor(uint64_t serial, const EvaluationRequest& request,
                           const CpuPreparedTracks& prepared, const RaySnapshot& scene,
                           EvaluationResult& result) {
  const int steps = request.steps;
  PlanContext plan{serial,
                   request,
                   prepared,
                   scene,
                   steps,
                   request.targetSamples(),
                   request.sweptCollision,
                   request.raysPerStep(),
                   clearanceRayCount(request.cameraRadius),
                   request.cameraRadius,
                   insideProbeTopY(scene),
                   request.horizon(),
                   request.startContinuity(),
                   request.scoresTransition(),
                   {},
                   {},
                   {},
                   result,
                   request.motionSliceRuns()};
  // The target samples are the same for every track: converted to float once.
  request.floatTargetsInto(plan.targets);
  plan.continuityWeights.resize(steps + 1);
  for (int k = 0; k <= steps; ++k)
    plan.continuityWeights[k] = plan.continuity.weights(static_cast<double>(k) / steps);
  request.weightDtInto(plan.weightDt);
  for (const RaySnapshotPtr& slice : request.motionSlices)
    plan.probeTopY = std::max(plan.probeTopY, insideProbeTopY(*slice));
  return plan;
}

std::vector<Tally> talliesFor(uint32_t tasks, int resolution) {
  const size_t binCount = 4 * static_cast<size_t>(resolution);
  Tally zero;
  zero.fail.assign(binCount, 0);
  zero.success.assign(binCount, 0);
  return std::vector<Tally>(tasks, zero);
}

// The histograms and ray counts: integer sums over the tasks' tallies, the same whichever
// thread ran which task.
void addTallies(const std::vector<Tally>& tallies, int resolution, EvaluationResult& result) {
  const size_t binCount = 4 * static_cast<size_t>(resolution);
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
}

// The tracks ordered by their first bound, the most promising first, ties by index.
std::vector<uint32_t> mostPromisingFirst(const std::vector<CostBreakdown>& bounds) {
  std::vector<uint32_t> order(bounds.size());
  for (size_t j = 0; j < order.size(); ++j) order[j] = static_cast<uint32_t>(j);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
    const double ta = bounds[a].total, tb = bounds[b].total;
    return ta < tb || (ta == tb && a < b);
  });
  return order;
}

}  // namespace

CpuTrackEvaluator::CpuTrackEvaluator(WorkerPoolPtr pool)
    : pool_(pool ? std::move(pool) : sharedTbbWorkerPool()),
      workspace_(std::make_unique<detail::CpuWorkspace>()) {}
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

  const uint32_t tasks = tasksFor(*pool_, trackCount);
  pool_->parallelFor(tasks, [&](uint32_t task) {
    const TaskItems items = itemsOfTask(task, tasks, trackCount);
    for (size_t j = items.first; j != items.last; ++j) {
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

// Runs work(track, scratch, tally) for every track, a contiguous share of the tracks per
// task, each task with its own tally and its thread's scratch.
template <typename Work>
void CpuTrackEvaluator::forEachTrack(const PlanContext& plan, std::vector<Tally>& tallies,
                                     const Work& work) {
  const size_t trackCount = plan.request.tracks->size();
  const uint32_t tasks = static_cast<uint32_t>(tallies.size());
  pool_->parallelFor(tasks, [&](uint32_t task) {
    CpuScratch& scratch = workspace_->scratch.local();
    scratch.prepareFor(plan.serial, plan.targets, plan.steps, plan.samples, plan.raysPerStep);
    const TaskItems items = itemsOfTask(task, tasks, trackCount);
    for (size_t j = items.first; j != items.last; ++j) work(j, scratch, tallies[task]);
  });
}

void CpuTrackEvaluator::evaluateExhaustive(const PlanContext& plan, std::vector<Tally>& tallies) {
  forEachTrack(plan, tallies, [&](size_t j, CpuScratch& scratch, Tally& tally) {
    detail::scoreTrack(plan, j, scratch, tally);
  });
  EvaluationResult& result = plan.result;
  result.rayCount = static_cast<uint64_t>(result.costs.size()) * plan.steps * plan.raysPerStep;
  result.bestTrack = lowestCostTrack(result.costs);
}

void CpuTrackEvaluator::evaluatePruned(const PlanContext& plan, std::vector<Tally>& tallies) {
  const size_t trackCount = plan.request.tracks->size();
  const int steps = plan.steps;
  const int stride = plan.request.answeredHistogramStride();
  // Phase one: every track's camera points, non-ray costs and histogram rays.
  PrunedBuffers buffers = workspace_->takeBuffers();
  const size_t perTrack = static_cast<size_t>(steps) + 1;
  if (buffers.positions.size() < trackCount * perTrack)
    buffers.positions.resize(trackCount * perTrack);
  if (buffers.steps.size() < trackCount * steps) buffers.steps.resize(trackCount * steps);
  if (buffers.nonRay.size() < trackCount) buffers.nonRay.resize(trackCount);
  forEachTrack(plan, tallies, [&](size_t j, CpuScratch& scratch, Tally& tally) {
    detail::placeAndSampleTrack(plan, j, buffers, scratch, tally);
  });
  // Phase two, the most promising first, so the bound tightens early. Tasks take the next
  // few tracks of that order from a shared cursor rather than shares of it, which would
  // send one task to the least promising tracks first.
  EvaluationResult& result = plan.result;
  const std::vector<uint32_t> order = mostPromisingFirst(result.costs);
  std::vector<uint8_t> exact(trackCount, 0);
  FiveCheapest fiveCheapest;
  std::atomic<size_t> cursor{0};
  constexpr size_t kTracksPerGrab = 4;
  const uint32_t tasks = std::min<uint32_t>(static_cast<uint32_t>(tallies.size()),
                                            static_cast<uint32_t>(pool_->concurrency()));
  pool_->parallelFor(tasks, [&](uint32_t task) {
    CpuScratch& scratch = workspace_->scratch.local();
    scratch.prepareFor(plan.serial, plan.targets, steps, plan.samples, plan.raysPerStep);
    for (;;) {
      const size_t begin = cursor.fetch_add(kTracksPerGrab);
      if (begin >= trackCount) break;
      const size_t end = std::min(trackCount, begin + kTracksPerGrab);
      for (size_t i = begin; i < end; ++i)
        detail::traceRestOfTrack(plan, order[i], buffers, scratch, tallies[task], fiveCheapest,
                                 exact);
    }
  });
  workspace_->giveBuffers(std::move(buffers));
  result.rayCount = 0;
  for (const Tally& t : tallies) result.rayCount += t.rays;
  result.bestTrack = detail::lowestExactCostTrack(result.costs, exact);
  result.exactCost = std::move(exact);
  result.histogramStride = static_cast<uint32_t>(stride);
}

Result<EvaluationResult> CpuTrackEvaluator::evaluate(const RaySnapshot& scene,
                                                     const EvaluationRequest& request) {
  if (Status s = request.validate(); !s) return s;
  try {
    const std::shared_ptr<const CpuPreparedTracks> prepared = prepare(request);
    EvaluationResult result = emptyResultFor(request);
    const PlanContext plan =
        planContextFor(nextPlanSerial_.fetch_add(1) + 1, request, *prepared, scene, result);
    std::vector<Tally> tallies =
        talliesFor(tasksFor(*pool_, request.tracks->size()), request.histogramResolution);
    // A visibility texture needs every ray: the exhaustive answer, always a valid one.
    const bool pruned = request.mode == EvaluationMode::Pruned && !request.wantVisibilityTexture;
    if (pruned)
      evaluatePruned(plan, tallies);
    else
      evaluateExhaustive(plan, tallies);
    addTallies(tallies, request.histogramResolution, result);
    return result;
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::OutOfMemory, "cpu track evaluator: out of memory");
  } catch (const std::exception& e) {
    return Status(StatusCode::Internal, std::string("cpu track evaluator: ") + e.what());
  }
}

}  // namespace cinetrack
