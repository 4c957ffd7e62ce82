#pragma once
// SPDX-License-Identifier: MIT
// Every tunable of the planner, with its default. The JSON key of each field, its unit,
// range and whether it may change while a tracker runs are in the key table
// (sdk/config/ConfigKeys.cpp), which the parser, the dump and docs/CONFIG.md follow.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"

namespace cinetrack {

struct Viewpoint {
  double distance = 4.0;     // metres from the target sphere's centre
  double elevationDeg = 20;  // above the target's horizontal plane
  double azimuthDeg = 30;    // about world up; 0 = straight behind, positive = its right
};

struct CostWeights {
  // 0.8 and 1.0 where the paper has 0.4 and 0.2: with blend continuity the smoothness is in
  // the curves themselves, and the rays' criteria may outweigh the motion terms more.
  // Evidence for each in docs/RESULTS.md (sweeps occlusion0.4, collision0.2).
  double occlusion = 0.8;
  // At 0.2 a candidate that cuts through a wall beside a door for a third of a second
  // costs less than one that keeps the target in view around the frame, and the toy
  // maze's camera entered the wall.
  double collision = 1.0;
  double distanceRange = 0.12;
  double viewAngle = 0.04;
  double distanceChange = 0.04;
  double transition = 0.2;
};

struct AdaptiveScaleConfig {
  bool enabled = true;
  int resolution = 8;
  // 0.3, not the paper's 0.1: inside a room every side fails, the scales shrink to their
  // floor and at 0.1 no candidate reaches the door the target walks through.
  double min = 0.3;
  double max = 1.0;
  double inflation = 1.1;
};

enum class Continuity { Penalty, C1, Blend };
// continuity_blend_s's default, shared by the config, the evaluation request and the rule.
constexpr double kDefaultContinuityBlendS = 0.4;
// Rays the tracker casts each frame from the camera to points on the target sphere.
constexpr int kTrackerSphereRays = 6;
enum class PredictorKind { Bullet, Host, ConstantVelocity };
// Exhaustive traces every ray of every track (the reference a GPU evaluator is checked
// against); Pruned stops tracing a track once it can no longer be among the five
// cheapest, which picks the same track with far fewer rays (see CpuTrackEvaluator.h).
enum class EvaluationMode { Exhaustive, Pruned };
// The tracker's plan worker thread: Low lowers it below the host's threads (Linux nice
// 10 via setpriority); elsewhere Low is accepted and changes nothing.
enum class PlanThreadPriority { Normal, Low };

// Beyond this a moving instance's margin (moving_margin_m) is taken for a mistake: a box
// grown by tens of metres hides the whole scene.
constexpr double kMaxMovingMarginM = 10.0;
// A fade back longer than this leaves the camera off its track for good: taken for a
// mistake, like a margin of tens of metres.
constexpr double kMaxViewGuardReleaseS = 10.0;

struct PlannerConfig {
  double horizonS = 5.0;
  int steps = 100;
  int tracks = 2400;
  double tangentRadius = 5.0;
  uint64_t seed = 1;
  double targetRadius = 0.4;
  Vec3 targetOffset{0.0, 1.2, 0.0};
  int targetSamples = 20;
  double rayEpsilon = 1e-4;
  double replanIntervalS = 0.25;
  double replanProgress = 0.1;
  double replanDeviationM = 0.5;
  double replanMinIntervalS = 0.1;
  // Plan at once when at least this many of the tracker's per-frame rays from the camera
  // to the target sphere (kTrackerSphereRays of them) start to be blocked; 0 never.
  int replanOccludedRays = 2;
  // Trace moving instances where their velocities (ct_scene_set_instance_velocity) carry
  // them over the first 1.5 s of a plan, rather than frozen at the commit.
  bool predictInstanceMotion = true;
  // With predictInstanceMotion, how much larger each moving instance is traced on every
  // side (metres), for what a straight-line guess misses: a fall, a bounce, a tumble.
  // Tracks whose camera or line of sight passes this close to a box pay for it.
  double movingMarginM = 0.5;
  // A target further than this from where it was the frame before (beyond what its
  // velocity explains), or from the camera, has jumped: the tracker cuts as on a reset
  // (sdk/tracker/Tracker.h). 0 turns the detector off.
  double teleportDistanceM = 24.0;
  // The view guard (sdk/tracker/ViewGuard.h): while something committed since the played
  // plan blocks the view, show the camera at the nearest nearby spot with the target in
  // full view, and fade back onto the track with this time constant once clear; 0 turns
  // the guard off. It never shows the camera closer than view_guard_min_distance_m to the
  // sphere's centre.
  double viewGuardReleaseS = 0.5;
  double viewGuardMinDistanceM = 1.0;
  CostWeights weights;
  double distanceChangeLambda = 4e-3;
  double decaySigmaRatio = 0.25;
  double decayFloor = 0.25;
  double distanceMin = 2.0;
  double distanceMax = 8.0;
  double minExtentM = 1.0;
  double goalMaxOccluded = 0.1;
  std::vector<Viewpoint> viewpoints = defaultViewpoints();
  AdaptiveScaleConfig adaptiveScale;
  // Blend by default, not the paper's penalty: every re-plan under penalty is a velocity
  // kink, which a 60 Hz camera shows as a burst of jerk (docs/RESULTS.md).
  Continuity continuity = Continuity::Blend;
  // Blend continuity: how long a candidate takes to fade from the played velocity and
  // acceleration into its own course (sdk/evaluator/StartContinuity.h).
  double continuityBlendS = kDefaultContinuityBlendS;
  PredictorKind predictor = PredictorKind::Bullet;
  double lookDampingS = 0.0;
  // Seconds over which the camera fades from the curve it played into a new plan's
  // track (sdk/tracker/SwitchBlend.h); 0 switches at once, as the paper does.
  double switchSmoothingS = 0.0;
  // One more ray per track and step, from the camera point before to the one after: a
  // step whose segment passes through a surface counts as fully collided, so a track
  // cannot cut through a wall thinner than the distance between two samples.
  bool sweptCollision = true;
  bool async = true;
  EvaluationMode evaluation = EvaluationMode::Exhaustive;
  // Pruned: the adaptive-scale histograms count every k-th step of every track.
  int prunedHistogramStride = 4;
  PlanThreadPriority planThreadPriority = PlanThreadPriority::Normal;

  double dt() const { return horizonS / steps; }
  double decaySigma() const { return decaySigmaRatio * horizonS; }

  static std::vector<Viewpoint> defaultViewpoints() {
    return {{4, 20, 30},  {4, 20, -30}, {4, 15, 0},    {4, 10, 90},
            {4, 10, -90}, {4, 15, 150}, {4, 15, -150}, {6, 60, 0}};
  }
};

// Parses a JSON object of overrides onto the defaults (every key is described in
// sdk/config/ConfigKeys.cpp). Unknown keys, wrong types and
// out-of-range values are errors whose message names the key (e.g. "weights.occlusion").
// An empty string or nullptr means all defaults.
Result<PlannerConfig> parsePlannerConfig(const char* json);
// The same overrides applied onto base instead of the defaults.
Result<PlannerConfig> parsePlannerConfigOnto(const char* json, const PlannerConfig& base);

// The configuration as JSON, every key present (for stats dumps and round trips).
std::string plannerConfigToJson(const PlannerConfig& config);

}  // namespace cinetrack
