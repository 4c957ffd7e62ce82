// SPDX-License-Identifier: MIT
#pragma once
// The JSON form of one configuration key's value, for the dump and the docs generated
// from the key table (ConfigKeys.h). Internal to sdk/config.

#include <nlohmann/json.hpp>

#include "sdk/config/ConfigKeys.h"

namespace cinetrack {

nlohmann::ordered_json configValueToJson(const ConfigKey& key, const PlannerConfig& config);

}  // namespace cinetrack
