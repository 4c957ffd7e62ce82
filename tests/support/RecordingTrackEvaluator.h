/* SPDX-License-Identifier: MIT */
#pragma once
// Records every plan a tracker evaluates, so that a run made on one evaluator (the CPU
// reference, async off) can be replayed plan by plan through another and the two
// compared on exactly the same inputs (docs/DESIGN.md#parity: whole runs are compared by
// replay, never by free-running two trackers side by side).
//
//   auto recorder =
//   std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
//   runTracker(scene, config, target, 1.0 / 60.0, false, recorder);
//   auto replayed = replay(recorder->plans(), gpuEvaluator);
//   ChoiceComparison c = compareChoices(recorder->plans(), replayed.value());
//   EXPECT_TRUE(c.withinSpecBounds());

#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "sdk/evaluator/TrackEvaluator.h"

namespace cinetrack::test {

// Everything one evaluate() call saw and returned. Copies share the track set and the
// snapshot, so a plan stays replayable for as long as any copy lives.
struct RecordedPlan {
  std::shared_ptr<const TrackSet> tracks;  // a copy of the request's set
  EvaluationRequest request;               // request.tracks points at *tracks
  RaySnapshotPtr snapshot;                 // the snapshot the plan traced, kept alive
  EvaluationResult result;                 // what the inner evaluator returned
};

// A TrackEvaluator that forwards to an inner one and records each successful plan.
// Snapshots must be owned by a shared_ptr (every RayBackend's commit() makes them so);
// a snapshot that is not makes evaluate() return InvalidState without evaluating.
// Thread-safe like the interface: calls may overlap, plans are appended in the order
// they finish.
class RecordingTrackEvaluator final : public TrackEvaluator {
 public:
  explicit RecordingTrackEvaluator(std::shared_ptr<TrackEvaluator> inner);

  const char* name() const override { return inner_->name(); }
  bool tracesMotionSlices() const override { return inner_->tracesMotionSlices(); }
  Result<EvaluationResult> evaluate(const RaySnapshot& scene,
                                    const EvaluationRequest& request) override;

  std::vector<RecordedPlan> plans() const;
  size_t planCount() const;
  void clear();

 private:
  std::shared_ptr<TrackEvaluator> inner_;
  mutable std::mutex mutex_;
  std::vector<RecordedPlan> plans_;
};

// Which snapshot the replaying evaluator traces for a recorded one; the identity unless
// the recording ran on a backend that keeps several (see MirroredRayBackend).
using SnapshotSelector = std::function<const RaySnapshot&(const RaySnapshot& recorded)>;

// Evaluates every recorded request again through evaluator, in order. The first failure
// is returned with the index of its plan in the message.
Result<std::vector<EvaluationResult>> replay(const std::vector<RecordedPlan>& plans,
                                             TrackEvaluator& evaluator,
                                             const SnapshotSelector& selectSnapshot = nullptr);

// docs/DESIGN.md#parity's bounds on the choice: the candidate's chosen track, scored by the
// reference's own costs, within kChoiceCostTolerance of the reference minimum in every
// plan, and the same track in at least kMinIdenticalChoiceShare of the plans.
constexpr double kChoiceCostTolerance = 2e-3;
constexpr double kMinIdenticalChoiceShare = 0.99;

struct ChoiceComparison {
  size_t plans = 0;
  size_t identicalChoices = 0;
  double worstExcess = 0;  // max over plans of refCost(candidate's pick) - refCost(ref's pick)
  size_t worstPlan = 0;
  bool sizesMatch = true;  // every plan has as many costs on both sides
  // Plans where the candidate picked a track the reference only bounded (a pruned
  // reference): the choice cannot be judged, so these fail the bounds. Record reference
  // runs with EvaluationMode::Exhaustive.
  size_t unjudgedChoices = 0;

  double identicalShare() const {
    return plans ? static_cast<double>(identicalChoices) / plans : 1.0;
  }
  bool withinSpecBounds() const {
    return sizesMatch && unjudgedChoices == 0 && worstExcess <= kChoiceCostTolerance &&
           identicalShare() >= kMinIdenticalChoiceShare;
  }
};

ChoiceComparison compareChoices(const std::vector<EvaluationResult>& reference,
                                const std::vector<EvaluationResult>& candidate);
ChoiceComparison compareChoices(const std::vector<RecordedPlan>& reference,
                                const std::vector<EvaluationResult>& candidate);

}  // namespace cinetrack::test
