/* SPDX-License-Identifier: MIT */
#pragma once
// Reads a baseline's parameters from the overrides given on the command line, each with
// its documented default and accepted range. As strict as cinetrack's own config: an
// unknown key, a wrong type or a value out of range is an error naming the key.

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "samples/common/Result.h"

namespace ctsamples {

class ParameterReader {
 public:
  ParameterReader(std::string system, const nlohmann::ordered_json& overrides);

  // The override of key if given (it must be a number in [min, max]), else defaultValue.
  double number(const std::string& key, double defaultValue, double min, double max);
  bool boolean(const std::string& key, bool defaultValue);
  // The first error met, or an unknown key; ok when every override was read and valid.
  Status finish() const;

 private:
  std::string system_;
  nlohmann::ordered_json overrides_;
  std::set<std::string> read_;
  std::string error_;
};

}  // namespace ctsamples
