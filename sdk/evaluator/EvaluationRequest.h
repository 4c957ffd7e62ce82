/* SPDX-License-Identifier: MIT */
#pragma once
// Everything one plan's evaluation needs, in plain data, the same for every evaluator
// backend (CPU here, Vulkan on the GPU): the canonical tracks, where the plan places
// them, where the target sphere is at each time step, and how to score.
//
// Time steps: t_k = startTime + k * dt, k = 0..steps, track parameter u_k = k / steps,
// horizon h = steps * dt. Step 0 is the plan's start (the camera at q_start); rays and
// per-step costs are taken at k = 1..steps only.

#include <algorithm>
#include <cmath>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/core/Status.h"
#include "sdk/costs/CostParameters.h"
#include "sdk/evaluator/StartContinuity.h"
#include "sdk/math/Types.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {

// Upper bounds a backend may size fixed arrays by. Visibility counts are 8-bit.
constexpr int kMaxTargetSamples = 255;

struct EvaluationRequest {
  // Not owned; must outlive the call. A backend may keep a prepared copy of the set
  // (e.g. uploaded to the GPU) and reuse it while the set's content is unchanged.
  const TrackSet* tracks = nullptr;
  AnimationTransform transform;  // M of this plan, half-axis scales included

  double startTime = 0;  // t_i, seconds
  double dt = 0.05;      // seconds
  int steps = 100;

  // World-space centre of the target sphere (B(t_k) + target.offset_m) for k = 0..steps:
  // steps + 1 entries.
  std::vector<Vec3> sphereCentres;
  // The target samples relative to the centre: the unit Fibonacci points times the
  // target radius (docs/DESIGN.md#rays); N = size(), 1..kMaxTargetSamples.
  std::vector<Vec3> sampleOffsets;

  CostParameters costs;
  float rayEpsilon = 1e-4f;  // tfar = distance - rayEpsilon

  // The velocity (m/s, world) the camera plays at startTime, for the transition cost and
  // for C1 and blend continuity. Ignored on the first plan, when there is no played track.
  bool firstPlan = true;
  Vec3 playedVelocity = Vec3::Zero();
  // Penalty: the transition cost of paper equation 10. C1 and blend (not on the first
  // plan): every candidate starts with playedVelocity, see StartContinuity.h; under C1
  // the transition cost is then 0, under blend it scores the sampled track's own start.
  Continuity continuity = Continuity::Penalty;
  // The played acceleration (m/s^2) at startTime, which
  // blend candidates also start with, and the fade's length in seconds (0 < T_b <= h).
  Vec3 playedAcceleration = Vec3::Zero();
  double continuityBlendS = kDefaultContinuityBlendS;

  // Adaptive-scale histograms: R bins per half-axis over these extents, normally
  // tracks->halfAxisExtents(steps), computed once per track set by the caller.
  int histogramResolution = 8;
  TrackSet::HalfAxisExtents halfAxisExtents;

  // Whether to return the per-(track, step) occluded/collided counts (debug views,
  // parity tests); the plan itself needs only costs and histograms.
  bool wantVisibilityTexture = false;

  // Exhaustive (the request's default) traces every ray.
  // Pruned allows an evaluator that knows how to stop tracing a track once it cannot be
  // among the five cheapest: costs[j] is then exact only where EvaluationResult says so.
  // Every evaluator's histograms then count every histogramStride-th target ray of every
  // track (isHistogramRay), so that a pruned request gets the same histograms, and so the
  // same next scales, from every backend. An evaluator without pruning traces every ray
  // and still counts only that subsample. A request for the visibility texture is
  // answered exhaustively, with every ray counted.
  EvaluationMode mode = EvaluationMode::Exhaustive;
  int histogramStride = 20;  // 1..1024, PlannerConfig's default
  // The stride the answer's histograms count: histogramStride (at least 1) for a pruned
  // request without a texture, else 1.
  int answeredHistogramStride() const {
    return mode == EvaluationMode::Pruned && !wantVisibilityTexture ? std::max(1, histogramStride)
                                                                    : 1;
  }
  // Whether target ray `sample` (0..N-1) of step k (1..steps) is in the histogram
  // subsample at this stride: (k + sample) % stride == 0. The rays taken turn with the
  // step, so every step of every track gives about N / stride of its rays. The rays of
  // one step start at one camera point and mostly agree, while the bins are by camera
  // point; so this subsample follows the full histograms more closely than whole steps
  // taken every stride-th (docs/BENCHMARKS.md, "The adaptive scales from the subsample").
  static bool isHistogramRay(int step, int sample, int stride) {
    return (step + sample) % stride == 0;
  }
  // The first of them, 0..stride-1: the others follow every stride-th sample.
  static int firstHistogramRay(int step, int stride) { return (stride - step % stride) % stride; }

  // Swept collision (config evaluation.swept_collision). Per track and step k, one
  // more ray from the camera point at k - 1 to the one at k, cast like the target rays
  // (float end points, tfar = length - rayEpsilon): any hit means the camera passes
  // through a surface during the step, and the step's collision criterion becomes 1
  // (as if all N rays collided). The histograms and the occluded/collided ray counts
  // stay those of the target rays; EvaluationResult::rayCount counts the sweep rays too.
  // False: no sweep ray, the paper's costs.
  bool sweptCollision = true;

  // The camera's radius, metres (config evaluation.camera_radius_m, sdk/ray/CameraClearance.h).
  // Above 0, each step also casts kClearanceRays clearance rays from its camera point, the
  // radius long, and any hit marks the step crossed, as the sweep ray's does; the sweep ray
  // runs on by the radius past the step's camera point. 0: neither, the point camera.
  float cameraRadius = 0;

  // Motion prediction: the scene as it will be, motionSliceS apart after
  // the scene the request is evaluated against (slice 0): step k traces the slice
  // nearest its time since the start, k * dt, and every step past the last slice that
  // one. Empty: every step traces the scene passed to evaluate(). An
  // evaluator that cannot trace slices says so (TrackEvaluator::tracesMotionSlices) and
  // is never given any.
  std::vector<RaySnapshotPtr> motionSlices;
  double motionSliceS = kMotionSliceS;

  // weight(t_k) * dt for k = 0..steps (0 at k = 0, which no cost reads): the time weights
  // every evaluator integrates its step costs with (docs/DESIGN.md#costs).
  void weightDtInto(std::vector<double>& out) const;
  // Every target ray's end, k = 1..steps, the samples of a step together, xyz each,
  // rounded to float once (roundToFloat): the same bits on every evaluator.
  void floatTargetsInto(std::vector<float>& out) const;

  // 0 for the scene passed to evaluate(), s for motionSlices[s - 1].
  int motionSliceOfStep(int k) const {
    if (motionSlices.empty()) return 0;
    const long slice = std::lround(k * dt / motionSliceS);
    return static_cast<int>(std::min<long>(slice, static_cast<long>(motionSlices.size())));
  }
  // Steps first..last (1-based) that trace one slice (motionSliceOfStep), in step order:
  // what an evaluator casts in one go. One run of every step without slices.
  struct SliceRun {
    int first = 1, last = 1, slice = 0;
  };
  std::vector<SliceRun> motionSliceRuns() const {
    std::vector<SliceRun> runs;
    for (int k = 1; k <= steps; ++k) {
      const int slice = motionSliceOfStep(k);
      if (runs.empty() || runs.back().slice != slice)
        runs.push_back({k, k, slice});
      else
        runs.back().last = k;
    }
    return runs;
  }
  // What a run's steps trace: scene itself for slice 0, else that motion slice.
  const RaySnapshot& sceneOfSlice(int slice, const RaySnapshot& scene) const {
    return slice == 0 ? scene : *motionSlices[static_cast<size_t>(slice) - 1];
  }

  double horizon() const { return steps * dt; }
  int targetSamples() const { return static_cast<int>(sampleOffsets.size()); }
  // Rays cast per track and step: the N target rays, with sweptCollision the sweep, and
  // the inside probe. The probe (sdk/ray/InsideProbe.h, always cast) runs from the step's
  // camera point straight up past the top of the step's scene or motion slice; when it
  // reads Collided the camera point is inside a closed mesh, whether or not the target
  // is too, and the step counts as crossed. Like the sweep, it is counted in
  // EvaluationResult::rayCount and nowhere else, as are the clearance rays.
  int raysPerStep() const {
    return targetSamples() + (sweptCollision ? 1 : 0) + 1 + clearanceRayCount(cameraRadius);
  }
  // The continuity rule in force: penalty on the first plan, whatever the config says.
  StartContinuity startContinuity() const {
    return StartContinuity{firstPlan ? Continuity::Penalty : continuity, horizon(),
                           continuityBlendS};
  }
  // Whether the transition cost is scored: after the first plan, unless C1 makes every
  // candidate leave along the played velocity.
  bool scoresTransition() const { return !firstPlan && continuity != Continuity::C1; }

  // The fields that come straight from the config: steps, dt, sample offsets, cost
  // parameters, ray epsilon, continuity, histogram resolution, swept collision, camera radius. The
  // caller adds the tracks, transform, start time, sphere centres, played velocity and extents.
  static EvaluationRequest fromConfig(const PlannerConfig& config);

  // InvalidArgument naming the first field that no backend can evaluate: missing or
  // empty tracks, sizes that do not match steps, non-finite numbers, counts over the
  // documented maxima (including more than 2^32 - 1 rays in total, sweep rays and inside
  // probes included, the histograms' and ray counters' range).
  Status validate() const;
};

}  // namespace cinetrack
