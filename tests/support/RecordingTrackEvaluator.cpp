// SPDX-License-Identifier: MIT
#include "tests/support/RecordingTrackEvaluator.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cinetrack::test {
namespace {

bool sameTracks(const TrackSet& a, const TrackSet& b) {
  return a.size() == b.size() && a.tangentRadius() == b.tangentRadius() && a.seed() == b.seed() &&
         std::equal(a.tracks().begin(), a.tracks().end(), b.tracks().begin(),
                    [](const CanonicalTrack& x, const CanonicalTrack& y) {
                      return x.startTangent == y.startTangent && x.endTangent == y.endTangent;
                    });
}

}  // namespace

RecordingTrackEvaluator::RecordingTrackEvaluator(std::shared_ptr<TrackEvaluator> inner)
    : inner_(std::move(inner)) {
  if (!inner_) throw std::invalid_argument("RecordingTrackEvaluator: null inner evaluator");
}

Result<EvaluationResult> RecordingTrackEvaluator::evaluate(const RaySnapshot& scene,
                                                           const EvaluationRequest& request) {
  RaySnapshotPtr snapshot = scene.weak_from_this().lock();
  if (!snapshot)
    return Status(StatusCode::InvalidState,
                  "recording evaluator: the snapshot is not owned by a shared_ptr, so the plan "
                  "could not be replayed");
  Result<EvaluationResult> result = inner_->evaluate(scene, request);
  if (!result) return result;

  RecordedPlan plan;
  plan.request = request;
  plan.snapshot = std::move(snapshot);
  plan.result = result.value();
  std::lock_guard<std::mutex> lock(mutex_);
  // A tracker keeps one set for its life: share the last copy while the content matches.
  if (!plans_.empty() && request.tracks && sameTracks(*plans_.back().tracks, *request.tracks))
    plan.tracks = plans_.back().tracks;
  else if (request.tracks)
    plan.tracks = std::make_shared<const TrackSet>(*request.tracks);
  plan.request.tracks = plan.tracks.get();
  plans_.push_back(std::move(plan));
  return result;
}

std::vector<RecordedPlan> RecordingTrackEvaluator::plans() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return plans_;
}

size_t RecordingTrackEvaluator::planCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return plans_.size();
}

void RecordingTrackEvaluator::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  plans_.clear();
}

Result<std::vector<EvaluationResult>> replay(const std::vector<RecordedPlan>& plans,
                                             TrackEvaluator& evaluator,
                                             const SnapshotSelector& selectSnapshot) {
  std::vector<EvaluationResult> results;
  results.reserve(plans.size());
  for (size_t i = 0; i < plans.size(); ++i) {
    const RaySnapshot& recorded = *plans[i].snapshot;
    const RaySnapshot& traced = selectSnapshot ? selectSnapshot(recorded) : recorded;
    Result<EvaluationResult> r = evaluator.evaluate(traced, plans[i].request);
    if (!r)
      return Status(r.status().code(),
                    "replay of plan " + std::to_string(i) + ": " + r.status().message());
    results.push_back(std::move(r).value());
  }
  return results;
}

ChoiceComparison compareChoices(const std::vector<EvaluationResult>& reference,
                                const std::vector<EvaluationResult>& candidate) {
  ChoiceComparison c;
  c.plans = std::min(reference.size(), candidate.size());
  c.sizesMatch = reference.size() == candidate.size();
  for (size_t i = 0; i < c.plans; ++i) {
    const EvaluationResult& ref = reference[i];
    const EvaluationResult& cand = candidate[i];
    if (ref.costs.size() != cand.costs.size() || cand.bestTrack >= ref.costs.size()) {
      c.sizesMatch = false;
      continue;
    }
    if (cand.bestTrack == ref.bestTrack) ++c.identicalChoices;
    if (!ref.costIsExact(cand.bestTrack)) {
      ++c.unjudgedChoices;
      continue;
    }
    const double excess = ref.costs[cand.bestTrack].total - ref.costs[ref.bestTrack].total;
    if (excess > c.worstExcess) {
      c.worstExcess = excess;
      c.worstPlan = i;
    }
  }
  return c;
}

ChoiceComparison compareChoices(const std::vector<RecordedPlan>& reference,
                                const std::vector<EvaluationResult>& candidate) {
  std::vector<EvaluationResult> results;
  results.reserve(reference.size());
  for (const RecordedPlan& p : reference) results.push_back(p.result);
  return compareChoices(results, candidate);
}

}  // namespace cinetrack::test
