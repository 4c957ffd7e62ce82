/* SPDX-License-Identifier: MIT */
#pragma once
// One plan, start to finish (paper sections 4 and 5): from the predicted target path and
// the camera's start, pick the goal viewpoint, place the animation space between the
// two, evaluate every track and keep the cheapest. The planner holds no state between
// plans apart from the sampled track set and scratch buffers; the scheduling, the
// adaptive scales and the played track belong to the Tracker.

#include <memory>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/core/Status.h"
#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/evaluator/EvaluationResult.h"
#include "sdk/evaluator/TrackEvaluator.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracks/TrackSet.h"
#include "sdk/viewpoints/GoalSelector.h"

namespace cinetrack {

struct PlanRequest {
  SceneSnapshotPtr scene;             // traced for the whole plan, whatever the host does meanwhile
  double startTime = 0;               // t_i: the plan's track starts here
  Vec3 startPosition = Vec3::Zero();  // q_start: where the camera will be at t_i
  bool firstPlan = true;              // no played track to continue from
  Vec3 playedVelocity = Vec3::Zero();      // the played track's velocity at t_i
  Vec3 playedAcceleration = Vec3::Zero();  // and its acceleration (blend continuity)
  // B(t_i + k dt) for k = 0..steps: the target's predicted base position.
  std::vector<Vec3> predictedPath;
  Vec3 fallbackHeading{0, 0, -1};  // the last known heading of the target
  HalfAxisScales scales;           // current adaptive scales
  std::vector<Viewpoint> viewpoints;
  bool wantVisibilityTexture = false;
  // Scene::motionSlices of scene, when the planner traces them (tracesMotionSlices()).
  std::vector<RaySnapshotPtr> motionSlices;
};

// One of the cheapest tracks of a plan, kept for debug drawing.
struct RankedTrack {
  size_t index = 0;          // into the sampled track set
  double cost = 0;           // its exact total, transition included
  std::vector<Vec3> points;  // the track in the world at the plan's steps k = 0..steps
};

// How many of a plan's cheapest tracks PlanResult::bestTracks keeps.
constexpr size_t kRankedTracks = 5;

struct PlanResult {
  double startTime = 0;
  double horizon = 0;
  size_t trackIndex = 0;
  AnimationTransform transform;
  // The chosen curve in the world, as the camera plays it.
  WorldTrack track{CanonicalTrack{Vec3::Zero(), Vec3::Zero()}, AnimationTransform{}, 1.0};
  GoalSelection goal;
  std::vector<Vec3> predictedPath;  // as requested, for deviation checks and debug drawing
  EvaluationResult evaluation;      // every track's costs, histograms, optional texture
  // Occluded + collided rays of the chosen track per step k = 1..steps, out of N: the
  // planner's own expectation of what the camera will see.
  std::vector<uint8_t> chosenTrackBlocked;
  int targetSamples = 0;
  double meanCostOfFiveBest = 0;  // paper figure 8c
  double elapsedMs =
      0;  // launch to result when the tracker ran it: prediction and any wait for the pool included
  bool predictorFallback = false;  // the predictor answered with constant velocity
  uint64_t sceneVersion = 0;       // of the committed scene the plan traced
  // The kRankedTracks cheapest tracks with exact costs (fewer when there are fewer),
  // cheapest first: the first is the chosen one. Sampled once per plan, on the thread that
  // plans, so that reading them costs the tracker's update nothing.
  std::vector<RankedTrack> bestTracks;

  // Fraction of the target's samples the planner expects to see at time t.
  double expectedVisibility(double t) const;
};

// The mean of the five cheapest exact totals (fewer when there are fewer tracks), the
// paper's figure 8c.
double meanOfFiveCheapest(const EvaluationResult& evaluation);

// The indices of the count cheapest tracks with exact costs, cheapest first, ties going to
// the lower index (the argmin rule of lowestCostTrack).
std::vector<size_t> cheapestTracks(const EvaluationResult& evaluation, size_t count);

class Planner {
 public:
  static Result<std::unique_ptr<Planner>> create(const PlannerConfig& config,
                                                 std::shared_ptr<TrackEvaluator> evaluator);

  // One plan. The request's path must hold steps + 1 points. Safe to run on a worker
  // thread; one plan at a time per planner.
  Result<PlanResult> plan(const PlanRequest& request);

  const PlannerConfig& config() const { return config_; }
  // Takes the run-time keys of config (ConfigKeys.h) for the plans from now on; its
  // creation keys must be the planner's own. Never while a plan runs.
  void applyRuntimeConfig(const PlannerConfig& config);
  const TrackSet& tracks() const { return tracks_; }
  const TrackEvaluator& evaluator() const { return *evaluator_; }
  // Whether plans use PlanRequest::motionSlices: the config asks for them and the
  // evaluator traces them. Callers need not build slices otherwise.
  bool tracesMotionSlices() const;

 private:
  // The evaluation request of one plan: the fields set from the config at creation, and
  // this plan's transform, times, sphere centres and continuity.
  const EvaluationRequest& requestFor(const PlanRequest& in, const AnimationTransform& transform);
  // PlanResult::bestTracks from the evaluation, each sampled at the plan's steps.
  void keepBestTracks(const EvaluationRequest& request, PlanResult& out) const;
  // The chosen track's own rays again (steps * N, a small share of the plan), so the
  // tracker knows what the camera is expected to see without the whole texture.
  void traceChosenTrack(const RaySnapshot& rays, const EvaluationRequest& request, PlanResult& out);
  Planner(const PlannerConfig& config, std::shared_ptr<TrackEvaluator> evaluator,
          GoalSelector goalSelector);

  PlannerConfig config_;
  TrackSet tracks_;
  TrackSet::HalfAxisExtents extents_;
  std::shared_ptr<TrackEvaluator> evaluator_;
  GoalSelector goalSelector_;
  EvaluationRequest request_;  // the config's fields set once; per-plan fields each plan
  std::vector<RayQuery> chosenRays_;
  std::vector<RayClass> chosenClasses_;
};

}  // namespace cinetrack
