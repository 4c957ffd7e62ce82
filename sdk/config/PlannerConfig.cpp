// SPDX-License-Identifier: MIT
#include "sdk/config/PlannerConfig.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sdk/config/ConfigJson.h"
#include "sdk/config/ConfigKeys.h"
#include "sdk/ray/CameraClearance.h"

namespace cinetrack {

namespace {

using nlohmann::json;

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

Status readNumberArray(const json& v, const std::string& path, size_t count, double* out) {
  if (!v.is_array() || v.size() != count)
    return keyError(path, "expected an array of " + std::to_string(count) + " numbers, got " +
                              (v.is_array() ? "an array of " + std::to_string(v.size())
                                            : typeName(v)));
  for (size_t i = 0; i < count; ++i)
    if (Status s = readNumber(v[i], path + "[" + std::to_string(i) + "]", out[i]); !s) return s;
  return Status::ok();
}

Status readViewpoint(const json& v, const std::string& path, Viewpoint& out) {
  if (!v.is_object()) return wrongType(path, "an object", v);
  bool seen[3] = {false, false, false};
  for (const auto& [key, value] : v.items()) {
    const std::string p = path + "." + key;
    Status s;
    if (key == "distance") {
      seen[0] = true;
      s = readRanged(value, p, out.distance, 0.0, Bound::Open, kMaxCameraDistance, Bound::Closed);
    } else if (key == "elevation_deg") {
      // Never straight up or down: a look-at with zero roll is undefined there.
      seen[1] = true;
      s = readRanged(value, p, out.elevationDeg, -90.0, Bound::Open, 90.0, Bound::Open);
    } else if (key == "azimuth_deg") {
      seen[2] = true;
      s = readNumber(value, p, out.azimuthDeg);
    } else {
      s = keyError(p, "unknown key");
    }
    if (!s) return s;
  }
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

Status readChoice(const json& v, const std::string& path, const char* const* choices, int& out) {
  std::string names;
  for (const char* const* c = choices; *c; ++c)
    names += (names.empty() ? "\"" : ", \"") + std::string(*c) + "\"";
  if (!v.is_string()) return wrongType(path, ("one of " + names).c_str(), v);
  const std::string s = v.get<std::string>();
  for (int i = 0; choices[i]; ++i)
    if (s == choices[i]) {
      out = i;
      return Status::ok();
    }
  return keyError(path, "must be one of " + names + ", got \"" + abbreviated(s) + "\"");
}

Status readVec3(const json& v, const std::string& path, const ConfigKey& key, Vec3& out) {
  Vec3 value;
  if (Status s = readNumberArray(v, path, 3, value.data()); !s) return s;
  for (int i = 0; i < 3; ++i)
    if (Status s = checkRange(path + "[" + std::to_string(i) + "]", value[i], key.lo,
                              key.loBound, key.hi, key.hiBound);
        !s)
      return s;
  out = value;
  return Status::ok();
}

Status readRange(const json& v, const std::string& path, const ConfigKey& key, double& min,
                 double& max) {
  double range[2] = {0, 0};
  if (Status s = readNumberArray(v, path, 2, range); !s) return s;
  if (range[0] < key.lo)
    return keyError(path + "[0]", "must be >= " + formatNumber(key.lo) + ", got " +
                                      formatNumber(range[0]));
  if (Status s = checkRange(path + "[1]", range[1], 0.0, Bound::None, key.hi, key.hiBound); !s)
    return s;
  if (!(range[0] < range[1]))
    return keyError(path, "min (" + formatNumber(range[0]) + ") must be below max (" +
                              formatNumber(range[1]) + ")");
  min = range[0];
  max = range[1];
  return Status::ok();
}

Status readKey(const ConfigKey& key, const json& v, const std::string& path, PlannerConfig& c) {
  void* field = key.field(c);
  switch (key.type) {
    case ConfigType::Number:
      return readRanged(v, path, *static_cast<double*>(field), key.lo, key.loBound, key.hi,
                        key.hiBound);
    case ConfigType::Integer:
      return readInt(v, path, static_cast<int64_t>(key.lo), static_cast<int64_t>(key.hi),
                     *static_cast<int*>(field));
    case ConfigType::Seed:
      return readSeed(v, path, *static_cast<uint64_t*>(field));
    case ConfigType::Boolean:
      return readBool(v, path, *static_cast<bool*>(field));
    case ConfigType::Choice: {
      int index = 0;
      if (Status s = readChoice(v, path, key.choices, index); !s) return s;
      std::memcpy(field, &index, sizeof index);
      return Status::ok();
    }
    case ConfigType::Vec3:
      return readVec3(v, path, key, *static_cast<Vec3*>(field));
    case ConfigType::Range:
      return readRange(v, path, key, c.costs.distanceMinM, c.costs.distanceMaxM);
    case ConfigType::Viewpoints:
      return readViewpoints(v, path, *static_cast<std::vector<Viewpoint>*>(field));
  }
  return keyError(path, "unknown key");
}

Status applyObject(const json& object, const std::string& path, PlannerConfig& c);

// A key of an older layout: the error names the key that replaced it. For a renamed
// group given as an object, the first of its members names its own new key.
Status renamedKeyError(const json& value, const std::string& path, const char* newPath) {
  if (value.is_object() && !value.empty()) {
    const std::string memberPath = path + "." + value.begin().key();
    if (const char* memberNewPath = renamedConfigKey(memberPath))
      return keyError(memberPath, std::string("renamed to ") + memberNewPath);
    return keyError(memberPath, "unknown key");
  }
  return keyError(path, std::string("renamed to ") + newPath);
}

// One member of a JSON object: a key of the table, a group that holds some, or a key
// of an older layout. Keys not in the table are errors: a misspelt key silently ignored
// is a tuning session lost.
Status applyMember(const json& value, const std::string& path, PlannerConfig& c) {
  if (const ConfigKey* k = findConfigKey(path)) return readKey(*k, value, path, c);
  const bool group = isConfigGroup(path);
  if (group && value.is_object()) return applyObject(value, path, c);
  if (const char* newPath = renamedConfigKey(path)) return renamedKeyError(value, path, newPath);
  if (group) return wrongType(path, "an object", value);
  return keyError(path, "unknown key");
}

Status applyObject(const json& object, const std::string& path, PlannerConfig& c) {
  if (!object.is_object()) return wrongType(path.empty() ? "config" : path, "an object", object);
  for (const auto& [key, value] : object.items())
    if (Status s = applyMember(value, path.empty() ? key : path + "." + key, c); !s) return s;
  return Status::ok();
}

// The rules that tie keys together (crossKeyRules()), checked once every key is read.
Status checkCrossKeyRules(const PlannerConfig& c) {
  if (c.adaptiveScale.min > c.adaptiveScale.max)
    return keyError("adaptive_scale", "min (" + formatNumber(c.adaptiveScale.min) +
                                          ") must not exceed max (" +
                                          formatNumber(c.adaptiveScale.max) + ")");
  if (c.orbit.pitchMinDeg > c.orbit.pitchMaxDeg)
    return keyError("orbit", "pitch_min_deg (" + formatNumber(c.orbit.pitchMinDeg) +
                                 ") must not exceed pitch_max_deg (" +
                                 formatNumber(c.orbit.pitchMaxDeg) + ")");
  const EvaluationConfig& e = c.evaluation;
  if (e.continuity == Continuity::Blend && e.continuityBlendS > c.tracks.horizonS)
    return keyError("evaluation.continuity_blend_s",
                    "must be at most tracks.horizon_s (" + formatNumber(c.tracks.horizonS) +
                        "), got " + formatNumber(e.continuityBlendS));
  // Histogram bins and ray counters are 32-bit on every backend; the ray counter also
  // counts the sweep rays and the inside probes, one of each per track and step.
  const uint64_t raysPerStep = static_cast<uint64_t>(c.target.samples) +
                               (e.sweptCollision ? 1 : 0) + 1 +
                               (e.cameraRadiusM > 0 ? kClearanceRays : 0);
  const uint64_t rays = static_cast<uint64_t>(c.tracks.count) *
                        static_cast<uint64_t>(c.tracks.steps) * raysPerStep;
  if (rays > std::numeric_limits<uint32_t>::max())
    return invalidArgument(
        std::string("config: tracks.count * tracks.steps * target.samples rays") +
        (e.sweptCollision ? ", plus tracks.count * tracks.steps sweep rays "
                            "(evaluation.swept_collision),"
                          : "") +
        " plus tracks.count * tracks.steps inside probes (and clearance rays, "
        "evaluation.camera_radius_m) must be at most 4294967295 per plan, "
        "got " +
        std::to_string(rays));
  return Status::ok();
}

Status applyConfig(const json& root, PlannerConfig& c) {
  if (Status s = applyObject(root, "", c); !s) return s;
  return checkCrossKeyRules(c);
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
  return parsePlannerConfigOnto(text, PlannerConfig{});
}

Result<PlannerConfig> parsePlannerConfigOnto(const char* text, const PlannerConfig& base) {
  PlannerConfig config = base;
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

nlohmann::ordered_json configValueToJson(const ConfigKey& key, const PlannerConfig& config) {
  using ordered = nlohmann::ordered_json;
  PlannerConfig& c = const_cast<PlannerConfig&>(config);  // read only: field() serves both
  const void* field = key.field(c);
  switch (key.type) {
    case ConfigType::Number:
      return *static_cast<const double*>(field);
    case ConfigType::Integer:
      return *static_cast<const int*>(field);
    case ConfigType::Seed:
      return *static_cast<const uint64_t*>(field);
    case ConfigType::Boolean:
      return *static_cast<const bool*>(field);
    case ConfigType::Choice: {
      int index = 0;
      std::memcpy(&index, field, sizeof index);
      return key.choices[index];
    }
    case ConfigType::Vec3: {
      const Vec3& v = *static_cast<const Vec3*>(field);
      return ordered::array({v.x(), v.y(), v.z()});
    }
    case ConfigType::Range:
      return ordered::array({config.costs.distanceMinM, config.costs.distanceMaxM});
    case ConfigType::Viewpoints: {
      ordered viewpoints = ordered::array();
      for (const Viewpoint& v : *static_cast<const std::vector<Viewpoint>*>(field)) {
        ordered vp;
        vp["distance"] = v.distance;
        vp["elevation_deg"] = v.elevationDeg;
        vp["azimuth_deg"] = v.azimuthDeg;
        viewpoints.push_back(vp);
      }
      return viewpoints;
    }
  }
  return nullptr;
}

const char* changedCreationKey(const PlannerConfig& from, const PlannerConfig& to) {
  for (const ConfigKey& key : configKeys())
    if (key.phase == ConfigPhase::Creation &&
        configValueToJson(key, from) != configValueToJson(key, to))
      return key.path;
  return nullptr;
}

std::string plannerConfigToJson(const PlannerConfig& c) {
  // In the table's order, so a dump reads like the documentation.
  nlohmann::ordered_json j;
  for (const ConfigKey& key : configKeys()) {
    nlohmann::ordered_json* object = &j;
    std::string path = key.path;
    for (size_t dot; (dot = path.find('.')) != std::string::npos; path.erase(0, dot + 1))
      object = &(*object)[path.substr(0, dot)];
    (*object)[path] = configValueToJson(key, c);
  }
  return j.dump(2);
}

}  // namespace cinetrack
