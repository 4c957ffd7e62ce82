// SPDX-License-Identifier: MIT
// The JSON Schema and the docs' key table, both made from the key table (ConfigKeys.h).
#include <cstdio>
#include <string>

#include "sdk/config/ConfigJson.h"
#include "sdk/config/ConfigKeys.h"

namespace cinetrack {

namespace {

using ordered = nlohmann::ordered_json;

std::string formatLimit(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.15g", v);
  return buffer;
}

// The bounds of a number as schema keywords.
void addBounds(ordered& schema, const ConfigKey& key) {
  if (key.loBound == Bound::Closed) schema["minimum"] = key.lo;
  if (key.loBound == Bound::Open) schema["exclusiveMinimum"] = key.lo;
  if (key.hiBound == Bound::Closed) schema["maximum"] = key.hi;
  if (key.hiBound == Bound::Open) schema["exclusiveMaximum"] = key.hi;
}

ordered numberSchema(const ConfigKey& key, const char* type) {
  ordered schema;
  schema["type"] = type;
  addBounds(schema, key);
  return schema;
}

ordered arraySchema(ordered items, size_t count) {
  ordered schema;
  schema["type"] = "array";
  schema["items"] = std::move(items);
  schema["minItems"] = count;
  schema["maxItems"] = count;
  return schema;
}

ordered viewpointsSchema() {
  ordered distance = {{"type", "number"}, {"exclusiveMinimum", 0}, {"maximum", kMaxCameraDistance}};
  ordered elevation = {{"type", "number"}, {"exclusiveMinimum", -90}, {"exclusiveMaximum", 90}};
  ordered viewpoint;
  viewpoint["type"] = "object";
  viewpoint["properties"] = {
      {"distance", distance}, {"elevation_deg", elevation}, {"azimuth_deg", {{"type", "number"}}}};
  viewpoint["required"] = {"distance", "elevation_deg", "azimuth_deg"};
  viewpoint["additionalProperties"] = false;
  ordered schema;
  schema["type"] = "array";
  schema["items"] = viewpoint;
  schema["minItems"] = 1;
  schema["maxItems"] = kMaxViewpoints;
  return schema;
}

ordered valueSchema(const ConfigKey& key) {
  ordered schema;
  switch (key.type) {
    case ConfigType::Number:
      schema = numberSchema(key, "number");
      break;
    case ConfigType::Integer:
      schema = numberSchema(key, "integer");
      break;
    case ConfigType::Seed:
      schema = {{"type", "integer"}, {"minimum", 0}, {"maximum", UINT64_MAX}};
      break;
    case ConfigType::Boolean:
      schema = {{"type", "boolean"}};
      break;
    case ConfigType::Choice: {
      ordered names = ordered::array();
      for (const char* const* c = key.choices; *c; ++c) names.push_back(*c);
      schema = {{"enum", names}};
      break;
    }
    case ConfigType::Vec3:
      schema = arraySchema(numberSchema(key, "number"), 3);
      break;
    case ConfigType::Range:
      schema = arraySchema(numberSchema(key, "number"), 2);
      break;
    case ConfigType::Viewpoints:
      schema = viewpointsSchema();
      break;
  }
  schema["description"] = std::string(key.summary) + " (unit: " + key.unit + "; " +
                          (key.phase == ConfigPhase::Runtime ? "run time" : "creation only") + ")";
  schema["default"] = configValueToJson(key, PlannerConfig{});
  return schema;
}

ordered objectSchema() {
  ordered schema;
  schema["type"] = "object";
  schema["properties"] = ordered::object();
  schema["additionalProperties"] = false;
  return schema;
}

// What the key table's "accepted" column says about a key's values.
std::string acceptedText(const ConfigKey& key) {
  auto interval = [&key] {
    if (key.loBound != Bound::None && key.hiBound != Bound::None)
      return std::string(key.loBound == Bound::Open ? "(" : "[") + formatLimit(key.lo) + ", " +
             formatLimit(key.hi) + (key.hiBound == Bound::Open ? ")" : "]");
    if (key.loBound != Bound::None)
      return std::string(key.loBound == Bound::Open ? "> " : ">= ") + formatLimit(key.lo);
    return std::string("any number");
  };
  switch (key.type) {
    case ConfigType::Number:
      return interval();
    case ConfigType::Integer:
      return "integer " + formatLimit(key.lo) + ".." + formatLimit(key.hi);
    case ConfigType::Seed:
      return "integer 0..2^64-1";
    case ConfigType::Boolean:
      return "boolean";
    case ConfigType::Choice: {
      std::string names;
      for (const char* const* c = key.choices; *c; ++c)
        names += std::string(names.empty() ? "" : ", ") + "`\"" + *c + "\"`";
      return names;
    }
    case ConfigType::Vec3:
      return "3 numbers, each in " + interval();
    case ConfigType::Range:
      return "[min, max], min >= " + formatLimit(key.lo) + ", max <= " + formatLimit(key.hi) +
             ", min < max";
    case ConfigType::Viewpoints:
      return "1 to " + std::to_string(kMaxViewpoints) +
             " of {distance (0, 1000] m, elevation_deg (-90, 90), azimuth_deg}";
  }
  return "";
}

std::string defaultText(const ConfigKey& key) {
  if (key.type == ConfigType::Viewpoints) return "8 viewpoints (Examples below)";
  const ordered value = configValueToJson(key, PlannerConfig{});
  if (value.is_number_float()) return formatLimit(value.get<double>());
  if (value.is_array()) {
    std::string text;
    for (const ordered& v : value)
      text += (text.empty() ? "" : ", ") + formatLimit(v.get<double>());
    return "[" + text + "]";
  }
  return value.dump();
}

}  // namespace

std::string configSchemaJson() {
  ordered schema;
  schema["$schema"] = "http://json-schema.org/draft-07/schema#";
  schema["title"] = "cinetrack tracker configuration";
  std::string rules;
  for (const char* rule : crossKeyRules()) rules += std::string(rules.empty() ? "" : "; ") + rule;
  schema["description"] =
      "The JSON text given to ct_tracker_create and ct_tracker_set_config; every key is "
      "optional and overrides its default. Generated from sdk/config/ConfigKeys.cpp. Rules "
      "that tie keys together, which the parser checks and this schema cannot: " +
      rules + ".";
  const ordered object = objectSchema();
  schema.update(object);
  for (const ConfigKey& key : configKeys()) {
    ordered* properties = &schema["properties"];
    std::string path = key.path;
    for (size_t dot; (dot = path.find('.')) != std::string::npos; path.erase(0, dot + 1)) {
      ordered& group = (*properties)[path.substr(0, dot)];
      if (group.is_null()) group = objectSchema();
      properties = &group["properties"];
    }
    (*properties)[path] = valueSchema(key);
  }
  return schema.dump(2) + "\n";
}

std::string configKeyTableMarkdown() {
  std::string table =
      "| key | default | unit | accepted | changes | summary |\n"
      "|---|---|---|---|---|---|\n";
  for (const ConfigKey& key : configKeys())
    table += std::string("| `") + key.path + "` | " + defaultText(key) + " | " + key.unit + " | " +
             acceptedText(key) + " | " +
             (key.phase == ConfigPhase::Runtime ? "run time" : "creation") + " | " + key.summary +
             " |\n";
  return table;
}

}  // namespace cinetrack
