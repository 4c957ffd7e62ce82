// SPDX-License-Identifier: MIT
#pragma once
// The configuration's one description: every key of the tracker's JSON configuration with
// its type, the values it accepts, its unit, whether it may change while a tracker runs,
// and a one-line summary. The parser and its validation, the dump, the JSON Schema
// (docs/cinetrack-config.schema.json) and the key table of docs/CONFIG.md are all made
// from this table; a unit test fails when a committed file disagrees with it.

#include <string>
#include <vector>

#include "sdk/config/PlannerConfig.h"

namespace cinetrack {

// Creation: fixed when the tracker is created (the track set, the evaluator's buffers and
// the threads are sized by it). Runtime: ct_tracker_set_config may change it; it applies
// from the next plan (and, for the tracker's own per-frame stages, from the next update).
enum class ConfigPhase { Creation, Runtime };

enum class ConfigType {
  Number,   // a finite number within [lo, hi] (bounds as given)
  Integer,  // an integer within [lo, hi]; an integral float (100.0) is accepted
  Seed,     // an unsigned 64-bit integer
  Boolean,
  Choice,      // one of choices
  Vec3,        // three numbers, each within [lo, hi]
  Range,       // [min, max]: min >= lo, max <= hi, min below max
  Viewpoints,  // 1 to kMaxViewpoints objects {distance, elevation_deg, azimuth_deg}
};

enum class Bound { Open, Closed, None };

struct ConfigKey {
  const char* path;  // the JSON path, a dot between nested objects ("costs.weights.occlusion")
  ConfigType type;
  double lo;
  Bound loBound;
  double hi;
  Bound hiBound;
  const char* const* choices;  // Choice: the accepted names in the enum's order, null-ended
  const char* unit;            // "s", "m", "m^2", "rays", ... or "-"
  ConfigPhase phase;
  const char* summary;  // one line, for the key table
  // The field the key sets: a double (Number), int (Integer), uint64_t (Seed), bool,
  // an int-sized enum (Choice), a Vec3, the distance range's min (the parser and the dump
  // read the range as costs.distanceMinM and costs.distanceMaxM), or the viewpoint vector.
  void* (*field)(PlannerConfig&);
};

constexpr size_t kMaxViewpoints = 64;

// Every key, in the order the dump and the docs list them.
const std::vector<ConfigKey>& configKeys();
// The key at path, or null.
const ConfigKey* findConfigKey(const std::string& path);
// Whether path names an object that holds keys ("costs", "costs.weights").
bool isConfigGroup(const std::string& path);

// A key of an older layout of the configuration and the key that replaced it. The parser
// refuses the old key with a message naming the new one; CHANGELOG.md lists the same map.
struct RenamedConfigKey {
  const char* oldPath;
  const char* newPath;
};
const std::vector<RenamedConfigKey>& renamedConfigKeys();
// The key that replaced oldPath, or null.
const char* renamedConfigKey(const std::string& oldPath);

// The first creation-only key whose value differs between the two configurations, or null.
const char* changedCreationKey(const PlannerConfig& from, const PlannerConfig& to);

// The rules that tie keys together, which no per-key range can say; the parser checks
// them after every key, the schema's description lists them.
const std::vector<const char*>& crossKeyRules();

// The JSON Schema (draft-07) of the configuration text, as committed in
// docs/cinetrack-config.schema.json.
std::string configSchemaJson();
// The key table of docs/CONFIG.md, as committed between its key-table markers.
std::string configKeyTableMarkdown();

}  // namespace cinetrack
