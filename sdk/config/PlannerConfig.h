#pragma once
// SPDX-License-Identifier: MIT
// Every tunable of the planner, with its default, grouped by the stage or component that
// reads it. Each group is one object of the JSON configuration (tracks.count is
// {"tracks": {"count": ...}}); the key of each field, its unit, range and whether it may
// change while a tracker runs are in the key table (sdk/config/ConfigKeys.cpp), which the
// parser, the dump, the JSON Schema and docs/CONFIG.md follow.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"

namespace cinetrack {

struct Viewpoint {
  double distance = 4.0;     // metres from the target sphere's centre, (0, 1000]
  double elevationDeg = 20;  // degrees above the target's horizontal plane, (-90, 90)
  double azimuthDeg = 30;    // degrees about world up; 0 = straight behind, positive = its right
};

enum class Continuity { Penalty, C1, Blend };
// evaluation.continuity_blend_s's default, shared by the config, the evaluation request
// and the rule.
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

// Beyond this a moving instance's margin (prediction.moving_margin_m) is taken for a
// mistake: a box grown by tens of metres hides the whole scene.
constexpr double kMaxMovingMarginM = 10.0;
// Largest camera radius (evaluation.camera_radius_m), metres.
constexpr double kMaxCameraRadiusM = 10.0;
// A fade back longer than this leaves the camera off its track for good: taken for a
// mistake, like a margin of tens of metres.
constexpr double kMaxViewGuardReleaseS = 10.0;
// The longest editor-cut interval and unseen time, seconds (cuts.min_interval_s, cuts.unseen_s).
constexpr double kMaxCutIntervalS = 3600.0;
// The same bound on the guard's way to a clear spot (view_guard.engage_s), and the
// largest speed (m/s) and acceleration (m/s^2) its limits take.
constexpr double kMaxViewGuardEngageS = 10.0;
constexpr double kMaxViewGuardSpeedMS = 1e4;
constexpr double kMaxViewGuardAccelMS2 = 1e6;
// Longest orbit.recenter_idle_s and orbit.recenter_time_s, seconds.
constexpr double kMaxOrbitSeconds = 3600.0;

// "tracks": the candidate track set, sampled once at creation (all creation-only).
struct TrackSetConfig {
  int count = 2400;            // candidate tracks scored per plan, 1..100000
  double horizonS = 5.0;       // seconds each plan looks ahead, (0, 60]
  int steps = 100;             // time steps per track over the horizon, 1..1000
  double tangentRadius = 5.0;  // canonical-frame radius of the tangents' ball, (0, 1000]
  uint64_t seed = 1;           // the track sample's PCG32 seed, any 64-bit value
  double minExtentM = 1.0;     // metres, the transform's smallest base length, > 0
};

// "target": the sphere that stands for the target when rays are cast at it.
struct TargetConfig {
  double radiusM = 0.4;         // metres, (0, 1000]
  Vec3 offsetM{0.0, 1.2, 0.0};  // metres from the target's position, each in [-1000, 1000]
  int samples = 20;             // rays from each camera point to the sphere, 1..255
};

// Each weight multiplies one criterion's cost; each is >= 0, unitless.
struct CostWeights {
  // 0.8 and 1.0 where the paper has 0.4 and 0.2: with blend continuity the smoothness is in
  // the curves themselves, and the rays' criteria may outweigh the motion terms more.
  // Evidence for each in docs/RESULTS.md (sweeps occlusion0.4, collision0.2).
  double occlusion = 0.8;
  // At 0.2 a candidate that cuts through a wall beside a door for a third of a second
  // costs less than one that keeps the target in view around the frame, and the toy
  // maze's camera entered the wall.
  double collision = 1.0;
  double distanceRange = 0.12;   // a step outside costs.distance_range_m
  double viewAngle = 0.04;       // the view direction's turn per step
  double distanceChange = 0.04;  // the distance's change per step
  double transition = 0.2;       // once per track: the turn from the played velocity
  // Once per track: the size of the change from the played velocity to the candidate's
  // own start velocity, which blend's fade removes with jerk in proportion to it
  // (CostTerms.h, velocityChangeCost). 0 scores only the turn.
  double velocityChange = 0;
};

// "costs": how a track is scored (all run-time).
struct CostConfig {
  CostWeights weights;                   // each >= 0
  double distanceMinM = 2.0;             // metres from the sphere's centre, >= 0, below max
  double distanceMaxM = 8.0;             // metres, <= 1000
  // Metres beyond either bound of the range at which a step's range cost reaches its full
  // 1, rising linearly from 0 at the bound; [0, 1000], 0 the paper's step.
  double distanceRangeRampM = 0.0;
  // Metres beyond target.radius_m: a camera point closer than radius plus this to the
  // sphere's centre sees none of the target (its rays that are not collided count as
  // occluded; TrackCostAccumulator::occlusionCount), [0, 1000]. From so close the sphere's
  // samples are all visible while the character's body fills the view.
  double nearTargetMarginM = 0.6;
  double distanceChangeLambdaM2 = 4e-3;  // square metres, the distance-change saturation, > 0
  double decaySigmaRatio = 0.25;         // the time weight's width over the horizon, > 0
  double decayFloor = 0.25;              // the time weight's floor, [0, 1]
};

// "schedule": when the tracker plans again, and when it cuts instead (all run-time).
struct ScheduleConfig {
  double intervalS = 0.25;    // seconds, plan at least this often, > 0
  double progress = 0.1;      // share of the played track's horizon played, (0, 1]
  double deviationM = 0.5;    // metres of the target from its prediction, > 0
  double minIntervalS = 0.1;  // seconds between two plans at least, >= 0
  // Plan at once when at least this many of the tracker's per-frame rays from the camera
  // to the target sphere (kTrackerSphereRays of them) start to be blocked; 0 never.
  int occludedRays = 2;
  // Metres: a target further than this from where it was the frame before (beyond what
  // its velocity explains), or from the camera, has jumped: the tracker cuts as on a
  // reset (sdk/tracker/Tracker.h). [0, 1000]; 0 turns the detector off.
  double teleportDistanceM = 24.0;
};

// "goal": the viewpoints a plan aims for at the end of its horizon.
struct GoalConfig {
  // In priority order, 1 to kMaxViewpoints of them (run-time).
  std::vector<Viewpoint> viewpoints = defaultViewpoints();
  double maxOccluded = 0.1;  // share of blocked rays a goal may have, [0, 1] (creation)

  static std::vector<Viewpoint> defaultViewpoints() {
    return {{4, 20, 30},  {4, 20, -30}, {4, 15, 0},    {4, 10, 90},
            {4, 10, -90}, {4, 15, 150}, {4, 15, -150}, {6, 60, 0}};
  }
};

// "adaptive_scale": how each side of the track space follows where rays fail (all
// creation-only).
struct AdaptiveScaleConfig {
  bool enabled = true;  // false: every side keeps scale 1
  int resolution = 8;   // histogram bins per half-axis, 1..64
  // 0.3, not the paper's 0.1: inside a room every side fails, the scales shrink to their
  // floor and at 0.1 no candidate reaches the door the target walks through.
  double min = 0.3;        // smallest scale of a side, > 0, at most max
  double max = 1.0;        // largest scale of a side, > 0
  double inflation = 1.1;  // growth of a side without fails, per plan, >= 1
};

// "view_guard" (sdk/tracker/ViewGuard.h): while something committed since the played plan
// blocks the view, steer the shown camera to the nearest nearby spot with the target in
// full view, and back onto the track once clear (all run-time).
struct ViewGuardConfig {
  // Seconds, the time constant of the way back, [0, kMaxViewGuardReleaseS]; 0 turns the
  // guard off.
  double releaseS = 0.5;
  // Seconds, the time constant of the way to a clear spot, [0, kMaxViewGuardEngageS]; 0
  // puts the camera at the spot in the frame it is found.
  double engageS = 0.0;
  // The offset's speed, m/s, (0, kMaxViewGuardSpeedMS], and acceleration, m/s^2,
  // (0, kMaxViewGuardAccelMS2], on both ways.
  double maxSpeedMS = 12.0;
  double maxAccelMS2 = 150.0;
  // Metres: the guard never shows the camera closer to the sphere's centre, [0, 1000].
  double minDistanceM = 1.0;
};

// "prediction": the target's predicted path and the scene's moving instances.
struct PredictionConfig {
  PredictorKind predictor = PredictorKind::Bullet;  // run-time
  // Trace moving instances where their velocities (ct_scene_set_instance_velocity) carry
  // them over the first 1.5 s of a plan, rather than frozen at the commit (creation).
  bool instanceMotion = true;
  // With instanceMotion, metres each moving instance is traced larger on every side, for
  // what a straight-line guess misses: a fall, a bounce, a tumble. Tracks whose camera or
  // line of sight passes this close to a box pay for it. [0, kMaxMovingMarginM] (creation).
  double movingMarginM = 0.5;
};

// "evaluation": how a plan traces its tracks' rays and joins them to the played curve
// (all creation-only).
struct EvaluationConfig {
  EvaluationMode mode = EvaluationMode::Pruned;
  // Pruned: the adaptive-scale histograms count every k-th target ray of each step of
  // every track (EvaluationRequest::isHistogramRay), 1..1024.
  int prunedHistogramStride = 20;
  double rayEpsilonM = 1e-4;  // metres each ray stops short of its end point, >= 0
  // One more ray per track and step, from the camera point before to the one after: a
  // step whose segment passes through a surface counts as fully collided, so a track
  // cannot cut through a wall thinner than the distance between two samples.
  bool sweptCollision = true;
  // The camera is a sphere of this radius, metres, in [0, kMaxCameraRadiusM]: a camera
  // point closer than it to a surface counts as collided in the plans, the view guard and
  // the inside check (sdk/ray/CameraClearance.h). About a near plane; 0: a point.
  double cameraRadiusM = 0.2;
  // Blend by default, not the paper's penalty: every re-plan under penalty is a velocity
  // kink, which a 60 Hz camera shows as a burst of jerk (docs/RESULTS.md).
  Continuity continuity = Continuity::Blend;
  // Blend continuity: seconds a candidate takes to fade from the played velocity and
  // acceleration into its own course (sdk/evaluator/StartContinuity.h), > 0, at most the
  // horizon.
  double continuityBlendS = kDefaultContinuityBlendS;
};

// "playback": how the tracker plays the chosen track and aims along it (all run-time).
struct PlaybackConfig {
  // Seconds over which the camera fades from the curve it played into a new plan's
  // track (sdk/tracker/SwitchBlend.h), >= 0; 0 switches at once, as the paper does.
  double switchSmoothingS = 0.0;
  // Seconds, the time constant of the look-at smoothing, >= 0; 0 looks straight at the
  // sphere's centre.
  double lookDampingS = 0.0;
};

// "framing": where the target sphere's centre is shown on screen (all run-time;
// sdk/tracker/Framing.h). Screen positions are normalised device coordinates, x right and
// y up, -1 to 1 from edge to edge.
struct FramingConfig {
  double screenX = 0.0;        // [-1, 1]; e.g. -1/3 for a rule of thirds, 0.3 for a shoulder
  double screenY = 0.0;        // [-1, 1]
  double verticalFovDeg = 60;  // the host camera's vertical field of view, degrees, (0, 180)
  double aspect = 16.0 / 9.0;  // the host's width over height, (0, 10]
  double deadZoneWidth = 0.0;  // the zone the centre may drift in unfollowed, [0, 2]
  double deadZoneHeight = 0.0; // [0, 2]
};

// "orbit": the player's look input (ct_tracker_set_look_input, sdk/tracker/OrbitInput.h;
// all run-time).
struct OrbitConfig {
  // Degrees: the camera's elevation above the sphere's centre that the player's pitch
  // may reach, each in [-89, 89], min at most max.
  double pitchMinDeg = -20;
  double pitchMaxDeg = 60;
  // Seconds without input before the camera recenters onto the planner's own track,
  // [0, kMaxOrbitSeconds].
  double recenterIdleS = 3.0;
  // Seconds the recentering takes (a smoothstep of the offset to zero),
  // [0, kMaxOrbitSeconds]; 0 drops the offset at once.
  double recenterTimeS = 1.0;
};

// "threads": where plans run (all creation-only).
struct ThreadConfig {
  bool async = true;  // plans on the tracker's worker thread; false: inside the update
  // Low by default: a plan thread woken at the host's priority takes the host thread's
  // core for a scheduler slice (milliseconds) in the update that launches the plan.
  PlanThreadPriority planPriority = PlanThreadPriority::Low;
};

// "cuts" (sdk/tracker/EditorCut.h): the editor's cut to a viewpoint that sees the target
// when it has been out of sight and the played plan shows no way back (all run-time).
struct CutsConfig {
  bool enabled = true;
  // Seconds between two editor cuts, at least, [0, kMaxCutIntervalS].
  double minIntervalS = 10.0;
  // Seconds the target must have been out of sight of the shown camera, [0, kMaxCutIntervalS].
  double unseenS = 1.0;
  // Degrees the viewing direction turns at a cut, at least, [0, 180].
  double minAngleDeg = 30.0;
};

struct PlannerConfig {
  TrackSetConfig tracks;
  TargetConfig target;
  CostConfig costs;
  ScheduleConfig schedule;
  GoalConfig goal;
  AdaptiveScaleConfig adaptiveScale;
  ViewGuardConfig viewGuard;
  PredictionConfig prediction;
  EvaluationConfig evaluation;
  PlaybackConfig playback;
  FramingConfig framing;
  ThreadConfig threads;
  CutsConfig cuts;
  OrbitConfig orbit;

  double dt() const { return tracks.horizonS / tracks.steps; }
  double decaySigma() const { return costs.decaySigmaRatio * tracks.horizonS; }
};

// Parses a JSON object of overrides onto the defaults (every key is described in
// sdk/config/ConfigKeys.cpp). Unknown keys, keys of an older layout (renamedConfigKeys()),
// wrong types and out-of-range values are errors whose message names the key (e.g.
// "costs.weights.occlusion"). An empty string or nullptr means all defaults.
Result<PlannerConfig> parsePlannerConfig(const char* json);
// The same overrides applied onto base instead of the defaults.
Result<PlannerConfig> parsePlannerConfigOnto(const char* json, const PlannerConfig& base);

// The configuration as JSON, every key present (for stats dumps and round trips).
std::string plannerConfigToJson(const PlannerConfig& config);

}  // namespace cinetrack
