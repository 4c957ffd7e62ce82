// SPDX-License-Identifier: MIT
#include "samples/evaluation/ParameterReader.h"

#include <cmath>
#include <sstream>

namespace ctsamples {

ParameterReader::ParameterReader(std::string system, const nlohmann::ordered_json& overrides)
    : system_(std::move(system)), overrides_(overrides) {
  if (!overrides_.is_null() && !overrides_.is_object())
    error_ = system_ + ": parameters must be a JSON object";
}

double ParameterReader::number(const std::string& key, double defaultValue, double min,
                               double max) {
  read_.insert(key);
  if (!overrides_.is_object() || !overrides_.contains(key)) return defaultValue;
  const nlohmann::ordered_json& value = overrides_.at(key);
  if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < min ||
      value.get<double>() > max) {
    std::ostringstream message;
    message << system_ << ": " << key << ": must be a number in [" << min << ", " << max
            << "], got " << value.dump();
    if (error_.empty()) error_ = message.str();
    return defaultValue;
  }
  return value.get<double>();
}

bool ParameterReader::boolean(const std::string& key, bool defaultValue) {
  read_.insert(key);
  if (!overrides_.is_object() || !overrides_.contains(key)) return defaultValue;
  const nlohmann::ordered_json& value = overrides_.at(key);
  if (!value.is_boolean()) {
    if (error_.empty())
      error_ = system_ + ": " + key + ": must be true or false, got " + value.dump();
    return defaultValue;
  }
  return value.get<bool>();
}

Status ParameterReader::finish() const {
  if (!error_.empty()) return Status::failure(error_);
  if (overrides_.is_object())
    for (const auto& item : overrides_.items())
      if (!read_.count(item.key()))
        return Status::failure(system_ + ": " + item.key() + ": unknown parameter");
  return {};
}

}  // namespace ctsamples
