#include "sdk/config/PlannerConfig.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/evaluator/EvaluationRequest.h"

namespace cinetrack {

namespace {

using nlohmann::json;

// Limits that keep one plan's ray count bounded. The sample count and histogram
// resolution are the evaluators' own limits (8-bit visibility counts, fixed GPU arrays).
constexpr int64_t kMaxSteps = 1000;
constexpr int64_t kMaxTracks = 100000;
constexpr size_t kMaxViewpoints = 64;
constexpr int64_t kMaxHistogramStride = 1024;

std::string formatNumber(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

Status keyError(const std::string& path, const std::string& problem) {
  return invalidArgument("config: " + abbreviated(path) + ": " + problem);
}

std::string typeName(const json& v) {
  if (v.is_number_float()) return "a floating-point number";
  if (v.is_number()) return "an integer";
  if (v.is_string()) return "a string";
  if (v.is_boolean()) return "a boolean";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return "null";
}

Status wrongType(const std::string& path, const char* expected, const json& v) {
  return keyError(path, std::string("expected ") + expected + ", got " + typeName(v));
}

// A finite number (JSON cannot spell NaN or infinity, but a host building the text
// programmatically might try, and an overflowing literal is refused by the parser).
Status readNumber(const json& v, const std::string& path, double& out) {
  if (!v.is_number()) return wrongType(path, "a number", v);
  const double d = v.get<double>();
  if (!std::isfinite(d)) return keyError(path, "must be finite");
  out = d;
  return Status::ok();
}

enum class Bound { Open, Closed, None };

// Checks lo (<|<=) value (<|<=) hi and names the interval in the message.
Status checkRange(const std::string& path, double value, double lo, Bound loBound, double hi,
                  Bound hiBound) {
  const bool loOk = loBound == Bound::None || (loBound == Bound::Open ? value > lo : value >= lo);
  const bool hiOk = hiBound == Bound::None || (hiBound == Bound::Open ? value < hi : value <= hi);
  if (loOk && hiOk) return Status::ok();
  std::string range;
  if (loBound != Bound::None && hiBound != Bound::None)
    range = std::string("in ") + (loBound == Bound::Open ? "(" : "[") + formatNumber(lo) + ", " +
            formatNumber(hi) + (hiBound == Bound::Open ? ")" : "]");
  else if (loBound != Bound::None)
    range = std::string(loBound == Bound::Open ? "> " : ">= ") + formatNumber(lo);
  else
    range = std::string(hiBound == Bound::Open ? "< " : "<= ") + formatNumber(hi);
  return keyError(path, "must be " + range + ", got " + formatNumber(value));
}

Status readRanged(const json& v, const std::string& path, double& out, double lo, Bound loBound,
                  double hi = 0, Bound hiBound = Bound::None) {
  double d = 0;
  if (Status s = readNumber(v, path, d); !s) return s;
  if (Status s = checkRange(path, d, lo, loBound, hi, hiBound); !s) return s;
  out = d;
  return Status::ok();
}

// An integer in [lo, hi]. A float with an integral value (100.0) is accepted: some
// JSON writers emit every number that way.
Status readInteger(const json& v, const std::string& path, int64_t lo, int64_t hi,
                   int64_t& out) {
  if (!v.is_number()) return wrongType(path, "an integer", v);
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (v.is_number_unsigned()) {
    const uint64_t u = v.get<uint64_t>();
    if (u > static_cast<uint64_t>(hi))
      return keyError(path, "must be an integer in " + range + ", got " + std::to_string(u));
    out = static_cast<int64_t>(u);
  } else if (v.is_number_integer()) {
    out = v.get<int64_t>();
  } else {
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::floor(d) != d)
      return keyError(path, "expected an integer, got " + formatNumber(d));
    if (d < static_cast<double>(lo) || d > static_cast<double>(hi))
      return keyError(path, "must be an integer in " + range + ", got " + formatNumber(d));
    out = static_cast<int64_t>(d);
  }
  if (out < lo || out > hi)
    return keyError(path, "must be an integer in " + range + ", got " + std::to_string(out));
  return Status::ok();
}

Status readInt(const json& v, const std::string& path, int64_t lo, int64_t hi, int& out) {
  int64_t wide = 0;
  if (Status s = readInteger(v, path, lo, hi, wide); !s) return s;
  out = static_cast<int>(wide);
  return Status::ok();
}

Status readSeed(const json& v, const std::string& path, uint64_t& out) {
  if (v.is_number_unsigned()) {
    out = v.get<uint64_t>();
    return Status::ok();
  }
  if (v.is_number_integer()) {  // nlohmann types only negative integers as signed
    return keyError(path, "must be an integer in [0, 18446744073709551615], got " +
                              std::to_string(v.get<int64_t>()));
  }
  if (v.is_number_float()) {
    // Exactly representable integers only: a seed that silently rounds would give
    // different tracks than the one written.
    const double d = v.get<double>();
    if (std::isfinite(d) && std::floor(d) == d && d >= 0 && d <= 9007199254740992.0) {
      out = static_cast<uint64_t>(d);
      return Status::ok();
    }
    return keyError(path, "expected an integer in [0, 2^64 - 1], got " + formatNumber(d));
  }
  return wrongType(path, "an integer", v);
}

Status readBool(const json& v, const std::string& path, bool& out) {
  if (!v.is_boolean()) return wrongType(path, "a boolean", v);
  out = v.get<bool>();
  return Status::ok();
}

template <typename Enum>
Status readEnum(const json& v, const std::string& path,
                const std::vector<std::pair<const char*, Enum>>& names, Enum& out) {
  std::string choices;
  for (const auto& [name, value] : names) choices += (choices.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  if (!v.is_string()) return wrongType(path, ("one of " + choices).c_str(), v);
  const std::string s = v.get<std::string>();
  for (const auto& [name, value] : names)
    if (s == name) {
      out = value;
      return Status::ok();
    }
  return keyError(path, "must be one of " + choices + ", got \"" + abbreviated(s) + "\"");
}

Status readNumberArray(const json& v, const std::string& path, size_t count, double* out) {
  if (!v.is_array() || v.size() != count)
    return keyError(path, "expected an array of " + std::to_string(count) + " numbers, got " +
                              (v.is_array() ? "an array of " + std::to_string(v.size())
                                            : typeName(v)));
  for (size_t i = 0; i < count; ++i)
    if (Status s = readNumber(v[i], path + "[" + std::to_string(i) + "]", out[i]); !s) return s;
  return Status::ok();
}

const std::vector<std::pair<const char*, Continuity>> kContinuityNames = {
    {"penalty", Continuity::Penalty}, {"c1", Continuity::C1}, {"blend", Continuity::Blend}};
const std::vector<std::pair<const char*, PredictorKind>> kPredictorNames = {
    {"bullet", PredictorKind::Bullet},
    {"host", PredictorKind::Host},
    {"constant_velocity", PredictorKind::ConstantVelocity}};
const std::vector<std::pair<const char*, EvaluationMode>> kEvaluationNames = {
    {"exhaustive", EvaluationMode::Exhaustive}, {"pruned", EvaluationMode::Pruned}};
const std::vector<std::pair<const char*, PlanThreadPriority>> kPriorityNames = {
    {"normal", PlanThreadPriority::Normal}, {"low", PlanThreadPriority::Low}};

template <typename Enum>
const char* enumName(const std::vector<std::pair<const char*, Enum>>& names, Enum value) {
  for (const auto& [name, v] : names)
    if (v == value) return name;
  return "";
}

// One JSON object's keys, each with the code that applies it. Keys not in the table
// are errors: a misspelt key silently ignored is a tuning session lost.
using KeyHandler = std::function<Status(const json& value, const std::string& path)>;
using KeyTable = std::vector<std::pair<const char*, KeyHandler>>;

Status applyObject(const json& object, const std::string& path, const KeyTable& table) {
  if (!object.is_object()) return wrongType(path.empty() ? "config" : path, "an object", object);
  for (const auto& [key, value] : object.items()) {
    const std::string keyPath = path.empty() ? key : path + "." + key;
    const KeyHandler* handler = nullptr;
    for (const auto& [name, h] : table)
      if (key == name) handler = &h;
    if (handler == nullptr) return keyError(keyPath, "unknown key");
    if (Status s = (*handler)(value, keyPath); !s) return s;
  }
  return Status::ok();
}

Status readWeights(const json& v, const std::string& path, CostWeights& w) {
  auto weight = [](double& field) {
    return [&field](const json& value, const std::string& p) {
      return readRanged(value, p, field, 0.0, Bound::Closed);
    };
  };
  const KeyTable table = {{"occlusion", weight(w.occlusion)},
                          {"collision", weight(w.collision)},
                          {"distance_range", weight(w.distanceRange)},
                          {"view_angle", weight(w.viewAngle)},
                          {"distance_change", weight(w.distanceChange)},
                          {"transition", weight(w.transition)}};
  return applyObject(v, path, table);
}

Status readAdaptiveScale(const json& v, const std::string& path, AdaptiveScaleConfig& a) {
  const KeyTable table = {
      {"enabled", [&](const json& x, const std::string& p) { return readBool(x, p, a.enabled); }},
      {"resolution",
       [&](const json& x, const std::string& p) {
         return readInt(x, p, 1, kMaxHistogramResolution, a.resolution);
       }},
      {"min", [&](const json& x, const std::string& p) {
         return readRanged(x, p, a.min, 0.0, Bound::Open);
       }},
      {"max", [&](const json& x, const std::string& p) {
         return readRanged(x, p, a.max, 0.0, Bound::Open);
       }},
      // Below 1 the "passive inflation" would shrink a space that has no fails.
      {"inflation", [&](const json& x, const std::string& p) {
         return readRanged(x, p, a.inflation, 1.0, Bound::Closed);
       }}};
  if (Status s = applyObject(v, path, table); !s) return s;
  if (a.min > a.max)
    return keyError(path, "min (" + formatNumber(a.min) + ") must not exceed max (" +
                              formatNumber(a.max) + ")");
  return Status::ok();
}

Status readViewpoint(const json& v, const std::string& path, Viewpoint& out) {
  bool seen[3] = {false, false, false};
  const KeyTable table = {
      {"distance",
       [&](const json& x, const std::string& p) {
         seen[0] = true;
         return readRanged(x, p, out.distance, 0.0, Bound::Open, kMaxCameraDistance, Bound::Closed);
       }},
      // Never straight up or down: a look-at with zero roll is undefined there.
      {"elevation_deg",
       [&](const json& x, const std::string& p) {
         seen[1] = true;
         return readRanged(x, p, out.elevationDeg, -90.0, Bound::Open, 90.0, Bound::Open);
       }},
      {"azimuth_deg", [&](const json& x, const std::string& p) {
         seen[2] = true;
         return readNumber(x, p, out.azimuthDeg);
       }}};
  if (Status s = applyObject(v, path, table); !s) return s;
  // A viewpoint is a whole: with no default to merge onto, a missing field is a mistake.
  const char* names[3] = {"distance", "elevation_deg", "azimuth_deg"};
  for (int i = 0; i < 3; ++i)
    if (!seen[i]) return keyError(path + "." + names[i], "missing");
  return Status::ok();
}

Status readViewpoints(const json& v, const std::string& path, std::vector<Viewpoint>& out) {
  if (!v.is_array()) return wrongType(path, "an array of viewpoints", v);
  if (v.empty() || v.size() > kMaxViewpoints)
    return keyError(path, "must hold 1 to " + std::to_string(kMaxViewpoints) +
                              " viewpoints, got " + std::to_string(v.size()));
  std::vector<Viewpoint> viewpoints(v.size());
  for (size_t i = 0; i < v.size(); ++i)
    if (Status s = readViewpoint(v[i], path + "[" + std::to_string(i) + "]", viewpoints[i]); !s)
      return s;
  out = std::move(viewpoints);
  return Status::ok();
}

Status applyConfig(const json& root, PlannerConfig& c) {
  auto positive = [](double& field) {
    return [&field](const json& v, const std::string& p) {
      return readRanged(v, p, field, 0.0, Bound::Open);
    };
  };
  auto nonNegative = [](double& field) {
    return [&field](const json& v, const std::string& p) {
      return readRanged(v, p, field, 0.0, Bound::Closed);
    };
  };
  auto unitInterval = [](double& field) {
    return [&field](const json& v, const std::string& p) {
      return readRanged(v, p, field, 0.0, Bound::Closed, 1.0, Bound::Closed);
    };
  };
  // A length that places the camera relative to the target: see kMaxCameraDistance.
  auto length = [](double& field, Bound lo) {
    return [&field, lo](const json& v, const std::string& p) {
      return readRanged(v, p, field, 0.0, lo, kMaxCameraDistance, Bound::Closed);
    };
  };
  const KeyTable table = {
      {"horizon_s",
       [&](const json& v, const std::string& p) {
         return readRanged(v, p, c.horizonS, 0.0, Bound::Open, kMaxHorizonS, Bound::Closed);
       }},
      {"steps", [&](const json& v, const std::string& p) { return readInt(v, p, 1, kMaxSteps, c.steps); }},
      {"tracks", [&](const json& v, const std::string& p) { return readInt(v, p, 1, kMaxTracks, c.tracks); }},
      {"tangent_radius", length(c.tangentRadius, Bound::Open)},
      {"seed", [&](const json& v, const std::string& p) { return readSeed(v, p, c.seed); }},
      {"target_radius", length(c.targetRadius, Bound::Open)},
      {"target_offset",
       [&](const json& v, const std::string& p) {
         Vec3 offset;
         if (Status s = readNumberArray(v, p, 3, offset.data()); !s) return s;
         for (int i = 0; i < 3; ++i)
           if (Status s = checkRange(p + "[" + std::to_string(i) + "]", offset[i],
                                     -kMaxCameraDistance, Bound::Closed, kMaxCameraDistance,
                                     Bound::Closed);
               !s)
             return s;
         c.targetOffset = offset;
         return Status::ok();
       }},
      {"target_samples",
       [&](const json& v, const std::string& p) {
         return readInt(v, p, 1, kMaxTargetSamples, c.targetSamples);
       }},
      {"ray_epsilon", nonNegative(c.rayEpsilon)},
      {"replan_interval_s", positive(c.replanIntervalS)},
      {"replan_progress",
       [&](const json& v, const std::string& p) {
         return readRanged(v, p, c.replanProgress, 0.0, Bound::Open, 1.0, Bound::Closed);
       }},
      {"replan_deviation_m", positive(c.replanDeviationM)},
      {"replan_min_interval_s", nonNegative(c.replanMinIntervalS)},
      {"replan_occluded_rays",
       [&](const json& v, const std::string& p) {
         return readInt(v, p, 0, kTrackerSphereRays, c.replanOccludedRays);
       }},
      {"predict_instance_motion",
       [&](const json& v, const std::string& p) { return readBool(v, p, c.predictInstanceMotion); }},
      {"moving_margin_m",
       [&](const json& v, const std::string& p) {
         return readRanged(v, p, c.movingMarginM, 0.0, Bound::Closed, kMaxMovingMarginM,
                           Bound::Closed);
       }},
      {"teleport_distance_m", length(c.teleportDistanceM, Bound::Closed)},
      {"view_guard_release_s",
       [&](const json& v, const std::string& p) {
         return readRanged(v, p, c.viewGuardReleaseS, 0.0, Bound::Closed, kMaxViewGuardReleaseS,
                           Bound::Closed);
       }},
      {"view_guard_min_distance_m", length(c.viewGuardMinDistanceM, Bound::Closed)},
      {"weights", [&](const json& v, const std::string& p) { return readWeights(v, p, c.weights); }},
      {"distance_change_lambda", positive(c.distanceChangeLambda)},
      {"decay_sigma_ratio", positive(c.decaySigmaRatio)},
      {"decay_floor", unitInterval(c.decayFloor)},
      {"distance_range",
       [&](const json& v, const std::string& p) {
         double range[2] = {0, 0};
         if (Status s = readNumberArray(v, p, 2, range); !s) return s;
         if (range[0] < 0) return keyError(p + "[0]", "must be >= 0, got " + formatNumber(range[0]));
         if (Status s = checkRange(p + "[1]", range[1], 0.0, Bound::None, kMaxCameraDistance,
                                   Bound::Closed);
             !s)
           return s;
         if (!(range[0] < range[1]))
           return keyError(p, "min (" + formatNumber(range[0]) + ") must be below max (" +
                                  formatNumber(range[1]) + ")");
         c.distanceMin = range[0];
         c.distanceMax = range[1];
         return Status::ok();
       }},
      {"min_extent_m", positive(c.minExtentM)},
      {"goal_max_occluded", unitInterval(c.goalMaxOccluded)},
      {"viewpoints",
       [&](const json& v, const std::string& p) { return readViewpoints(v, p, c.viewpoints); }},
      {"adaptive_scale",
       [&](const json& v, const std::string& p) { return readAdaptiveScale(v, p, c.adaptiveScale); }},
      {"continuity",
       [&](const json& v, const std::string& p) { return readEnum(v, p, kContinuityNames, c.continuity); }},
      {"continuity_blend_s", positive(c.continuityBlendS)},
      {"predictor",
       [&](const json& v, const std::string& p) { return readEnum(v, p, kPredictorNames, c.predictor); }},
      {"look_damping_s", nonNegative(c.lookDampingS)},
      {"switch_smoothing_s", nonNegative(c.switchSmoothingS)},
      {"swept_collision",
       [&](const json& v, const std::string& p) { return readBool(v, p, c.sweptCollision); }},
      {"async", [&](const json& v, const std::string& p) { return readBool(v, p, c.async); }},
      {"evaluation",
       [&](const json& v, const std::string& p) { return readEnum(v, p, kEvaluationNames, c.evaluation); }},
      {"pruned_histogram_stride",
       [&](const json& v, const std::string& p) {
         return readInt(v, p, 1, kMaxHistogramStride, c.prunedHistogramStride);
       }},
      {"plan_thread_priority",
       [&](const json& v, const std::string& p) {
         return readEnum(v, p, kPriorityNames, c.planThreadPriority);
       }},
  };
  if (Status s = applyObject(root, "", table); !s) return s;

  if (c.continuity == Continuity::Blend && c.continuityBlendS > c.horizonS)
    return keyError("continuity_blend_s", "must be at most horizon_s (" + formatNumber(c.horizonS) +
                                              "), got " + formatNumber(c.continuityBlendS));
  // Histogram bins and ray counters are 32-bit on every backend; the ray counter also
  // counts the sweep rays and the inside probes, one of each per track and step.
  const uint64_t raysPerStep =
      static_cast<uint64_t>(c.targetSamples) + (c.sweptCollision ? 1 : 0) + 1;
  const uint64_t rays =
      static_cast<uint64_t>(c.tracks) * static_cast<uint64_t>(c.steps) * raysPerStep;
  if (rays > std::numeric_limits<uint32_t>::max())
    return invalidArgument(
        std::string("config: tracks * steps * target_samples rays") +
        (c.sweptCollision ? ", plus tracks * steps sweep rays (swept_collision)," : "") +
        " plus tracks * steps inside probes must be at most 4294967295 per plan, got " +
        std::to_string(rays));
  return Status::ok();
}

// nlohmann's messages start with "[json.exception.parse_error.101] "; the position that
// follows is what a user needs, and of the input they quote between single quotes ("last
// read: '...'", "number overflow parsing '...'") only the start.
std::string withoutExceptionTag(const char* what) {
  std::string message(what);
  if (!message.empty() && message[0] == '[') {
    const size_t end = message.find("] ");
    if (end != std::string::npos) message.erase(0, end + 2);
  }
  const size_t open = message.find('\'');
  const size_t close = message.rfind('\'');
  if (open != std::string::npos && close > open)
    message = message.substr(0, open + 1) + abbreviated(message.substr(open + 1, close - open - 1)) +
              message.substr(close);
  return abbreviated(message, 4 * kQuotedValueLimit);
}

}  // namespace

Result<PlannerConfig> parsePlannerConfig(const char* text) {
  PlannerConfig config;
  if (text == nullptr || *text == '\0') return config;
  try {
    json root;
    try {
      root = json::parse(text);
    } catch (const json::exception& e) {
      return invalidArgument(std::string("config: malformed JSON: ") + withoutExceptionTag(e.what()));
    }
    if (!root.is_object())
      return invalidArgument("config: the top level must be a JSON object, got " + typeName(root));
    if (Status s = applyConfig(root, config); !s) return s;
    return config;
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::OutOfMemory, "config: out of memory");
  } catch (const std::exception& e) {
    return Status(StatusCode::Internal, std::string("config: ") + e.what());
  }
}

std::string plannerConfigToJson(const PlannerConfig& c) {
  // Ordered as in docs/CONFIG.md, so a dump reads like the documentation.
  using ordered = nlohmann::ordered_json;
  ordered j;
  j["horizon_s"] = c.horizonS;
  j["steps"] = c.steps;
  j["tracks"] = c.tracks;
  j["tangent_radius"] = c.tangentRadius;
  j["seed"] = c.seed;
  j["target_radius"] = c.targetRadius;
  j["target_offset"] = {c.targetOffset.x(), c.targetOffset.y(), c.targetOffset.z()};
  j["target_samples"] = c.targetSamples;
  j["ray_epsilon"] = c.rayEpsilon;
  j["replan_interval_s"] = c.replanIntervalS;
  j["replan_progress"] = c.replanProgress;
  j["replan_deviation_m"] = c.replanDeviationM;
  j["replan_min_interval_s"] = c.replanMinIntervalS;
  j["replan_occluded_rays"] = c.replanOccludedRays;
  j["predict_instance_motion"] = c.predictInstanceMotion;
  j["moving_margin_m"] = c.movingMarginM;
  j["teleport_distance_m"] = c.teleportDistanceM;
  j["view_guard_release_s"] = c.viewGuardReleaseS;
  j["view_guard_min_distance_m"] = c.viewGuardMinDistanceM;
  ordered weights;
  weights["occlusion"] = c.weights.occlusion;
  weights["collision"] = c.weights.collision;
  weights["distance_range"] = c.weights.distanceRange;
  weights["view_angle"] = c.weights.viewAngle;
  weights["distance_change"] = c.weights.distanceChange;
  weights["transition"] = c.weights.transition;
  j["weights"] = weights;
  j["distance_change_lambda"] = c.distanceChangeLambda;
  j["decay_sigma_ratio"] = c.decaySigmaRatio;
  j["decay_floor"] = c.decayFloor;
  j["distance_range"] = {c.distanceMin, c.distanceMax};
  j["min_extent_m"] = c.minExtentM;
  j["goal_max_occluded"] = c.goalMaxOccluded;
  ordered viewpoints = ordered::array();
  for (const Viewpoint& v : c.viewpoints) {
    ordered vp;
    vp["distance"] = v.distance;
    vp["elevation_deg"] = v.elevationDeg;
    vp["azimuth_deg"] = v.azimuthDeg;
    viewpoints.push_back(vp);
  }
  j["viewpoints"] = viewpoints;
  ordered adaptive;
  adaptive["enabled"] = c.adaptiveScale.enabled;
  adaptive["resolution"] = c.adaptiveScale.resolution;
  adaptive["min"] = c.adaptiveScale.min;
  adaptive["max"] = c.adaptiveScale.max;
  adaptive["inflation"] = c.adaptiveScale.inflation;
  j["adaptive_scale"] = adaptive;
  j["continuity"] = enumName(kContinuityNames, c.continuity);
  j["continuity_blend_s"] = c.continuityBlendS;
  j["predictor"] = enumName(kPredictorNames, c.predictor);
  j["look_damping_s"] = c.lookDampingS;
  j["switch_smoothing_s"] = c.switchSmoothingS;
  j["swept_collision"] = c.sweptCollision;
  j["async"] = c.async;
  j["evaluation"] = enumName(kEvaluationNames, c.evaluation);
  j["pruned_histogram_stride"] = c.prunedHistogramStride;
  j["plan_thread_priority"] = enumName(kPriorityNames, c.planThreadPriority);
  return j.dump(2);
}

}  // namespace cinetrack
