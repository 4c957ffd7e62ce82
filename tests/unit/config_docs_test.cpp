// SPDX-License-Identifier: MIT
// The key table (sdk/config/ConfigKeys.h) drives the parser, the dump, the JSON Schema
// and docs/CONFIG.md's key table: the committed schema and key table must be what the
// table makes, every key must round-trip through the dump, and a run-time and a
// creation key must be told apart. CINETRACK_WRITE_CONFIG_DOCS=1 rewrites both files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "sdk/config/ConfigKeys.h"

namespace cinetrack {
namespace {

const std::string kSchemaPath =
    std::string(CINETRACK_SOURCE_DIR) + "/docs/cinetrack-config.schema.json";
const std::string kConfigMdPath = std::string(CINETRACK_SOURCE_DIR) + "/docs/CONFIG.md";
const char* const kTableBegin = "<!-- key-table:begin";
const char* const kTableEnd = "<!-- key-table:end -->";

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

bool rewriting() {
  return std::getenv("CINETRACK_WRITE_CONFIG_DOCS") != nullptr;
}

TEST(ConfigDocs, TheSchemaFileIsTheKeyTablesSchema) {
  const std::string made = configSchemaJson();
  if (rewriting()) writeFile(kSchemaPath, made);
  EXPECT_EQ(readFile(kSchemaPath), made)
      << kSchemaPath << " differs from the key table; CINETRACK_WRITE_CONFIG_DOCS=1 rewrites it";
}

TEST(ConfigDocs, ConfigMdHoldsTheKeyTable) {
  std::string doc = readFile(kConfigMdPath);
  const size_t begin = doc.find(kTableBegin);
  ASSERT_NE(begin, std::string::npos) << "no key-table markers in " << kConfigMdPath;
  const size_t tableStart = doc.find('\n', begin) + 1;
  const size_t end = doc.find(kTableEnd, tableStart);
  ASSERT_NE(end, std::string::npos);
  const std::string made = configKeyTableMarkdown();
  if (rewriting()) {
    doc.replace(tableStart, end - tableStart, made);
    writeFile(kConfigMdPath, doc);
    return;
  }
  EXPECT_EQ(doc.substr(tableStart, end - tableStart), made)
      << "docs/CONFIG.md's key table differs from sdk/config/ConfigKeys.cpp; "
         "CINETRACK_WRITE_CONFIG_DOCS=1 rewrites it";
}

TEST(ConfigKeys, EveryKeyIsInTheDumpAndEveryDumpedKeyIsInTheTable) {
  const std::string dump = plannerConfigToJson(PlannerConfig{});
  for (const ConfigKey& key : configKeys()) {
    std::string leaf = key.path;
    leaf = leaf.substr(leaf.rfind('.') + 1);
    EXPECT_NE(dump.find("\"" + leaf + "\""), std::string::npos) << key.path;
  }
  auto parsed = parsePlannerConfig(dump.c_str());
  ASSERT_TRUE(parsed) << parsed.status().message();
  EXPECT_EQ(plannerConfigToJson(parsed.value()), dump);
}

TEST(ConfigKeys, GroupsAndKeysAreFound) {
  ASSERT_NE(findConfigKey("costs.weights.occlusion"), nullptr);
  EXPECT_EQ(findConfigKey("costs.weights"), nullptr);
  EXPECT_TRUE(isConfigGroup("costs.weights"));
  EXPECT_TRUE(isConfigGroup("costs"));
  EXPECT_FALSE(isConfigGroup("weights"));
  EXPECT_TRUE(isConfigGroup("adaptive_scale"));
  EXPECT_FALSE(isConfigGroup("costs.weights.occlusion"));
  EXPECT_EQ(findConfigKey("schedule.interval_s")->phase, ConfigPhase::Runtime);
  EXPECT_EQ(findConfigKey("tracks.count")->phase, ConfigPhase::Creation);
}

TEST(ConfigKeys, ACreationKeyThatChangedIsNamed) {
  PlannerConfig before;
  PlannerConfig after = before;
  after.schedule.intervalS = 1.0;
  EXPECT_EQ(changedCreationKey(before, after), nullptr);
  after.costs.weights.occlusion = 0.1;
  EXPECT_EQ(changedCreationKey(before, after), nullptr);
  after.tracks.count = 10;
  ASSERT_NE(changedCreationKey(before, after), nullptr);
  EXPECT_STREQ(changedCreationKey(before, after), "tracks.count");
  after = before;
  after.adaptiveScale.min = 0.5;
  EXPECT_STREQ(changedCreationKey(before, after), "adaptive_scale.min");
}

TEST(ConfigKeys, OverridesApplyOntoTheConfigurationGiven) {
  PlannerConfig base;
  base.tracks.count = 77;
  auto parsed = parsePlannerConfigOnto(R"({"schedule": {"interval_s": 0.5}})", base);
  ASSERT_TRUE(parsed) << parsed.status().message();
  EXPECT_EQ(parsed.value().tracks.count, 77);
  EXPECT_EQ(parsed.value().schedule.intervalS, 0.5);
}

}  // namespace
}  // namespace cinetrack
