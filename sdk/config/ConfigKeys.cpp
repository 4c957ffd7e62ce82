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

#define CT_FIELD(member) [](PlannerConfig& c) -> void* { return &c.member; }

ConfigKey number(const char* path, double lo, Bound loBound, double hi, Bound hiBound,
                 const char* unit, ConfigPhase phase, const char* summary,
                 void* (*field)(PlannerConfig&)) {
  return ConfigKey{
      path, ConfigType::Number, lo, loBound, hi, hiBound, nullptr, unit, phase, summary, field};
}
ConfigKey integer(const char* path, double lo, double hi, const char* unit, ConfigPhase phase,
                  const char* summary, void* (*field)(PlannerConfig&)) {
  return ConfigKey{path,    ConfigType::Integer,
                   lo,      Bound::Closed,
                   hi,      Bound::Closed,
                   nullptr, unit,
                   phase,   summary,
                   field};
}
ConfigKey typed(const char* path, ConfigType type, const char* unit, ConfigPhase phase,
                const char* summary, void* (*field)(PlannerConfig&), double lo = kNoLimit,
                Bound loBound = Bound::None, double hi = kNoLimit, Bound hiBound = Bound::None) {
  return ConfigKey{path, type, lo, loBound, hi, hiBound, nullptr, unit, phase, summary, field};
}
ConfigKey choice(const char* path, const char* const* choices, ConfigPhase phase,
                 const char* summary, void* (*field)(PlannerConfig&)) {
  return ConfigKey{path,     ConfigType::Choice,
                   kNoLimit, Bound::None,
                   kNoLimit, Bound::None,
                   choices,  "-",
                   phase,    summary,
                   field};
}

std::vector<ConfigKey> makeKeys() {
  const Bound O = Bound::Open, C = Bound::Closed, N = Bound::None;
  const double kD = kMaxCameraDistance;
  return {
      // Horizon and tracks.
      number("horizon_s", 0, O, kMaxHorizonS, C, "s", kCreation,
             "how far ahead each plan looks (h)", CT_FIELD(horizonS)),
      integer("steps", 1, kMaxSteps, "-", kCreation, "time steps per track over the horizon",
              CT_FIELD(steps)),
      integer("tracks", 1, kMaxTracks, "-", kCreation, "candidate tracks scored per plan",
              CT_FIELD(tracks)),
      number("tangent_radius", 0, O, kD, C, "-", kCreation,
             "radius of the ball the canonical tracks' tangents are drawn from",
             CT_FIELD(tangentRadius)),
      typed("seed", ConfigType::Seed, "-", kCreation, "the track set's seed", CT_FIELD(seed)),
      // The target.
      number("target_radius", 0, O, kD, C, "m", kCreation,
             "radius of the sphere that stands for the target", CT_FIELD(targetRadius)),
      typed("target_offset", ConfigType::Vec3, "m", kCreation,
            "that sphere's centre relative to the target's position", CT_FIELD(targetOffset), -kD,
            C, kD, C),
      integer("target_samples", 1, kMaxTargetSamples, "rays", kCreation,
              "rays from each camera point to the sphere", CT_FIELD(targetSamples)),
      number("ray_epsilon", 0, C, kNoLimit, N, "m", kCreation,
             "how far short of its end point each ray stops", CT_FIELD(rayEpsilon)),
      // When to plan again.
      number("replan_interval_s", 0, O, kNoLimit, N, "s", kRuntime, "plan at least this often",
             CT_FIELD(replanIntervalS)),
      number("replan_progress", 0, O, 1, C, "-", kRuntime,
             "... or once this share of the played track has played", CT_FIELD(replanProgress)),
      number("replan_deviation_m", 0, O, kNoLimit, N, "m", kRuntime,
             "... or once the target is this far from its prediction", CT_FIELD(replanDeviationM)),
      number("replan_min_interval_s", 0, C, kNoLimit, N, "s", kRuntime,
             "no two plans closer than this, except after a reset or with the camera inside",
             CT_FIELD(replanMinIntervalS)),
      integer("replan_occluded_rays", 0, kTrackerSphereRays, "rays", kRuntime,
              "plan soon when this many of the six sight rays start to be blocked (0: never)",
              CT_FIELD(replanOccludedRays)),
      typed("predict_instance_motion", ConfigType::Boolean, "-", kCreation,
            "trace moving instances where their velocities carry them",
            CT_FIELD(predictInstanceMotion)),
      number("moving_margin_m", 0, C, kMaxMovingMarginM, C, "m", kCreation,
             "how much larger moving instances are traced on every side", CT_FIELD(movingMarginM)),
      number("teleport_distance_m", 0, C, kD, C, "m", kRuntime,
             "a jump of the target this far is answered with a cut (0: never)",
             CT_FIELD(teleportDistanceM)),
      number("view_guard_release_s", 0, C, kMaxViewGuardReleaseS, C, "s", kRuntime,
             "the view guard's fade back onto the track (0: no guard)",
             CT_FIELD(viewGuardReleaseS)),
      number("view_guard_min_distance_m", 0, C, kD, C, "m", kRuntime,
             "the view guard never shows the camera closer to the sphere's centre",
             CT_FIELD(viewGuardMinDistanceM)),
      // Costs.
      number("weights.occlusion", 0, C, kNoLimit, N, "-", kRuntime, "weight of blocked sight rays",
             CT_FIELD(weights.occlusion)),
      number("weights.collision", 0, C, kNoLimit, N, "-", kRuntime,
             "weight of a camera inside or through geometry", CT_FIELD(weights.collision)),
      number("weights.distance_range", 0, C, kNoLimit, N, "-", kRuntime,
             "weight of leaving distance_range", CT_FIELD(weights.distanceRange)),
      number("weights.view_angle", 0, C, kNoLimit, N, "-", kRuntime,
             "weight of the view direction's turn per step", CT_FIELD(weights.viewAngle)),
      number("weights.distance_change", 0, C, kNoLimit, N, "-", kRuntime,
             "weight of the distance's change per step", CT_FIELD(weights.distanceChange)),
      number("weights.transition", 0, C, kNoLimit, N, "-", kRuntime,
             "weight of the turn from the played velocity", CT_FIELD(weights.transition)),
      number("distance_change_lambda", 0, O, kNoLimit, N, "m^2", kRuntime,
             "saturation of the distance-change cost", CT_FIELD(distanceChangeLambda)),
      number("decay_sigma_ratio", 0, O, kNoLimit, N, "-", kRuntime,
             "width of the time weight, as a share of the horizon", CT_FIELD(decaySigmaRatio)),
      number("decay_floor", 0, C, 1, C, "-", kRuntime, "the time weight falls from 1 towards this",
             CT_FIELD(decayFloor)),
      typed("distance_range", ConfigType::Range, "m", kRuntime,
            "[min, max] distance the camera keeps from the sphere's centre", CT_FIELD(distanceMin),
            0, C, kD, C),
      number("min_extent_m", 0, O, kNoLimit, N, "m", kCreation,
             "the transform's smallest base length", CT_FIELD(minExtentM)),
      // Goal viewpoints.
      number("goal_max_occluded", 0, C, 1, C, "-", kCreation,
             "the share of blocked rays a goal viewpoint may have", CT_FIELD(goalMaxOccluded)),
      typed("viewpoints", ConfigType::Viewpoints, "-", kRuntime,
            "goal viewpoints around the target, in priority order", CT_FIELD(viewpoints)),
      // Adaptive scale.
      typed("adaptive_scale.enabled", ConfigType::Boolean, "-", kCreation,
            "scale the tracks' sides to where rays fail", CT_FIELD(adaptiveScale.enabled)),
      integer("adaptive_scale.resolution", 1, kMaxHistogramResolution, "-", kCreation,
              "histogram bins per half-axis", CT_FIELD(adaptiveScale.resolution)),
      number("adaptive_scale.min", 0, O, kNoLimit, N, "-", kCreation, "smallest scale of a side",
             CT_FIELD(adaptiveScale.min)),
      number("adaptive_scale.max", 0, O, kNoLimit, N, "-", kCreation, "largest scale of a side",
             CT_FIELD(adaptiveScale.max)),
      number("adaptive_scale.inflation", 1, C, kNoLimit, N, "-", kCreation,
             "growth of a side without fails, per plan", CT_FIELD(adaptiveScale.inflation)),
      // Continuity, prediction, orientation, threads.
      choice("continuity", kContinuityChoices, kCreation, "how a new track joins the played one",
             CT_FIELD(continuity)),
      number("continuity_blend_s", 0, O, kNoLimit, N, "s", kCreation, "the blend's fade time",
             CT_FIELD(continuityBlendS)),
      choice("predictor", kPredictorChoices, kRuntime, "how the target's path is predicted",
             CT_FIELD(predictor)),
      number("look_damping_s", 0, C, kNoLimit, N, "s", kRuntime,
             "time constant of the look-at smoothing (0: none)", CT_FIELD(lookDampingS)),
      number("switch_smoothing_s", 0, C, kNoLimit, N, "s", kRuntime,
             "fade from the played curve into a new track (0: at once)",
             CT_FIELD(switchSmoothingS)),
      typed("swept_collision", ConfigType::Boolean, "-", kCreation,
            "one more ray per track and step along the camera's path", CT_FIELD(sweptCollision)),
      typed("async", ConfigType::Boolean, "-", kCreation,
            "plans on a worker thread (false: inside the update)", CT_FIELD(async)),
      // Evaluation.
      choice("evaluation", kEvaluationChoices, kCreation,
             "trace every ray, or stop a track that cannot win", CT_FIELD(evaluation)),
      integer("pruned_histogram_stride", 1, kMaxHistogramStride, "steps", kCreation,
              "pruned: the histograms count every k-th step", CT_FIELD(prunedHistogramStride)),
      choice("plan_thread_priority", kPriorityChoices, kCreation,
             "priority of the plan worker thread", CT_FIELD(planThreadPriority)),
  };
}

#undef CT_FIELD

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

const std::vector<const char*>& crossKeyRules() {
  static const std::vector<const char*> rules = {
      "distance_range: min must be below max",
      "adaptive_scale: min must not exceed max",
      "continuity_blend_s: at most horizon_s when continuity is \"blend\"",
      "tracks * steps * (target_samples + 1 inside probe + 1 sweep ray with swept_collision) "
      "must be at most 4294967295 rays per plan",
  };
  return rules;
}

}  // namespace cinetrack
