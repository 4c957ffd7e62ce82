#include "sdk/planner/Planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sdk/prediction/PathHeading.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

double PlanResult::expectedVisibility(double t) const {
  if (chosenTrackBlocked.empty() || targetSamples <= 0 || horizon <= 0) return 1.0;
  const int steps = static_cast<int>(chosenTrackBlocked.size());
  const double u = (t - startTime) / horizon;
  const int k = std::clamp(static_cast<int>(std::lround(u * steps)), 1, steps);
  return 1.0 - static_cast<double>(chosenTrackBlocked[k - 1]) / targetSamples;
}

Result<std::unique_ptr<Planner>> Planner::create(const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator) {
  if (!evaluator) return invalidArgument("evaluator: null");
  auto selector = GoalSelector::fromConfig(config);
  if (!selector) return selector.status();
  return std::unique_ptr<Planner>(new Planner(config, std::move(evaluator), std::move(selector).value()));
}

Planner::Planner(const PlannerConfig& config, std::shared_ptr<TrackEvaluator> evaluator,
                 GoalSelector goalSelector)
    : config_(config),
      tracks_(TrackSet::sample(static_cast<uint32_t>(config.tracks), config.tangentRadius, config.seed)),
      extents_(tracks_.halfAxisExtents(config.steps)),
      evaluator_(std::move(evaluator)),
      goalSelector_(std::move(goalSelector)),
      requestTemplate_(EvaluationRequest::fromConfig(config)) {
  requestTemplate_.tracks = &tracks_;
  requestTemplate_.halfAxisExtents = extents_;
}

Result<PlanResult> Planner::plan(const PlanRequest& in) {
  const auto started = std::chrono::steady_clock::now();
  const int steps = config_.steps;
  if (!in.scene || !in.scene->rays) return invalidArgument("plan: no committed scene snapshot");
  if (in.predictedPath.size() != static_cast<size_t>(steps) + 1)
    return invalidArgument("plan: predicted path must hold steps + 1 points");
  if (in.viewpoints.empty()) return invalidArgument("plan: no viewpoints");
  if (!in.startPosition.allFinite() || !std::isfinite(in.startTime))
    return invalidArgument("plan: start position or time is not finite");
  const RaySnapshot& rays = *in.scene->rays;

  PlanResult out;
  out.startTime = in.startTime;
  out.horizon = config_.horizonS;
  out.predictedPath = in.predictedPath;
  out.targetSamples = config_.targetSamples;

  // Goal viewpoint in the target frame at the end of the horizon.
  const TargetFrame goalFrame =
      TargetFrame::atPathEnd(in.predictedPath, config_.targetOffset, in.fallbackHeading);
  if (Status s = goalSelector_.select(in.viewpoints, rays, goalFrame, out.goal); !s) return s;

  out.transform = AnimationTransform::build(in.startPosition, out.goal.position, goalFrame.heading(),
                                            config_.minExtentM, in.scales);

  EvaluationRequest request = requestTemplate_;
  request.transform = out.transform;
  request.startTime = in.startTime;
  request.sphereCentres.resize(in.predictedPath.size());
  for (size_t k = 0; k < in.predictedPath.size(); ++k)
    request.sphereCentres[k] = in.predictedPath[k] + config_.targetOffset;
  request.firstPlan = in.firstPlan;
  request.playedVelocity = in.playedVelocity;
  request.wantVisibilityTexture = in.wantVisibilityTexture;

  auto evaluated = evaluator_->evaluate(rays, request);
  if (!evaluated) return evaluated.status();
  out.evaluation = std::move(evaluated).value();
  out.trackIndex = out.evaluation.bestTrack;
  out.track = WorldTrack::fromRequest(request, out.trackIndex);

  // Mean of the five cheapest totals (figure 8c).
  {
    std::vector<double> totals;
    totals.reserve(out.evaluation.costs.size());
    for (const CostBreakdown& c : out.evaluation.costs) totals.push_back(c.total);
    const size_t n = std::min<size_t>(5, totals.size());
    std::partial_sort(totals.begin(), totals.begin() + n, totals.end());
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += totals[i];
    out.meanCostOfFiveBest = n ? sum / n : 0.0;
  }

  // The chosen track's own rays again (steps * N, about 0.05 % of the plan), so the
  // tracker knows what the camera is expected to see without the whole texture.
  const size_t samples = request.sampleOffsets.size();
  chosenRays_.resize(static_cast<size_t>(steps) * samples);
  chosenClasses_.resize(chosenRays_.size());
  for (int k = 1; k <= steps; ++k) {
    const Vec3 camera = out.track.position(static_cast<double>(k) / steps);
    for (size_t s = 0; s < samples; ++s) {
      const Vec3 target = request.sphereCentres[k] + request.sampleOffsets[s];
      RayQuery& q = chosenRays_[(k - 1) * samples + s];
      for (int a = 0; a < 3; ++a) {
        q.origin[a] = static_cast<float>(camera[a]);
        q.target[a] = static_cast<float>(target[a]);
      }
    }
  }
  rays.classify(chosenRays_.data(), chosenRays_.size(), request.rayEpsilon, chosenClasses_.data());
  out.chosenTrackBlocked.assign(steps, 0);
  for (size_t i = 0; i < chosenClasses_.size(); ++i)
    if (chosenClasses_[i] != RayClass::Visible) ++out.chosenTrackBlocked[i / samples];

  out.elapsedMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace cinetrack
