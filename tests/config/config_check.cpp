// SPDX-License-Identifier: MIT
// Parses each file given on the command line as a tracker configuration and prints one
// line per file: "ok <path>" or "error <path>: <message>". The schema test
// (config_schema_test.py) compares these verdicts with the JSON Schema's.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "sdk/config/PlannerConfig.h"

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::ifstream in(argv[i], std::ios::binary);
    if (!in) {
      std::printf("error %s: cannot be read\n", argv[i]);
      continue;
    }
    std::stringstream text;
    text << in.rdbuf();
    const auto parsed = cinetrack::parsePlannerConfig(text.str().c_str());
    if (parsed)
      std::printf("ok %s\n", argv[i]);
    else
      std::printf("error %s: %s\n", argv[i], parsed.status().message().c_str());
  }
  return 0;
}
