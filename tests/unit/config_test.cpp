// SPDX-License-Identifier: MIT
// parsePlannerConfig and plannerConfigToJson (docs/CONFIG.md): defaults, overrides, the
// errors a tuning user meets (each naming its key), and the round trip.

#include <gtest/gtest.h>

#include <string>

#include "sdk/config/PlannerConfig.h"

namespace cinetrack {
namespace {

// Every field, so a round trip that drops or bends one shows which.
void expectSameConfig(const PlannerConfig& a, const PlannerConfig& b) {
  EXPECT_EQ(a.horizonS, b.horizonS);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.tracks, b.tracks);
  EXPECT_EQ(a.tangentRadius, b.tangentRadius);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.targetRadius, b.targetRadius);
  EXPECT_EQ(a.targetOffset, b.targetOffset);
  EXPECT_EQ(a.targetSamples, b.targetSamples);
  EXPECT_EQ(a.rayEpsilon, b.rayEpsilon);
  EXPECT_EQ(a.replanIntervalS, b.replanIntervalS);
  EXPECT_EQ(a.replanProgress, b.replanProgress);
  EXPECT_EQ(a.replanDeviationM, b.replanDeviationM);
  EXPECT_EQ(a.replanMinIntervalS, b.replanMinIntervalS);
  EXPECT_EQ(a.replanOccludedRays, b.replanOccludedRays);
  EXPECT_EQ(a.predictInstanceMotion, b.predictInstanceMotion);
  EXPECT_EQ(a.movingMarginM, b.movingMarginM);
  EXPECT_EQ(a.teleportDistanceM, b.teleportDistanceM);
  EXPECT_EQ(a.viewGuardReleaseS, b.viewGuardReleaseS);
  EXPECT_EQ(a.viewGuardMinDistanceM, b.viewGuardMinDistanceM);
  EXPECT_EQ(a.weights.occlusion, b.weights.occlusion);
  EXPECT_EQ(a.weights.collision, b.weights.collision);
  EXPECT_EQ(a.weights.distanceRange, b.weights.distanceRange);
  EXPECT_EQ(a.weights.viewAngle, b.weights.viewAngle);
  EXPECT_EQ(a.weights.distanceChange, b.weights.distanceChange);
  EXPECT_EQ(a.weights.transition, b.weights.transition);
  EXPECT_EQ(a.distanceChangeLambda, b.distanceChangeLambda);
  EXPECT_EQ(a.decaySigmaRatio, b.decaySigmaRatio);
  EXPECT_EQ(a.decayFloor, b.decayFloor);
  EXPECT_EQ(a.distanceMin, b.distanceMin);
  EXPECT_EQ(a.distanceMax, b.distanceMax);
  EXPECT_EQ(a.minExtentM, b.minExtentM);
  EXPECT_EQ(a.goalMaxOccluded, b.goalMaxOccluded);
  ASSERT_EQ(a.viewpoints.size(), b.viewpoints.size());
  for (size_t i = 0; i < a.viewpoints.size(); ++i) {
    EXPECT_EQ(a.viewpoints[i].distance, b.viewpoints[i].distance) << i;
    EXPECT_EQ(a.viewpoints[i].elevationDeg, b.viewpoints[i].elevationDeg) << i;
    EXPECT_EQ(a.viewpoints[i].azimuthDeg, b.viewpoints[i].azimuthDeg) << i;
  }
  EXPECT_EQ(a.adaptiveScale.enabled, b.adaptiveScale.enabled);
  EXPECT_EQ(a.adaptiveScale.resolution, b.adaptiveScale.resolution);
  EXPECT_EQ(a.adaptiveScale.min, b.adaptiveScale.min);
  EXPECT_EQ(a.adaptiveScale.max, b.adaptiveScale.max);
  EXPECT_EQ(a.adaptiveScale.inflation, b.adaptiveScale.inflation);
  EXPECT_EQ(a.continuity, b.continuity);
  EXPECT_EQ(a.continuityBlendS, b.continuityBlendS);
  EXPECT_EQ(a.predictor, b.predictor);
  EXPECT_EQ(a.lookDampingS, b.lookDampingS);
  EXPECT_EQ(a.switchSmoothingS, b.switchSmoothingS);
  EXPECT_EQ(a.sweptCollision, b.sweptCollision);
  EXPECT_EQ(a.async, b.async);
}

// The error's message, or a failure when the text parsed.
std::string errorOf(const char* json) {
  const Result<PlannerConfig> r = parsePlannerConfig(json);
  EXPECT_FALSE(r.isOk()) << "accepted: " << json;
  if (r.isOk()) return "";
  EXPECT_EQ(r.status().code(), StatusCode::InvalidArgument) << json;
  return r.status().message();
}

#define EXPECT_ERROR_NAMES(json, fragment)                               \
  do {                                                                   \
    const std::string message = errorOf(json);                           \
    EXPECT_NE(message.find(fragment), std::string::npos)                 \
        << "message \"" << message << "\" does not name " << (fragment); \
  } while (0)

TEST(PlannerConfig, NullEmptyAndEmptyObjectGiveTheDefaults) {
  const PlannerConfig defaults;
  for (const char* text : {static_cast<const char*>(nullptr), "", "{}", "  { }  "}) {
    const Result<PlannerConfig> r = parsePlannerConfig(text);
    ASSERT_TRUE(r.isOk()) << r.status().message();
    expectSameConfig(r.value(), defaults);
  }
  // The documented defaults (docs/CONFIG.md).
  EXPECT_EQ(defaults.horizonS, 5.0);
  EXPECT_EQ(defaults.steps, 100);
  EXPECT_EQ(defaults.tracks, 2400);
  EXPECT_EQ(defaults.targetSamples, 20);
  EXPECT_EQ(defaults.viewpoints.size(), 8u);
}

TEST(PlannerConfig, OverridesApplyOnTopOfDefaults) {
  const Result<PlannerConfig> r = parsePlannerConfig(R"({
      "horizon_s": 4, "steps": 50, "tracks": 1000, "tangent_radius": 3.5, "seed": 18446744073709551615,
      "target_radius": 0.3, "target_offset": [0, 1.5, -0.25], "target_samples": 32,
      "ray_epsilon": 0, "replan_interval_s": 0.5, "replan_progress": 1,
      "replan_deviation_m": 0.75, "replan_min_interval_s": 0, "replan_occluded_rays": 6,
      "predict_instance_motion": false, "moving_margin_m": 0,
      "view_guard_release_s": 0.25, "view_guard_min_distance_m": 2.5,
      "weights": {"occlusion": 1.5, "transition": 0},
      "distance_change_lambda": 1e-4, "decay_sigma_ratio": 0.5, "decay_floor": 0,
      "distance_range": [0.4, 1], "min_extent_m": 2, "goal_max_occluded": 0.25,
      "viewpoints": [{"distance": 3, "elevation_deg": -10, "azimuth_deg": 180}],
      "adaptive_scale": {"enabled": false, "resolution": 16},
      "continuity": "c1", "predictor": "constant_velocity", "look_damping_s": 0.2,
      "switch_smoothing_s": 0.25, "async": false})");
  ASSERT_TRUE(r.isOk()) << r.status().message();
  const PlannerConfig& c = r.value();
  EXPECT_EQ(c.horizonS, 4.0);
  EXPECT_EQ(c.steps, 50);
  EXPECT_EQ(c.tracks, 1000);
  EXPECT_EQ(c.tangentRadius, 3.5);
  EXPECT_EQ(c.seed, 18446744073709551615ull);
  EXPECT_FALSE(c.predictInstanceMotion);
  EXPECT_TRUE(PlannerConfig{}.predictInstanceMotion);
  EXPECT_EQ(c.movingMarginM, 0.0);
  EXPECT_EQ(PlannerConfig{}.movingMarginM, 0.5);
  EXPECT_EQ(c.viewGuardReleaseS, 0.25);
  EXPECT_EQ(c.viewGuardMinDistanceM, 2.5);
  EXPECT_EQ(c.targetOffset, Vec3(0, 1.5, -0.25));
  EXPECT_EQ(c.targetSamples, 32);
  EXPECT_EQ(c.rayEpsilon, 0.0);
  EXPECT_EQ(c.replanProgress, 1.0);
  EXPECT_EQ(c.replanOccludedRays, 6);
  EXPECT_EQ(c.weights.occlusion, 1.5);
  EXPECT_EQ(c.weights.transition, 0.0);
  EXPECT_EQ(c.weights.collision, 1.0);  // untouched keys keep their defaults
  EXPECT_EQ(c.distanceChangeLambda, 1e-4);
  EXPECT_EQ(c.decayFloor, 0.0);
  EXPECT_EQ(c.distanceMin, 0.4);
  EXPECT_EQ(c.distanceMax, 1.0);
  ASSERT_EQ(c.viewpoints.size(), 1u);
  EXPECT_EQ(c.viewpoints[0].distance, 3.0);
  EXPECT_EQ(c.viewpoints[0].elevationDeg, -10.0);
  EXPECT_EQ(c.viewpoints[0].azimuthDeg, 180.0);
  EXPECT_FALSE(c.adaptiveScale.enabled);
  EXPECT_EQ(c.adaptiveScale.resolution, 16);
  EXPECT_EQ(c.adaptiveScale.inflation, 1.1);
  EXPECT_EQ(c.continuity, Continuity::C1);
  EXPECT_EQ(c.predictor, PredictorKind::ConstantVelocity);
  EXPECT_EQ(c.lookDampingS, 0.2);
  EXPECT_EQ(c.switchSmoothingS, 0.25);
  EXPECT_FALSE(c.async);
  EXPECT_TRUE(parsePlannerConfig(R"({"predictor": "host"})").value().predictor ==
              PredictorKind::Host);
  EXPECT_TRUE(parsePlannerConfig(R"({"continuity": "penalty"})").value().continuity ==
              Continuity::Penalty);
}

TEST(PlannerConfig, IntegralFloatsAreIntegers) {
  const Result<PlannerConfig> r = parsePlannerConfig(R"({"steps": 100.0, "seed": 7.0})");
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r.value().steps, 100);
  EXPECT_EQ(r.value().seed, 7u);
  EXPECT_ERROR_NAMES(R"({"steps": 100.5})", "steps");
  EXPECT_ERROR_NAMES(R"({"seed": 1e30})", "seed");
  // A count of the tracker's six sphere rays.
  EXPECT_ERROR_NAMES(R"({"replan_occluded_rays": 7})",
                     "replan_occluded_rays: must be an integer in [0, 6]");
  EXPECT_ERROR_NAMES(R"({"replan_occluded_rays": -1})", "replan_occluded_rays");
  EXPECT_ERROR_NAMES(R"({"predict_instance_motion": 1})", "predict_instance_motion");
  EXPECT_ERROR_NAMES(R"({"moving_margin_m": -0.1})", "moving_margin_m: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"moving_margin_m": 11})", "moving_margin_m: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"moving_margin_m": "0.5"})", "moving_margin_m");
  EXPECT_ERROR_NAMES(R"({"view_guard_release_s": -0.1})",
                     "view_guard_release_s: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"view_guard_release_s": 10.5})",
                     "view_guard_release_s: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"view_guard_min_distance_m": -1})", "view_guard_min_distance_m");
}

TEST(PlannerConfig, UnknownKeysAreNamedWithTheirPath) {
  EXPECT_ERROR_NAMES(R"({"horizon": 5})", "horizon");
  EXPECT_ERROR_NAMES(R"({"horizon": 5})", "unknown key");
  EXPECT_ERROR_NAMES(R"({"weights": {"occluson": 0.4}})", "weights.occluson");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"resolutoin": 8}})", "adaptive_scale.resolutoin");
  EXPECT_ERROR_NAMES(
      R"({"viewpoints": [{"distance": 4, "elevation_deg": 20, "azimuth_deg": 0},
                         {"distance": 4, "elevation_deg": 20, "azimuth": 0}]})",
      "viewpoints[1].azimuth");
}

TEST(PlannerConfig, WrongTypesAreNamed) {
  EXPECT_ERROR_NAMES(R"({"steps": "100"})", "steps: expected an integer, got a string");
  EXPECT_ERROR_NAMES(R"({"horizon_s": true})", "horizon_s");
  EXPECT_ERROR_NAMES(R"({"horizon_s": null})", "horizon_s");
  EXPECT_ERROR_NAMES(R"({"async": 1})", "async: expected a boolean");
  EXPECT_ERROR_NAMES(R"({"weights": [0.4]})", "weights: expected an object");
  EXPECT_ERROR_NAMES(R"({"weights": {"collision": "high"}})", "weights.collision");
  EXPECT_ERROR_NAMES(R"({"target_offset": [0, "1", 0]})", "target_offset[1]");
  EXPECT_ERROR_NAMES(R"({"target_offset": [0, 1]})", "target_offset");
  EXPECT_ERROR_NAMES(R"({"distance_range": 2})", "distance_range");
  EXPECT_ERROR_NAMES(R"({"viewpoints": {"distance": 4}})", "viewpoints");
  EXPECT_ERROR_NAMES(R"({"viewpoints": [3]})", "viewpoints[0]");
  EXPECT_ERROR_NAMES(R"({"continuity": 1})", "continuity");
  EXPECT_ERROR_NAMES(R"({"predictor": "physics"})", "predictor");
  EXPECT_ERROR_NAMES(R"({"seed": "1"})", "seed");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"enabled": "yes"}})", "adaptive_scale.enabled");
}

TEST(PlannerConfig, OutOfRangeValuesAreNamed) {
  EXPECT_ERROR_NAMES(R"({"steps": 0})", "steps");
  EXPECT_ERROR_NAMES(R"({"steps": 1001})", "steps");
  EXPECT_ERROR_NAMES(R"({"steps": -3})", "steps");
  EXPECT_ERROR_NAMES(R"({"steps": 99999999999999999999})", "steps");
  EXPECT_ERROR_NAMES(R"({"tracks": 0})", "tracks");
  EXPECT_ERROR_NAMES(R"({"tracks": 100001})", "tracks");
  EXPECT_ERROR_NAMES(R"({"target_samples": 0})", "target_samples");
  EXPECT_ERROR_NAMES(R"({"target_samples": 256})", "target_samples");
  EXPECT_ERROR_NAMES(R"({"horizon_s": 0})", "horizon_s");
  EXPECT_ERROR_NAMES(R"({"horizon_s": -1})", "horizon_s");
  EXPECT_ERROR_NAMES(R"({"seed": -1})", "seed");
  EXPECT_ERROR_NAMES(R"({"weights": {"view_angle": -0.1}})", "weights.view_angle");
  EXPECT_ERROR_NAMES(R"({"distance_range": [3, 3]})", "distance_range");
  EXPECT_ERROR_NAMES(R"({"distance_range": [8, 2]})", "distance_range");
  EXPECT_ERROR_NAMES(R"({"distance_range": [-1, 2]})", "distance_range[0]");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"min": 0.5, "max": 0.4}})", "adaptive_scale");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"max": 0.05}})", "adaptive_scale");  // min 0.3
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"resolution": 0}})", "adaptive_scale.resolution");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"resolution": 65}})", "adaptive_scale.resolution");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"min": 0}})", "adaptive_scale.min");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"inflation": 0.9}})", "adaptive_scale.inflation");
  EXPECT_ERROR_NAMES(R"({"viewpoints": []})", "viewpoints");
  EXPECT_ERROR_NAMES(R"({"viewpoints": [{"distance": 4, "elevation_deg": 90, "azimuth_deg": 0}]})",
                     "viewpoints[0].elevation_deg");
  EXPECT_ERROR_NAMES(R"({"viewpoints": [{"distance": 4, "elevation_deg": -90, "azimuth_deg": 0}]})",
                     "viewpoints[0].elevation_deg");
  EXPECT_ERROR_NAMES(R"({"viewpoints": [{"distance": 0, "elevation_deg": 10, "azimuth_deg": 0}]})",
                     "viewpoints[0].distance");
  EXPECT_ERROR_NAMES(R"({"viewpoints": [{"distance": 4, "elevation_deg": 10}]})",
                     "viewpoints[0].azimuth_deg: missing");
  EXPECT_ERROR_NAMES(R"({"decay_floor": 1.5})", "decay_floor");
  EXPECT_ERROR_NAMES(R"({"replan_progress": 0})", "replan_progress");
  EXPECT_ERROR_NAMES(R"({"goal_max_occluded": -0.1})", "goal_max_occluded");
  EXPECT_ERROR_NAMES(R"({"distance_change_lambda": 0})", "distance_change_lambda");
  EXPECT_ERROR_NAMES(R"({"look_damping_s": -1})", "look_damping_s");
  EXPECT_ERROR_NAMES(R"({"switch_smoothing_s": -0.1})", "switch_smoothing_s");
  EXPECT_ERROR_NAMES(R"({"continuity_blend_s": 0})", "continuity_blend_s");
  EXPECT_ERROR_NAMES(R"({"continuity_blend_s": 5.5})", "continuity_blend_s");  // > horizon_s
  EXPECT_ERROR_NAMES(R"({"horizon_s": 0.3})", "continuity_blend_s");  // below its default 0.4
  EXPECT_ERROR_NAMES(R"({"ray_epsilon": -1e-4})", "ray_epsilon");
  EXPECT_ERROR_NAMES(R"({"min_extent_m": 0})", "min_extent_m");
  EXPECT_ERROR_NAMES(R"({"tangent_radius": 0})", "tangent_radius");
  EXPECT_ERROR_NAMES(R"({"target_radius": 0})", "target_radius");
  // 100000 * 1000 * 255 rays would overflow the 32-bit counters.
  EXPECT_ERROR_NAMES(R"({"tracks": 100000, "steps": 1000, "target_samples": 255})",
                     "tracks * steps * target_samples");
  // 100000 * 1000 * 20 = 2e9 still fits.
  EXPECT_TRUE(parsePlannerConfig(R"({"tracks": 100000, "steps": 1000})").isOk());
}

// Every length that places the camera relative to the target is bounded, so that no
// accepted config puts a ray out of float's reach.
TEST(PlannerConfig, LengthsThatPlaceTheCameraAreBounded) {
  EXPECT_ERROR_NAMES(R"({"target_offset": [0, 1e300, 0]})", "target_offset[1]");
  EXPECT_ERROR_NAMES(R"({"target_offset": [-1000.5, 0, 0]})", "target_offset[0]");
  EXPECT_ERROR_NAMES(
      R"({"viewpoints": [{"distance": 1e19, "elevation_deg": 10, "azimuth_deg": 0}]})",
      "viewpoints[0].distance");
  EXPECT_ERROR_NAMES(R"({"distance_range": [2, 1000.5]})", "distance_range[1]");
  EXPECT_ERROR_NAMES(R"({"target_radius": 1001})", "target_radius");
  EXPECT_ERROR_NAMES(R"({"tangent_radius": 1001})", "tangent_radius");
  EXPECT_ERROR_NAMES(R"({"teleport_distance_m": 1001})", "teleport_distance_m");
  EXPECT_ERROR_NAMES(R"({"view_guard_min_distance_m": 1001})", "view_guard_min_distance_m");
  EXPECT_ERROR_NAMES(R"({"horizon_s": 60.5})", "horizon_s");
  // The bounds themselves are accepted.
  const Result<PlannerConfig> edge = parsePlannerConfig(
      R"({"target_offset": [1000, -1000, 0], "distance_range": [0, 1000],
          "viewpoints": [{"distance": 1000, "elevation_deg": 10, "azimuth_deg": 0}],
          "target_radius": 1000, "tangent_radius": 1000, "teleport_distance_m": 1000,
          "view_guard_min_distance_m": 1000, "horizon_s": 60})");
  ASSERT_TRUE(edge.isOk()) << edge.status().message();
  EXPECT_EQ(edge.value().targetOffset.x(), 1000.0);
  EXPECT_EQ(edge.value().horizonS, 60.0);
}

// A message quotes at most kQuotedValueLimit bytes of an offending value, whatever its size.
TEST(PlannerConfig, MessagesQuoteOnlyTheStartOfAHugeValue) {
  const std::string huge(1 << 20, 'x');
  const std::string digits(1 << 20, '9');
  for (const std::string& text :
       {R"({")" + huge + R"(": 1})", R"({"predictor": ")" + huge + R"("})",
        R"({"async": )" + huge + "}", R"({"steps": 1)" + digits + "}", huge}) {
    const std::string message = errorOf(text.c_str());
    EXPECT_LT(message.size(), 4 * kQuotedValueLimit + 40) << message.substr(0, 200);
  }
  EXPECT_EQ(abbreviated("short"), "short");
  EXPECT_EQ(abbreviated("abcdef", 3), "abc... (6 bytes)");
}

TEST(PlannerConfig, SixtyFiveViewpointsAreTooMany) {
  std::string text = R"({"viewpoints": [)";
  for (int i = 0; i < 65; ++i)
    text += std::string(i ? "," : "") + R"({"distance": 4, "elevation_deg": 10, "azimuth_deg": 0})";
  text += "]}";
  EXPECT_ERROR_NAMES(text.c_str(), "viewpoints");
  text.replace(text.find(R"({"distance")"),
               std::string(R"({"distance": 4, "elevation_deg": 10, "azimuth_deg": 0},)").size(),
               "");
  EXPECT_TRUE(parsePlannerConfig(text.c_str()).isOk());  // 64 is the maximum
}

TEST(PlannerConfig, NonFiniteNumbersAreRefused) {
  EXPECT_ERROR_NAMES(R"({"horizon_s": 1e400})", "1e400");  // overflowing literal
  EXPECT_FALSE(parsePlannerConfig(R"({"horizon_s": NaN})").isOk());
  EXPECT_FALSE(parsePlannerConfig(R"({"horizon_s": Infinity})").isOk());
}

TEST(PlannerConfig, MalformedJsonGivesTheParsePosition) {
  EXPECT_ERROR_NAMES(R"({"steps": 10,})", "malformed JSON");
  EXPECT_ERROR_NAMES(R"({"steps": 10,})", "line 1, column 14");
  EXPECT_ERROR_NAMES("{\n  \"steps\": \n}", "line 3, column 1");
  EXPECT_ERROR_NAMES(R"({"steps": 10)", "malformed JSON");
  EXPECT_ERROR_NAMES("\xff", "malformed JSON");
}

TEST(PlannerConfig, TopLevelMustBeAnObject) {
  EXPECT_ERROR_NAMES("[1, 2]", "top level must be a JSON object");
  EXPECT_ERROR_NAMES("42", "top level must be a JSON object");
  EXPECT_ERROR_NAMES("null", "top level must be a JSON object");
}

TEST(PlannerConfig, ToJsonWritesEveryKey) {
  const std::string text = plannerConfigToJson(PlannerConfig{});
  for (const char* key : {"horizon_s",
                          "steps",
                          "tracks",
                          "tangent_radius",
                          "seed",
                          "target_radius",
                          "target_offset",
                          "target_samples",
                          "ray_epsilon",
                          "replan_interval_s",
                          "replan_progress",
                          "replan_deviation_m",
                          "replan_min_interval_s",
                          "replan_occluded_rays",
                          "predict_instance_motion",
                          "moving_margin_m",
                          "teleport_distance_m",
                          "view_guard_release_s",
                          "view_guard_min_distance_m",
                          "weights",
                          "occlusion",
                          "collision",
                          "distance_range",
                          "view_angle",
                          "distance_change",
                          "transition",
                          "distance_change_lambda",
                          "decay_sigma_ratio",
                          "decay_floor",
                          "min_extent_m",
                          "goal_max_occluded",
                          "viewpoints",
                          "elevation_deg",
                          "azimuth_deg",
                          "adaptive_scale",
                          "enabled",
                          "resolution",
                          "min",
                          "max",
                          "inflation",
                          "continuity",
                          "continuity_blend_s",
                          "predictor",
                          "look_damping_s",
                          "switch_smoothing_s",
                          "swept_collision",
                          "async"})
    EXPECT_NE(text.find(std::string("\"") + key + "\""), std::string::npos) << key;
  EXPECT_NE(text.find("\"blend\""), std::string::npos);
  EXPECT_NE(text.find("\"bullet\""), std::string::npos);
}

TEST(PlannerConfig, RoundTripsExactly) {
  const PlannerConfig defaults;
  const Result<PlannerConfig> again = parsePlannerConfig(plannerConfigToJson(defaults).c_str());
  ASSERT_TRUE(again.isOk()) << again.status().message();
  expectSameConfig(again.value(), defaults);

  PlannerConfig c;
  c.horizonS = 0.1 + 0.2;  // not a short decimal: needs all 17 digits
  c.steps = 7;
  c.tracks = 33;
  c.tangentRadius = 1.0 / 3.0;
  c.seed = 0xfedcba9876543210ull;
  c.targetOffset = Vec3(-0.1, 1e-300, 345.678);
  c.targetSamples = 255;
  c.rayEpsilon = 0.0;
  c.weights = {0.1, 0.0, 3.0, 1e-9, 0.5, 2.0};
  c.distanceChangeLambda = 1e-4;
  c.viewGuardReleaseS = 1.0 / 7.0;
  c.viewGuardMinDistanceM = 0.0;
  c.decayFloor = 1.0;
  c.distanceMin = 0.4;
  c.distanceMax = 1.0;
  c.viewpoints = {{2.5, -89.999, 720}, {6, 60, -30}};
  c.adaptiveScale = {false, 64, 0.05, 3.5, 1.0};
  c.continuity = Continuity::C1;
  c.continuityBlendS = 1.0 / 7.0;
  c.predictor = PredictorKind::Host;
  c.lookDampingS = 0.125;
  c.switchSmoothingS = 0.375;
  c.async = false;
  c.sweptCollision = false;
  const std::string text = plannerConfigToJson(c);
  const Result<PlannerConfig> parsed = parsePlannerConfig(text.c_str());
  ASSERT_TRUE(parsed.isOk()) << parsed.status().message() << "\n" << text;
  expectSameConfig(parsed.value(), c);
  EXPECT_EQ(plannerConfigToJson(parsed.value()), text);
}

TEST(PlannerConfig, SweptCollisionIsABooleanOnByDefault) {
  EXPECT_TRUE(PlannerConfig{}.sweptCollision);
  const Result<PlannerConfig> off = parsePlannerConfig(R"({"swept_collision": false})");
  ASSERT_TRUE(off.isOk()) << off.status().message();
  EXPECT_FALSE(off.value().sweptCollision);
  const Result<PlannerConfig> on = parsePlannerConfig(R"({"swept_collision": true})");
  ASSERT_TRUE(on.isOk()) << on.status().message();
  EXPECT_TRUE(on.value().sweptCollision);
  EXPECT_NE(plannerConfigToJson(off.value()).find("\"swept_collision\": false"), std::string::npos);

  EXPECT_ERROR_NAMES(R"({"swept_collision": 1})", "swept_collision: expected a boolean");
  EXPECT_ERROR_NAMES(R"({"swept_collision": "true"})", "swept_collision: expected a boolean");
  EXPECT_ERROR_NAMES(R"({"swept_collision": null})", "swept_collision");
  EXPECT_ERROR_NAMES(R"({"swept_colision": true})", "swept_colision: unknown key");

  // The sweep rays and the inside probes count against the 2^32 - 1 rays of a plan:
  // 100000 * 1000 * 41 target rays and one probe per step (42 rays per step) fit, but not
  // with one sweep ray per step too (43 rays per step).
  EXPECT_ERROR_NAMES(R"({"tracks": 100000, "steps": 1000, "target_samples": 41})", "sweep rays");
  EXPECT_TRUE(parsePlannerConfig(R"({"tracks": 100000, "steps": 1000, "target_samples": 41,
                                     "swept_collision": false})")
                  .isOk());
  // 42 target rays and the probe (43 per step) do not fit, sweep or no sweep.
  EXPECT_ERROR_NAMES(R"({"tracks": 100000, "steps": 1000, "target_samples": 42,
                         "swept_collision": false})",
                     "inside probes");
}

}  // namespace
}  // namespace cinetrack
