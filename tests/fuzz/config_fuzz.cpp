// SPDX-License-Identifier: MIT
// Fuzz target: the tracker's JSON configuration (parsePlannerConfig, what
// ct_tracker_create parses). Any text must come back as a config or as an
// InvalidArgument whose message names the config; a config that was accepted must
// survive its own JSON form unchanged, so the writer and the reader agree on every key.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sdk/config/PlannerConfig.h"

namespace {

[[noreturn]] void broken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "config fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto config = cinetrack::parsePlannerConfig(text.c_str());
  if (!config) {
    const cinetrack::Status status = config.status();
    if (status.code() != cinetrack::StatusCode::InvalidArgument)
      broken("refused with a status other than InvalidArgument", status.message());
    if (status.message().rfind("config", 0) != 0)
      broken("message does not start with 'config'", status.message());
    return 0;
  }
  const std::string written = cinetrack::plannerConfigToJson(config.value());
  const auto reread = cinetrack::parsePlannerConfig(written.c_str());
  if (!reread)
    broken("the writer's JSON is refused by the reader",
           written + "\n" + reread.status().message());
  const std::string rewritten = cinetrack::plannerConfigToJson(reread.value());
  if (rewritten != written) broken("a round trip changed the config", written + "\n" + rewritten);
  return 0;
}
