// SPDX-License-Identifier: MIT
#include "sdk/planner/Planner.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "sdk/prediction/PathHeading.h"
#include "sdk/scene/Scene.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

double PlanResult::expectedVisibility(double t) const {
  if (chosenTrackBlocked.empty() || targetSamples <= 0 || horizon <= 0) return 1.0;
  const int steps = static_cast<int>(chosenTrackBlocked.size());
  const double u = (t - startTime) / horizon;
  const int k = std::clamp(static_cast<int>(std::lround(u * steps)), 1, steps);
  return 1.0 - static_cast<double>(chosenTrackBlocked[k - 1]) / targetSamples;
}

double meanOfFiveCheapest(const EvaluationResult& evaluation) {
  // Kept sorted by insertion: no allocation, and five slots suffice. A pruned
  // evaluation's inexact costs are lower bounds, never costs: skipped (the five
  // cheapest are always among the exact ones).
  std::array<double, 5> cheapest{};
  size_t n = 0;
  for (size_t j = 0; j < evaluation.costs.size(); ++j) {
    if (!evaluation.costIsExact(j)) continue;
    const double total = evaluation.costs[j].total;
    if (n == cheapest.size() && !(total < cheapest[n - 1])) continue;
    size_t i = n < cheapest.size() ? n++ : n - 1;
    for (; i > 0 && total < cheapest[i - 1]; --i) cheapest[i] = cheapest[i - 1];
    cheapest[i] = total;
  }
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += cheapest[i];
  return n ? sum / n : 0.0;
}

std::vector<size_t> cheapestTracks(const EvaluationResult& evaluation, size_t count) {
  std::vector<size_t> order;
  order.reserve(evaluation.costs.size());
  for (size_t j = 0; j < evaluation.costs.size(); ++j)
    if (evaluation.costIsExact(j)) order.push_back(j);
  const size_t kept = std::min(count, order.size());
  // The pair (total, index) orders ties by index; NaN totals never reach a plan.
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(kept), order.end(),
                    [&](size_t a, size_t b) {
                      const double ca = evaluation.costs[a].total;
                      const double cb = evaluation.costs[b].total;
                      return ca < cb || (!(cb < ca) && a < b);
                    });
  order.resize(kept);
  return order;
}

Result<std::unique_ptr<Planner>> Planner::create(const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator) {
  if (!evaluator) return invalidArgument("evaluator: null");
  auto selector = GoalSelector::fromConfig(config);
  if (!selector) return selector.status();
  return std::unique_ptr<Planner>(
      new Planner(config, std::move(evaluator), std::move(selector).value()));
}

Planner::Planner(const PlannerConfig& config, std::shared_ptr<TrackEvaluator> evaluator,
                 GoalSelector goalSelector)
    : config_(config),
      tracks_(TrackSet::sample(static_cast<uint32_t>(config.tracks.count),
                               config.tracks.tangentRadius, config.tracks.seed)),
      extents_(tracks_.halfAxisExtents(config.tracks.steps)),
      evaluator_(std::move(evaluator)),
      goalSelector_(std::move(goalSelector)),
      request_(EvaluationRequest::fromConfig(config)) {
  request_.tracks = &tracks_;
  request_.halfAxisExtents = extents_;
  request_.mode = config.evaluation.mode;
  request_.histogramStride = config.evaluation.prunedHistogramStride;
}

void Planner::applyRuntimeConfig(const PlannerConfig& config) {
  config_ = config;
  request_.costs = CostParameters::fromConfig(config);
}

bool Planner::tracesMotionSlices() const {
  return config_.prediction.instanceMotion && evaluator_->tracesMotionSlices();
}

void Planner::keepBestTracks(const EvaluationRequest& request, PlanResult& out) const {
  const int steps = config_.tracks.steps;
  const std::vector<size_t> order = cheapestTracks(out.evaluation, kRankedTracks);
  out.bestTracks.resize(order.size());
  for (size_t r = 0; r < order.size(); ++r) {
    RankedTrack& ranked = out.bestTracks[r];
    ranked.index = order[r];
    ranked.cost = out.evaluation.costs[order[r]].total;
    const WorldTrack track = WorldTrack::fromRequest(request, order[r]);
    ranked.points.resize(static_cast<size_t>(steps) + 1);
    for (int k = 0; k <= steps; ++k)
      ranked.points[static_cast<size_t>(k)] = track.position(static_cast<double>(k) / steps);
  }
}

void Planner::traceChosenTrack(const RaySnapshot& rays, const EvaluationRequest& request,
                               PlanResult& out) {
  const int steps = config_.tracks.steps;
  const size_t samples = request.sampleOffsets.size();
  chosenRays_.resize(static_cast<size_t>(steps) * samples);
  chosenClasses_.resize(chosenRays_.size());
  for (int k = 1; k <= steps; ++k) {
    const Vec3 camera = out.track.position(static_cast<double>(k) / steps);
    for (size_t s = 0; s < samples; ++s) {
      const Vec3 target = request.sphereCentres[k] + request.sampleOffsets[s];
      chosenRays_[(k - 1) * samples + s] = RayQuery::between(camera, target);
    }
  }
  for (const EvaluationRequest::SliceRun& run : request.motionSliceRuns()) {
    const RaySnapshot& runRays = run.slice == 0 ? rays : *request.motionSlices[run.slice - 1];
    const size_t first = static_cast<size_t>(run.first - 1) * samples;
    runRays.classify(chosenRays_.data() + first,
                     static_cast<size_t>(run.last - run.first + 1) * samples, request.rayEpsilon,
                     chosenClasses_.data() + first);
  }
  out.chosenTrackBlocked.assign(steps, 0);
  for (size_t i = 0; i < chosenClasses_.size(); ++i)
    if (chosenClasses_[i] != RayClass::Visible) ++out.chosenTrackBlocked[i / samples];
}

const EvaluationRequest& Planner::requestFor(const PlanRequest& in,
                                             const AnimationTransform& transform) {
  // Reused plan after plan (one plan at a time per planner): only the fields that change
  // are written, and the centres' buffer keeps its capacity.
  EvaluationRequest& request = request_;
  request.transform = transform;
  request.startTime = in.startTime;
  request.sphereCentres.resize(in.predictedPath.size());
  for (size_t k = 0; k < in.predictedPath.size(); ++k)
    request.sphereCentres[k] = in.predictedPath[k] + config_.target.offsetM;
  request.firstPlan = in.firstPlan;
  request.playedVelocity = in.playedVelocity;
  request.playedAcceleration = in.playedAcceleration;
  request.wantVisibilityTexture = in.wantVisibilityTexture;
  // The host's velocities carry moving instances on over the first steps; an evaluator
  // that cannot trace slices, or a config that turns this off, scores them frozen.
  if (tracesMotionSlices())
    request.motionSlices = in.motionSlices;
  else
    request.motionSlices.clear();
  return request;
}

Result<PlanResult> Planner::plan(const PlanRequest& in) {
  const auto started = std::chrono::steady_clock::now();
  const int steps = config_.tracks.steps;
  if (!in.scene || !in.scene->rays) return invalidArgument("plan: no committed scene snapshot");
  if (in.predictedPath.size() != static_cast<size_t>(steps) + 1)
    return invalidArgument("plan: predicted path must hold steps + 1 points");
  if (in.viewpoints.empty()) return invalidArgument("plan: no viewpoints");
  if (!in.startPosition.allFinite() || !std::isfinite(in.startTime))
    return invalidArgument("plan: start position or time is not finite");
  const RaySnapshot& rays = *in.scene->rays;

  PlanResult out;
  out.startTime = in.startTime;
  out.horizon = config_.tracks.horizonS;
  out.predictedPath = in.predictedPath;
  out.targetSamples = config_.target.samples;

  // Goal viewpoint in the target frame at the end of the horizon.
  const TargetFrame goalFrame =
      TargetFrame::atPathEnd(in.predictedPath, config_.target.offsetM, in.fallbackHeading);
  if (Status s = goalSelector_.select(in.viewpoints, rays, goalFrame, out.goal); !s) return s;

  out.transform =
      AnimationTransform::build(in.startPosition, out.goal.position, goalFrame.heading(),
                                config_.tracks.minExtentM, in.scales);

  const EvaluationRequest& request = requestFor(in, out.transform);
  auto evaluated = evaluator_->evaluate(rays, request);
  if (!evaluated) return evaluated.status();
  out.evaluation = std::move(evaluated).value();
  out.trackIndex = out.evaluation.bestTrack;
  out.track = WorldTrack::fromRequest(request, out.trackIndex);

  out.meanCostOfFiveBest = meanOfFiveCheapest(out.evaluation);
  keepBestTracks(request, out);

  traceChosenTrack(rays, request, out);

  out.elapsedMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace cinetrack
