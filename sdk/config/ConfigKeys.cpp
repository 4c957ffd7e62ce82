// SPDX-License-Identifier: MIT
#include "sdk/config/ConfigKeys.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/evaluator/EvaluationRequest.h"

namespace cinetrack {

namespace {

// Limits that keep one plan's ray count bounded. The sample count and histogram
// resolution are the evaluators' own limits (8-bit visibility counts, fixed GPU arrays).
constexpr double kMaxSteps = 1000;
constexpr double kMaxTracks = 100000;
constexpr double kMaxHistogramStride = 1024;

const char* const kContinuityChoices[] = {"penalty", "c1", "blend", nullptr};
const char* const kPredictorChoices[] = {"bullet", "host", "constant_velocity", nullptr};
const char* const kEvaluationChoices[] = {"exhaustive", "pruned", nullptr};
const char* const kPriorityChoices[] = {"normal", "low", nullptr};
static_assert(sizeof(Continuity) == sizeof(int) && sizeof(PredictorKind) == sizeof(int) &&
                  sizeof(EvaluationMode) == sizeof(int) &&
                  sizeof(PlanThreadPriority) == sizeof(int),
              "Choice keys store their enum as an int");

constexpr ConfigPhase kCreation = ConfigPhase::Creation;
constexpr ConfigPhase kRuntime = ConfigPhase::Runtime;
constexpr double kNoLimit = 0;
constexpr Bound O = Bound::Open, C = Bound::Closed, N = Bound::None;
constexpr double kD = kMaxCameraDistance;

#define CT_FIELD(member) [](PlannerConfig& c) -> void* { return &c.member; }

using Field = void* (*)(PlannerConfig&);

ConfigKey number(const char* path, double lo, Bound loBound, double hi, Bound hiBound,
                 const char* unit, ConfigPhase phase, const char* summary, Field field) {
  return ConfigKey{
      path, ConfigType::Number, lo, loBound, hi, hiBound, nullptr, unit, phase, summary, field};
}
ConfigKey integer(const char* path, double lo, double hi, const char* unit, ConfigPhase phase,
                  const char* summary, Field field) {
  return ConfigKey{path, ConfigType::Integer, lo, C, hi, C, nullptr, unit, phase, summary, field};
}
ConfigKey typed(const char* path, ConfigType type, const char* unit, ConfigPhase phase,
                const char* summary, Field field, double lo = kNoLimit, Bound loBound = N,
                double hi = kNoLimit, Bound hiBound = N) {
  return ConfigKey{path, type, lo, loBound, hi, hiBound, nullptr, unit, phase, summary, field};
}
ConfigKey choice(const char* path, const char* const* choices, ConfigPhase phase,
                 const char* summary, Field field) {
  return ConfigKey{path, ConfigType::Choice, kNoLimit, N, kNoLimit, N, choices, "-", phase, summary,
                   field};
}

// One function per group, in the order the dump and the docs list them.
void addTrackKeys(std::vector<ConfigKey>& keys) {
  keys.insert(keys.end(),
              {
                  integer("tracks.count", 1, kMaxTracks, "-", kCreation,
                          "candidate tracks scored per plan", CT_FIELD(tracks.count)),
                  number("tracks.horizon_s", 0, O, kMaxHorizonS, C, "s", kCreation,
                         "how far ahead each plan looks (h)", CT_FIELD(tracks.horizonS)),
                  integer("tracks.steps", 1, kMaxSteps, "-", kCreation,
                          "time steps per track over the horizon", CT_FIELD(tracks.steps)),
                  number("tracks.tangent_radius", 0, O, kD, C, "-", kCreation,
                         "radius of the ball the canonical tracks' tangents are drawn from",
                         CT_FIELD(tracks.tangentRadius)),
                  typed("tracks.seed", ConfigType::Seed, "-", kCreation, "the track set's seed",
                        CT_FIELD(tracks.seed)),
                  number("tracks.min_extent_m", 0, O, kNoLimit, N, "m", kCreation,
                         "the transform's smallest base length", CT_FIELD(tracks.minExtentM)),
              });
}

void addTargetKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          number("target.radius_m", 0, O, kD, C, "m", kCreation,
                 "radius of the sphere that stands for the target", CT_FIELD(target.radiusM)),
          typed("target.offset_m", ConfigType::Vec3, "m", kCreation,
                "that sphere's centre relative to the target's position", CT_FIELD(target.offsetM),
                -kD, C, kD, C),
          integer("target.samples", 1, kMaxTargetSamples, "rays", kCreation,
                  "rays from each camera point to the sphere", CT_FIELD(target.samples)),
      });
}

void addCostKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          number("costs.weights.occlusion", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of blocked sight rays", CT_FIELD(costs.weights.occlusion)),
          number("costs.weights.collision", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of a camera inside or through geometry",
                 CT_FIELD(costs.weights.collision)),
          number("costs.weights.distance_range", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of leaving costs.distance_range_m", CT_FIELD(costs.weights.distanceRange)),
          number("costs.weights.view_angle", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of the view direction's turn per step", CT_FIELD(costs.weights.viewAngle)),
          number("costs.weights.distance_change", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of the distance's change per step",
                 CT_FIELD(costs.weights.distanceChange)),
          number("costs.weights.transition", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of the turn from the played velocity", CT_FIELD(costs.weights.transition)),
          number("costs.weights.velocity_change", 0, C, kNoLimit, N, "-", kRuntime,
                 "weight of the change from the played velocity, full at 4 m/s",
                 CT_FIELD(costs.weights.velocityChange)),
          typed("costs.distance_range_m", ConfigType::Range, "m", kRuntime,
                "[min, max] distance the camera keeps from the sphere's centre",
                CT_FIELD(costs.distanceMinM), 0, C, kD, C),
          number("costs.distance_range_ramp_m", 0, C, kD, C, "m", kRuntime,
                 "how far outside costs.distance_range_m a step's range cost reaches its full "
                 "weight (0: at once)",
                 CT_FIELD(costs.distanceRangeRampM)),
          number("costs.near_target_margin_m", 0, C, kD, C, "m", kRuntime,
                 "a camera closer than target.radius_m plus this to the sphere's centre sees "
                 "none of the target",
                 CT_FIELD(costs.nearTargetMarginM)),
          number("costs.distance_change_lambda_m2", 0, O, kNoLimit, N, "m^2", kRuntime,
                 "saturation of the distance-change cost", CT_FIELD(costs.distanceChangeLambdaM2)),
          number("costs.decay_sigma_ratio", 0, O, kNoLimit, N, "-", kRuntime,
                 "width of the time weight, as a share of the horizon",
                 CT_FIELD(costs.decaySigmaRatio)),
          number("costs.decay_floor", 0, C, 1, C, "-", kRuntime,
                 "the time weight falls from 1 towards this", CT_FIELD(costs.decayFloor)),
      });
}

void addScheduleKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          number("schedule.interval_s", 0, O, kNoLimit, N, "s", kRuntime,
                 "plan at least this often", CT_FIELD(schedule.intervalS)),
          number("schedule.progress", 0, O, 1, C, "-", kRuntime,
                 "... or once this share of the played track has played",
                 CT_FIELD(schedule.progress)),
          number("schedule.deviation_m", 0, O, kNoLimit, N, "m", kRuntime,
                 "... or once the target is this far from its prediction",
                 CT_FIELD(schedule.deviationM)),
          number("schedule.min_interval_s", 0, C, kNoLimit, N, "s", kRuntime,
                 "no two plans closer than this, except after a reset or with the camera inside",
                 CT_FIELD(schedule.minIntervalS)),
          integer("schedule.occluded_rays", 0, kTrackerSphereRays, "rays", kRuntime,
                  "plan soon when this many of the six sight rays start to be blocked (0: never)",
                  CT_FIELD(schedule.occludedRays)),
          number("schedule.teleport_distance_m", 0, C, kD, C, "m", kRuntime,
                 "a jump of the target this far is answered with a cut (0: never)",
                 CT_FIELD(schedule.teleportDistanceM)),
      });
}

void addGoalAndScaleKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          typed("goal.viewpoints", ConfigType::Viewpoints, "-", kRuntime,
                "goal viewpoints around the target, in priority order", CT_FIELD(goal.viewpoints)),
          number("goal.max_occluded", 0, C, 1, C, "-", kCreation,
                 "the share of blocked rays a goal viewpoint may have", CT_FIELD(goal.maxOccluded)),
          typed("adaptive_scale.enabled", ConfigType::Boolean, "-", kCreation,
                "scale the tracks' sides to where rays fail", CT_FIELD(adaptiveScale.enabled)),
          integer("adaptive_scale.resolution", 1, kMaxHistogramResolution, "-", kCreation,
                  "histogram bins per half-axis", CT_FIELD(adaptiveScale.resolution)),
          number("adaptive_scale.min", 0, O, kNoLimit, N, "-", kCreation,
                 "smallest scale of a side", CT_FIELD(adaptiveScale.min)),
          number("adaptive_scale.max", 0, O, kNoLimit, N, "-", kCreation, "largest scale of a side",
                 CT_FIELD(adaptiveScale.max)),
          number("adaptive_scale.inflation", 1, C, kNoLimit, N, "-", kCreation,
                 "growth of a side without fails, per plan", CT_FIELD(adaptiveScale.inflation)),
      });
}

void addGuardAndPredictionKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          number("view_guard.release_s", 0, C, kMaxViewGuardReleaseS, C, "s", kRuntime,
                 "the view guard's way back onto the track (0: no guard)",
                 CT_FIELD(viewGuard.releaseS)),
          number("view_guard.engage_s", 0, C, kMaxViewGuardEngageS, C, "s", kRuntime,
                 "the view guard's way to a clear spot (0: at once)", CT_FIELD(viewGuard.engageS)),
          number("view_guard.max_speed_m_s", 0, O, kMaxViewGuardSpeedMS, C, "m/s", kRuntime,
                 "the view guard offset's largest speed", CT_FIELD(viewGuard.maxSpeedMS)),
          number("view_guard.max_accel_m_s2", 0, O, kMaxViewGuardAccelMS2, C, "m/s^2", kRuntime,
                 "the view guard offset's largest acceleration", CT_FIELD(viewGuard.maxAccelMS2)),
          number("view_guard.min_distance_m", 0, C, kD, C, "m", kRuntime,
                 "the view guard never shows the camera closer to the sphere's centre",
                 CT_FIELD(viewGuard.minDistanceM)),
          choice("prediction.predictor", kPredictorChoices, kRuntime,
                 "how the target's path is predicted", CT_FIELD(prediction.predictor)),
          typed("prediction.instance_motion", ConfigType::Boolean, "-", kCreation,
                "trace moving instances where their velocities carry them",
                CT_FIELD(prediction.instanceMotion)),
          number("prediction.moving_margin_m", 0, C, kMaxMovingMarginM, C, "m", kCreation,
                 "how much larger moving instances are traced on every side",
                 CT_FIELD(prediction.movingMarginM)),
      });
}

void addEvaluationKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          choice("evaluation.mode", kEvaluationChoices, kCreation,
                 "trace every ray, or stop a track that cannot win", CT_FIELD(evaluation.mode)),
          integer("evaluation.pruned_histogram_stride", 1, kMaxHistogramStride, "rays", kCreation,
                  "pruned: the histograms count every k-th target ray of each step",
                  CT_FIELD(evaluation.prunedHistogramStride)),
          number("evaluation.ray_epsilon_m", 0, C, kNoLimit, N, "m", kCreation,
                 "how far short of its end point each ray stops", CT_FIELD(evaluation.rayEpsilonM)),
          typed("evaluation.swept_collision", ConfigType::Boolean, "-", kCreation,
                "one more ray per track and step along the camera's path",
                CT_FIELD(evaluation.sweptCollision)),
          number("evaluation.camera_radius_m", 0, C, kMaxCameraRadiusM, C, "m", kCreation,
                 "the camera is a sphere this large: closer to a surface counts as collided",
                 CT_FIELD(evaluation.cameraRadiusM)),
          choice("evaluation.continuity", kContinuityChoices, kCreation,
                 "how a new track joins the played one", CT_FIELD(evaluation.continuity)),
          number("evaluation.continuity_blend_s", 0, O, kNoLimit, N, "s", kCreation,
                 "the blend's fade time", CT_FIELD(evaluation.continuityBlendS)),
      });
}

void addFramingKeys(std::vector<ConfigKey>& keys) {
  keys.insert(keys.end(),
              {
                  number("framing.screen_x", -1, C, 1, C, "-", kRuntime,
                         "where the target is shown, across (-1 left edge, 1 right)",
                         CT_FIELD(framing.screenX)),
                  number("framing.screen_y", -1, C, 1, C, "-", kRuntime,
                         "where the target is shown, up (-1 bottom edge, 1 top)",
                         CT_FIELD(framing.screenY)),
                  number("framing.vertical_fov_deg", 0, O, 180, O, "deg", kRuntime,
                         "the host camera's vertical field of view",
                         CT_FIELD(framing.verticalFovDeg)),
                  number("framing.aspect", 0, O, 10, C, "-", kRuntime,
                         "the host's width over height", CT_FIELD(framing.aspect)),
                  number("framing.dead_zone_width", 0, C, 2, C, "-", kRuntime,
                         "how far across the target may drift unfollowed",
                         CT_FIELD(framing.deadZoneWidth)),
                  number("framing.dead_zone_height", 0, C, 2, C, "-", kRuntime,
                         "how far up or down the target may drift unfollowed",
                         CT_FIELD(framing.deadZoneHeight)),
              });
}

void addPlaybackAndThreadKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          number("playback.switch_smoothing_s", 0, C, kNoLimit, N, "s", kRuntime,
                 "fade from the played curve into a new track (0: at once)",
                 CT_FIELD(playback.switchSmoothingS)),
          number("playback.look_damping_s", 0, C, kNoLimit, N, "s", kRuntime,
                 "time constant of the look-at smoothing (0: none)",
                 CT_FIELD(playback.lookDampingS)),
          typed("threads.async", ConfigType::Boolean, "-", kCreation,
                "plans as background jobs of the context's pool (false: inside the update)", CT_FIELD(threads.async)),
          choice("threads.plan_priority", kPriorityChoices, kCreation,
                 "priority of the context's plan thread while it runs this tracker's plans", CT_FIELD(threads.planPriority)),
      });
}

void addCutKeys(std::vector<ConfigKey>& keys) {
  keys.insert(
      keys.end(),
      {
          typed("cuts.enabled", ConfigType::Boolean, "-", kRuntime,
                "cut to a viewpoint that sees the target when no plan brings it back",
                CT_FIELD(cuts.enabled)),
          number("cuts.min_interval_s", 0, C, kMaxCutIntervalS, C, "s", kRuntime,
                 "time between two editor cuts, at least", CT_FIELD(cuts.minIntervalS)),
          number("cuts.unseen_s", 0, C, kMaxCutIntervalS, C, "s", kRuntime,
                 "time the target is out of sight before a cut", CT_FIELD(cuts.unseenS)),
          number("cuts.min_angle_deg", 0, C, 180, C, "deg", kRuntime,
                 "turn of the viewing direction at a cut, at least", CT_FIELD(cuts.minAngleDeg)),
      });
}

void addOrbitKeys(std::vector<ConfigKey>& keys) {
  keys.insert(keys.end(),
              {
                  number("orbit.pitch_min_deg", -89, C, 89, C, "deg", kRuntime,
                         "the lowest elevation the player's pitch reaches",
                         CT_FIELD(orbit.pitchMinDeg)),
                  number("orbit.pitch_max_deg", -89, C, 89, C, "deg", kRuntime,
                         "the highest elevation the player's pitch reaches",
                         CT_FIELD(orbit.pitchMaxDeg)),
                  number("orbit.recenter_idle_s", 0, C, kMaxOrbitSeconds, C, "s", kRuntime,
                         "time without look input before the camera recenters",
                         CT_FIELD(orbit.recenterIdleS)),
                  number("orbit.recenter_time_s", 0, C, kMaxOrbitSeconds, C, "s", kRuntime,
                         "how long the recentering takes (0: at once)",
                         CT_FIELD(orbit.recenterTimeS)),
              });
}

#undef CT_FIELD

std::vector<ConfigKey> makeKeys() {
  std::vector<ConfigKey> keys;
  addTrackKeys(keys);
  addTargetKeys(keys);
  addCostKeys(keys);
  addScheduleKeys(keys);
  addGoalAndScaleKeys(keys);
  addGuardAndPredictionKeys(keys);
  addEvaluationKeys(keys);
  addPlaybackAndThreadKeys(keys);
  addFramingKeys(keys);
  addCutKeys(keys);
  addOrbitKeys(keys);
  return keys;
}

}  // namespace

const std::vector<ConfigKey>& configKeys() {
  static const std::vector<ConfigKey> keys = makeKeys();
  return keys;
}

const ConfigKey* findConfigKey(const std::string& path) {
  for (const ConfigKey& key : configKeys())
    if (path == key.path) return &key;
  return nullptr;
}

bool isConfigGroup(const std::string& path) {
  const std::string prefix = path + ".";
  for (const ConfigKey& key : configKeys())
    if (std::string(key.path).compare(0, prefix.size(), prefix) == 0) return true;
  return false;
}

const std::vector<RenamedConfigKey>& renamedConfigKeys() {
  static const std::vector<RenamedConfigKey> renamed = {
      {"horizon_s", "tracks.horizon_s"},
      {"steps", "tracks.steps"},
      {"tracks", "tracks.count"},
      {"tangent_radius", "tracks.tangent_radius"},
      {"seed", "tracks.seed"},
      {"min_extent_m", "tracks.min_extent_m"},
      {"target_radius", "target.radius_m"},
      {"target_offset", "target.offset_m"},
      {"target_samples", "target.samples"},
      {"weights", "costs.weights"},
      {"weights.occlusion", "costs.weights.occlusion"},
      {"weights.collision", "costs.weights.collision"},
      {"weights.distance_range", "costs.weights.distance_range"},
      {"weights.view_angle", "costs.weights.view_angle"},
      {"weights.distance_change", "costs.weights.distance_change"},
      {"weights.transition", "costs.weights.transition"},
      {"distance_range", "costs.distance_range_m"},
      {"distance_change_lambda", "costs.distance_change_lambda_m2"},
      {"decay_sigma_ratio", "costs.decay_sigma_ratio"},
      {"decay_floor", "costs.decay_floor"},
      {"replan_interval_s", "schedule.interval_s"},
      {"replan_progress", "schedule.progress"},
      {"replan_deviation_m", "schedule.deviation_m"},
      {"replan_min_interval_s", "schedule.min_interval_s"},
      {"replan_occluded_rays", "schedule.occluded_rays"},
      {"teleport_distance_m", "schedule.teleport_distance_m"},
      {"viewpoints", "goal.viewpoints"},
      {"goal_max_occluded", "goal.max_occluded"},
      {"view_guard_release_s", "view_guard.release_s"},
      {"view_guard_min_distance_m", "view_guard.min_distance_m"},
      {"predictor", "prediction.predictor"},
      {"predict_instance_motion", "prediction.instance_motion"},
      {"moving_margin_m", "prediction.moving_margin_m"},
      {"evaluation", "evaluation.mode"},
      {"pruned_histogram_stride", "evaluation.pruned_histogram_stride"},
      {"ray_epsilon", "evaluation.ray_epsilon_m"},
      {"swept_collision", "evaluation.swept_collision"},
      {"continuity", "evaluation.continuity"},
      {"continuity_blend_s", "evaluation.continuity_blend_s"},
      {"switch_smoothing_s", "playback.switch_smoothing_s"},
      {"look_damping_s", "playback.look_damping_s"},
      {"async", "threads.async"},
      {"plan_thread_priority", "threads.plan_priority"},
  };
  return renamed;
}

const char* renamedConfigKey(const std::string& oldPath) {
  for (const RenamedConfigKey& r : renamedConfigKeys())
    if (oldPath == r.oldPath) return r.newPath;
  return nullptr;
}

const std::vector<const char*>& crossKeyRules() {
  static const std::vector<const char*> rules = {
      "costs.distance_range_m: min must be below max",
      "adaptive_scale: min must not exceed max",
      "orbit: pitch_min_deg must not exceed pitch_max_deg",
      "evaluation.continuity_blend_s: at most tracks.horizon_s when evaluation.continuity is "
      "\"blend\"",
      "tracks.count * tracks.steps * (target.samples + 1 inside probe + 1 sweep ray with "
      "evaluation.swept_collision) must be at most 4294967295 rays per plan",
  };
  return rules;
}

}  // namespace cinetrack
