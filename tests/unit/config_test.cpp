// SPDX-License-Identifier: MIT
// parsePlannerConfig and plannerConfigToJson (docs/CONFIG.md): defaults, overrides, the
// errors a tuning user meets (each naming its key), and the round trip.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "sdk/config/ConfigKeys.h"
#include "sdk/config/PlannerConfig.h"

namespace cinetrack {
namespace {

// Every field, so a round trip that drops or bends one shows which.
void expectSameConfig(const PlannerConfig& a, const PlannerConfig& b) {
  EXPECT_EQ(a.tracks.horizonS, b.tracks.horizonS);
  EXPECT_EQ(a.tracks.steps, b.tracks.steps);
  EXPECT_EQ(a.tracks.count, b.tracks.count);
  EXPECT_EQ(a.tracks.tangentRadius, b.tracks.tangentRadius);
  EXPECT_EQ(a.tracks.seed, b.tracks.seed);
  EXPECT_EQ(a.target.radiusM, b.target.radiusM);
  EXPECT_EQ(a.target.offsetM, b.target.offsetM);
  EXPECT_EQ(a.target.samples, b.target.samples);
  EXPECT_EQ(a.evaluation.rayEpsilonM, b.evaluation.rayEpsilonM);
  EXPECT_EQ(a.schedule.intervalS, b.schedule.intervalS);
  EXPECT_EQ(a.schedule.progress, b.schedule.progress);
  EXPECT_EQ(a.schedule.deviationM, b.schedule.deviationM);
  EXPECT_EQ(a.schedule.minIntervalS, b.schedule.minIntervalS);
  EXPECT_EQ(a.schedule.occludedRays, b.schedule.occludedRays);
  EXPECT_EQ(a.prediction.instanceMotion, b.prediction.instanceMotion);
  EXPECT_EQ(a.prediction.movingMarginM, b.prediction.movingMarginM);
  EXPECT_EQ(a.schedule.teleportDistanceM, b.schedule.teleportDistanceM);
  EXPECT_EQ(a.viewGuard.releaseS, b.viewGuard.releaseS);
  EXPECT_EQ(a.viewGuard.minDistanceM, b.viewGuard.minDistanceM);
  EXPECT_EQ(a.costs.weights.occlusion, b.costs.weights.occlusion);
  EXPECT_EQ(a.costs.weights.collision, b.costs.weights.collision);
  EXPECT_EQ(a.costs.weights.distanceRange, b.costs.weights.distanceRange);
  EXPECT_EQ(a.costs.weights.viewAngle, b.costs.weights.viewAngle);
  EXPECT_EQ(a.costs.weights.distanceChange, b.costs.weights.distanceChange);
  EXPECT_EQ(a.costs.weights.transition, b.costs.weights.transition);
  EXPECT_EQ(a.costs.distanceChangeLambdaM2, b.costs.distanceChangeLambdaM2);
  EXPECT_EQ(a.costs.decaySigmaRatio, b.costs.decaySigmaRatio);
  EXPECT_EQ(a.costs.decayFloor, b.costs.decayFloor);
  EXPECT_EQ(a.costs.distanceMinM, b.costs.distanceMinM);
  EXPECT_EQ(a.costs.distanceMaxM, b.costs.distanceMaxM);
  EXPECT_EQ(a.costs.distanceRangeRampM, b.costs.distanceRangeRampM);
  EXPECT_EQ(a.tracks.minExtentM, b.tracks.minExtentM);
  EXPECT_EQ(a.goal.maxOccluded, b.goal.maxOccluded);
  ASSERT_EQ(a.goal.viewpoints.size(), b.goal.viewpoints.size());
  for (size_t i = 0; i < a.goal.viewpoints.size(); ++i) {
    EXPECT_EQ(a.goal.viewpoints[i].distance, b.goal.viewpoints[i].distance) << i;
    EXPECT_EQ(a.goal.viewpoints[i].elevationDeg, b.goal.viewpoints[i].elevationDeg) << i;
    EXPECT_EQ(a.goal.viewpoints[i].azimuthDeg, b.goal.viewpoints[i].azimuthDeg) << i;
  }
  EXPECT_EQ(a.adaptiveScale.enabled, b.adaptiveScale.enabled);
  EXPECT_EQ(a.adaptiveScale.resolution, b.adaptiveScale.resolution);
  EXPECT_EQ(a.adaptiveScale.min, b.adaptiveScale.min);
  EXPECT_EQ(a.adaptiveScale.max, b.adaptiveScale.max);
  EXPECT_EQ(a.adaptiveScale.inflation, b.adaptiveScale.inflation);
  EXPECT_EQ(a.evaluation.continuity, b.evaluation.continuity);
  EXPECT_EQ(a.evaluation.continuityBlendS, b.evaluation.continuityBlendS);
  EXPECT_EQ(a.prediction.predictor, b.prediction.predictor);
  EXPECT_EQ(a.playback.lookDampingS, b.playback.lookDampingS);
  EXPECT_EQ(a.playback.switchSmoothingS, b.playback.switchSmoothingS);
  EXPECT_EQ(a.evaluation.sweptCollision, b.evaluation.sweptCollision);
  EXPECT_EQ(a.threads.async, b.threads.async);
  EXPECT_EQ(a.evaluation.mode, b.evaluation.mode);
  EXPECT_EQ(a.evaluation.prunedHistogramStride, b.evaluation.prunedHistogramStride);
  EXPECT_EQ(a.threads.planPriority, b.threads.planPriority);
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
  EXPECT_EQ(defaults.tracks.horizonS, 5.0);
  EXPECT_EQ(defaults.tracks.steps, 100);
  EXPECT_EQ(defaults.tracks.count, 2400);
  EXPECT_EQ(defaults.target.samples, 20);
  EXPECT_EQ(defaults.goal.viewpoints.size(), 8u);
}

TEST(PlannerConfig, OverridesApplyOnTopOfDefaults) {
  const Result<PlannerConfig> r = parsePlannerConfig(R"({
      "tracks": {"horizon_s": 4, "steps": 50, "count": 1000, "tangent_radius": 3.5, "seed": 18446744073709551615, "min_extent_m": 2},
      "target": {"radius_m": 0.3, "offset_m": [0, 1.5, -0.25], "samples": 32},
      "evaluation": {"ray_epsilon_m": 0, "continuity": "c1"},
      "schedule": {"interval_s": 0.5, "progress": 1, "deviation_m": 0.75, "min_interval_s": 0, "occluded_rays": 6},
      "prediction": {"instance_motion": false, "moving_margin_m": 0, "predictor": "constant_velocity"},
      "view_guard": {"release_s": 0.25, "min_distance_m": 2.5},
      "costs": {"weights": {"occlusion": 1.5, "transition": 0}, "distance_change_lambda_m2": 1e-4, "decay_sigma_ratio": 0.5, "decay_floor": 0, "distance_range_m": [0.4, 1]},
      "goal": {"max_occluded": 0.25, "viewpoints": [{"distance": 3, "elevation_deg": -10, "azimuth_deg": 180}]},
      "adaptive_scale": {"enabled": false, "resolution": 16},
      "playback": {"look_damping_s": 0.2, "switch_smoothing_s": 0.25},
      "threads": {"async": false}})");
  ASSERT_TRUE(r.isOk()) << r.status().message();
  const PlannerConfig& c = r.value();
  EXPECT_EQ(c.tracks.horizonS, 4.0);
  EXPECT_EQ(c.tracks.steps, 50);
  EXPECT_EQ(c.tracks.count, 1000);
  EXPECT_EQ(c.tracks.tangentRadius, 3.5);
  EXPECT_EQ(c.tracks.seed, 18446744073709551615ull);
  EXPECT_FALSE(c.prediction.instanceMotion);
  EXPECT_TRUE(PlannerConfig{}.prediction.instanceMotion);
  EXPECT_EQ(c.prediction.movingMarginM, 0.0);
  EXPECT_EQ(PlannerConfig{}.prediction.movingMarginM, 0.5);
  EXPECT_EQ(c.viewGuard.releaseS, 0.25);
  EXPECT_EQ(c.viewGuard.minDistanceM, 2.5);
  EXPECT_EQ(c.target.offsetM, Vec3(0, 1.5, -0.25));
  EXPECT_EQ(c.target.samples, 32);
  EXPECT_EQ(c.evaluation.rayEpsilonM, 0.0);
  EXPECT_EQ(c.schedule.progress, 1.0);
  EXPECT_EQ(c.schedule.occludedRays, 6);
  EXPECT_EQ(c.costs.weights.occlusion, 1.5);
  EXPECT_EQ(c.costs.weights.transition, 0.0);
  EXPECT_EQ(c.costs.weights.collision, 1.0);  // untouched keys keep their defaults
  EXPECT_EQ(c.costs.distanceChangeLambdaM2, 1e-4);
  EXPECT_EQ(c.costs.decayFloor, 0.0);
  EXPECT_EQ(c.costs.distanceMinM, 0.4);
  EXPECT_EQ(c.costs.distanceMaxM, 1.0);
  ASSERT_EQ(c.goal.viewpoints.size(), 1u);
  EXPECT_EQ(c.goal.viewpoints[0].distance, 3.0);
  EXPECT_EQ(c.goal.viewpoints[0].elevationDeg, -10.0);
  EXPECT_EQ(c.goal.viewpoints[0].azimuthDeg, 180.0);
  EXPECT_FALSE(c.adaptiveScale.enabled);
  EXPECT_EQ(c.adaptiveScale.resolution, 16);
  EXPECT_EQ(c.adaptiveScale.inflation, 1.1);
  EXPECT_EQ(c.evaluation.continuity, Continuity::C1);
  EXPECT_EQ(c.prediction.predictor, PredictorKind::ConstantVelocity);
  EXPECT_EQ(c.playback.lookDampingS, 0.2);
  EXPECT_EQ(c.playback.switchSmoothingS, 0.25);
  EXPECT_FALSE(c.threads.async);
  EXPECT_TRUE(
      parsePlannerConfig(R"({"prediction": {"predictor": "host"}})").value().prediction.predictor ==
      PredictorKind::Host);
  EXPECT_TRUE(parsePlannerConfig(R"({"evaluation": {"continuity": "penalty"}})")
                  .value()
                  .evaluation.continuity == Continuity::Penalty);
}

TEST(PlannerConfig, IntegralFloatsAreIntegers) {
  const Result<PlannerConfig> r =
      parsePlannerConfig(R"({"tracks": {"steps": 100.0, "seed": 7.0}})");
  ASSERT_TRUE(r.isOk()) << r.status().message();
  EXPECT_EQ(r.value().tracks.steps, 100);
  EXPECT_EQ(r.value().tracks.seed, 7u);
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 100.5}})", "steps");
  EXPECT_ERROR_NAMES(R"({"tracks": {"seed": 1e30}})", "seed");
  // A count of the tracker's six sphere rays.
  EXPECT_ERROR_NAMES(R"({"schedule": {"occluded_rays": 7}})",
                     "schedule.occluded_rays: must be an integer in [0, 6]");
  EXPECT_ERROR_NAMES(R"({"schedule": {"occluded_rays": -1}})", "schedule.occluded_rays");
  EXPECT_ERROR_NAMES(R"({"prediction": {"instance_motion": 1}})", "prediction.instance_motion");
  EXPECT_ERROR_NAMES(R"({"prediction": {"moving_margin_m": -0.1}})",
                     "prediction.moving_margin_m: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"prediction": {"moving_margin_m": 11}})",
                     "prediction.moving_margin_m: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"prediction": {"moving_margin_m": "0.5"}})", "prediction.moving_margin_m");
  EXPECT_ERROR_NAMES(R"({"view_guard": {"release_s": -0.1}})",
                     "view_guard.release_s: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"view_guard": {"release_s": 10.5}})",
                     "view_guard.release_s: must be in [0, 10]");
  EXPECT_ERROR_NAMES(R"({"view_guard": {"min_distance_m": -1}})", "view_guard.min_distance_m");
}

TEST(PlannerConfig, UnknownKeysAreNamedWithTheirPath) {
  EXPECT_ERROR_NAMES(R"({"horizon": 5})", "horizon");
  EXPECT_ERROR_NAMES(R"({"horizon": 5})", "unknown key");
  EXPECT_ERROR_NAMES(R"({"costs": {"weights": {"occluson": 0.4}}})", "weights.occluson");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"resolutoin": 8}})", "adaptive_scale.resolutoin");
  EXPECT_ERROR_NAMES(
      R"({
                         "goal": {"viewpoints": [{"distance": 4, "elevation_deg": 20, "azimuth_deg": 0}, {"distance": 4, "elevation_deg": 20, "azimuth": 0}]}})",
      "viewpoints[1].azimuth");
}

TEST(PlannerConfig, WrongTypesAreNamed) {
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": "100"}})", "steps: expected an integer, got a string");
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": true}})", "tracks.horizon_s");
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": null}})", "tracks.horizon_s");
  EXPECT_ERROR_NAMES(R"({"threads": {"async": 1}})", "async: expected a boolean");
  EXPECT_ERROR_NAMES(R"({"costs": {"weights": [0.4]}})", "weights: expected an object");
  EXPECT_ERROR_NAMES(R"({"costs": {"weights": {"collision": "high"}}})", "costs.weights.collision");
  EXPECT_ERROR_NAMES(R"({"target": {"offset_m": [0, "1", 0]}})", "target.offset_m[1]");
  EXPECT_ERROR_NAMES(R"({"target": {"offset_m": [0, 1]}})", "target.offset_m");
  EXPECT_ERROR_NAMES(R"({"costs": {"distance_range_m": 2}})", "costs.distance_range_m");
  EXPECT_ERROR_NAMES(R"({"goal": {"viewpoints": {"distance": 4}}})", "viewpoints");
  EXPECT_ERROR_NAMES(R"({"goal": {"viewpoints": [3]}})", "viewpoints[0]");
  EXPECT_ERROR_NAMES(R"({"evaluation": {"continuity": 1}})", "continuity");
  EXPECT_ERROR_NAMES(R"({"prediction": {"predictor": "physics"}})", "predictor");
  EXPECT_ERROR_NAMES(R"({"tracks": {"seed": "1"}})", "seed");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"enabled": "yes"}})", "adaptive_scale.enabled");
}

TEST(PlannerConfig, OutOfRangeValuesAreNamed) {
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 0}})", "steps");
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 1001}})", "steps");
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": -3}})", "steps");
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 99999999999999999999}})", "steps");
  EXPECT_ERROR_NAMES(R"({"tracks": {"count": 0}})", "tracks");
  EXPECT_ERROR_NAMES(R"({"tracks": {"count": 100001}})", "tracks");
  EXPECT_ERROR_NAMES(R"({"target": {"samples": 0}})", "target.samples");
  EXPECT_ERROR_NAMES(R"({"target": {"samples": 256}})", "target.samples");
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": 0}})", "tracks.horizon_s");
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": -1}})", "tracks.horizon_s");
  EXPECT_ERROR_NAMES(R"({"tracks": {"seed": -1}})", "seed");
  EXPECT_ERROR_NAMES(R"({"costs": {"weights": {"view_angle": -0.1}}})", "costs.weights.view_angle");
  EXPECT_ERROR_NAMES(R"({"costs": {"distance_range_m": [3, 3]}})", "costs.distance_range_m");
  EXPECT_ERROR_NAMES(R"({"costs": {"distance_range_m": [8, 2]}})", "costs.distance_range_m");
  EXPECT_ERROR_NAMES(R"({"costs": {"distance_range_m": [-1, 2]}})", "costs.distance_range_m[0]");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"min": 0.5, "max": 0.4}})", "adaptive_scale");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"max": 0.05}})", "adaptive_scale");  // min 0.3
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"resolution": 0}})", "adaptive_scale.resolution");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"resolution": 65}})", "adaptive_scale.resolution");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"min": 0}})", "adaptive_scale.min");
  EXPECT_ERROR_NAMES(R"({"adaptive_scale": {"inflation": 0.9}})", "adaptive_scale.inflation");
  EXPECT_ERROR_NAMES(R"({"goal": {"viewpoints": []}})", "viewpoints");
  EXPECT_ERROR_NAMES(
      R"({"goal": {"viewpoints": [{"distance": 4, "elevation_deg": 90, "azimuth_deg": 0}]}})",
      "viewpoints[0].elevation_deg");
  EXPECT_ERROR_NAMES(
      R"({"goal": {"viewpoints": [{"distance": 4, "elevation_deg": -90, "azimuth_deg": 0}]}})",
      "viewpoints[0].elevation_deg");
  EXPECT_ERROR_NAMES(
      R"({"goal": {"viewpoints": [{"distance": 0, "elevation_deg": 10, "azimuth_deg": 0}]}})",
      "viewpoints[0].distance");
  EXPECT_ERROR_NAMES(R"({"goal": {"viewpoints": [{"distance": 4, "elevation_deg": 10}]}})",
                     "viewpoints[0].azimuth_deg: missing");
  EXPECT_ERROR_NAMES(R"({"costs": {"decay_floor": 1.5}})", "costs.decay_floor");
  EXPECT_ERROR_NAMES(R"({"schedule": {"progress": 0}})", "schedule.progress");
  EXPECT_ERROR_NAMES(R"({"goal": {"max_occluded": -0.1}})", "goal.max_occluded");
  EXPECT_ERROR_NAMES(R"({"costs": {"distance_change_lambda_m2": 0}})",
                     "costs.distance_change_lambda_m2");
  EXPECT_ERROR_NAMES(R"({"playback": {"look_damping_s": -1}})", "playback.look_damping_s");
  EXPECT_ERROR_NAMES(R"({"playback": {"switch_smoothing_s": -0.1}})",
                     "playback.switch_smoothing_s");
  EXPECT_ERROR_NAMES(R"({"evaluation": {"continuity_blend_s": 0}})",
                     "evaluation.continuity_blend_s");
  EXPECT_ERROR_NAMES(R"({"evaluation": {"continuity_blend_s": 5.5}})",
                     "evaluation.continuity_blend_s");  // > tracks.horizon_s
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": 0.3}})",
                     "evaluation.continuity_blend_s");  // below its default 0.4
  EXPECT_ERROR_NAMES(R"({"evaluation": {"ray_epsilon_m": -1e-4}})", "evaluation.ray_epsilon_m");
  EXPECT_ERROR_NAMES(R"({"tracks": {"min_extent_m": 0}})", "tracks.min_extent_m");
  EXPECT_ERROR_NAMES(R"({"tracks": {"tangent_radius": 0}})", "tracks.tangent_radius");
  EXPECT_ERROR_NAMES(R"({"target": {"radius_m": 0}})", "target.radius_m");
  // 100000 * 1000 * 255 rays would overflow the 32-bit counters.
  EXPECT_ERROR_NAMES(R"({"tracks": {"count": 100000, "steps": 1000}, "target": {"samples": 255}})",
                     "tracks.count * tracks.steps * target.samples");
  // 100000 * 1000 * 20 = 2e9 still fits.
  EXPECT_TRUE(parsePlannerConfig(R"({"tracks": {"count": 100000, "steps": 1000}})").isOk());
}

// Every length that places the camera relative to the target is bounded, so that no
// accepted config puts a ray out of float's reach.
TEST(PlannerConfig, LengthsThatPlaceTheCameraAreBounded) {
  EXPECT_ERROR_NAMES(R"({"target": {"offset_m": [0, 1e300, 0]}})", "target.offset_m[1]");
  EXPECT_ERROR_NAMES(R"({"target": {"offset_m": [-1000.5, 0, 0]}})", "target.offset_m[0]");
  EXPECT_ERROR_NAMES(
      R"({"goal": {"viewpoints": [{"distance": 1e19, "elevation_deg": 10, "azimuth_deg": 0}]}})",
      "viewpoints[0].distance");
  EXPECT_ERROR_NAMES(R"({"costs": {"distance_range_m": [2, 1000.5]}})",
                     "costs.distance_range_m[1]");
  EXPECT_ERROR_NAMES(R"({"target": {"radius_m": 1001}})", "target.radius_m");
  EXPECT_ERROR_NAMES(R"({"tracks": {"tangent_radius": 1001}})", "tracks.tangent_radius");
  EXPECT_ERROR_NAMES(R"({"schedule": {"teleport_distance_m": 1001}})",
                     "schedule.teleport_distance_m");
  EXPECT_ERROR_NAMES(R"({"view_guard": {"min_distance_m": 1001}})", "view_guard.min_distance_m");
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": 60.5}})", "tracks.horizon_s");
  // The bounds themselves are accepted.
  const Result<PlannerConfig> edge = parsePlannerConfig(
      R"({
          "target": {"offset_m": [1000, -1000, 0], "radius_m": 1000},
          "costs": {"distance_range_m": [0, 1000]},
          "goal": {"viewpoints": [{"distance": 1000, "elevation_deg": 10, "azimuth_deg": 0}]},
          "tracks": {"tangent_radius": 1000, "horizon_s": 60},
          "schedule": {"teleport_distance_m": 1000},
          "view_guard": {"min_distance_m": 1000}})");
  ASSERT_TRUE(edge.isOk()) << edge.status().message();
  EXPECT_EQ(edge.value().target.offsetM.x(), 1000.0);
  EXPECT_EQ(edge.value().tracks.horizonS, 60.0);
}

// A message quotes at most kQuotedValueLimit bytes of an offending value, whatever its size.
TEST(PlannerConfig, MessagesQuoteOnlyTheStartOfAHugeValue) {
  const std::string huge(1 << 20, 'x');
  const std::string digits(1 << 20, '9');
  for (const std::string& text :
       {R"({")" + huge + R"(": 1})", R"({"prediction": {"predictor": ")" + huge + R"("}})",
        R"({"threads": {"async": )" + huge + "}}", R"({"tracks": {"steps": 1)" + digits + "}}",
        huge}) {
    const std::string message = errorOf(text.c_str());
    EXPECT_LT(message.size(), 4 * kQuotedValueLimit + 40) << message.substr(0, 200);
  }
  EXPECT_EQ(abbreviated("short"), "short");
  EXPECT_EQ(abbreviated("abcdef", 3), "abc... (6 bytes)");
}

TEST(PlannerConfig, SixtyFiveViewpointsAreTooMany) {
  std::string text = R"({"goal": {"viewpoints": [)";
  for (int i = 0; i < 65; ++i)
    text += std::string(i ? "," : "") + R"({"distance": 4, "elevation_deg": 10, "azimuth_deg": 0})";
  text += "]}}";
  EXPECT_ERROR_NAMES(text.c_str(), "goal.viewpoints");
  text.replace(text.find(R"({"distance")"),
               std::string(R"({"distance": 4, "elevation_deg": 10, "azimuth_deg": 0},)").size(),
               "");
  EXPECT_TRUE(parsePlannerConfig(text.c_str()).isOk());  // 64 is the maximum
}

TEST(PlannerConfig, NonFiniteNumbersAreRefused) {
  EXPECT_ERROR_NAMES(R"({"tracks": {"horizon_s": 1e400}})", "1e400");  // overflowing literal
  EXPECT_FALSE(parsePlannerConfig(R"({"tracks": {"horizon_s": NaN}})").isOk());
  EXPECT_FALSE(parsePlannerConfig(R"({"tracks": {"horizon_s": Infinity}})").isOk());
}

TEST(PlannerConfig, MalformedJsonGivesTheParsePosition) {
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 10,}})", "malformed JSON");
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 10,}})", "line 1, column 25");
  EXPECT_ERROR_NAMES("{\n  \"tracks\": {\"steps\": \n}}", "line 3, column 1");
  EXPECT_ERROR_NAMES(R"({"tracks": {"steps": 10})", "malformed JSON");
  EXPECT_ERROR_NAMES("\xff", "malformed JSON");
}

TEST(PlannerConfig, TopLevelMustBeAnObject) {
  EXPECT_ERROR_NAMES("[1, 2]", "top level must be a JSON object");
  EXPECT_ERROR_NAMES("42", "top level must be a JSON object");
  EXPECT_ERROR_NAMES("null", "top level must be a JSON object");
}

TEST(PlannerConfig, ToJsonWritesEveryKey) {
  const std::string text = plannerConfigToJson(PlannerConfig{});
  const nlohmann::json dump = nlohmann::json::parse(text);
  for (const char* pointer : {"/tracks/count",
                              "/tracks/horizon_s",
                              "/tracks/steps",
                              "/tracks/tangent_radius",
                              "/tracks/seed",
                              "/tracks/min_extent_m",
                              "/target/radius_m",
                              "/target/offset_m",
                              "/target/samples",
                              "/costs/weights/occlusion",
                              "/costs/weights/collision",
                              "/costs/weights/distance_range",
                              "/costs/weights/view_angle",
                              "/costs/weights/distance_change",
                              "/costs/weights/transition",
                              "/costs/distance_range_m",
                              "/costs/distance_change_lambda_m2",
                              "/costs/decay_sigma_ratio",
                              "/costs/decay_floor",
                              "/schedule/interval_s",
                              "/schedule/progress",
                              "/schedule/deviation_m",
                              "/schedule/min_interval_s",
                              "/schedule/occluded_rays",
                              "/schedule/teleport_distance_m",
                              "/goal/viewpoints/0/distance",
                              "/goal/viewpoints/0/elevation_deg",
                              "/goal/viewpoints/0/azimuth_deg",
                              "/goal/max_occluded",
                              "/adaptive_scale/enabled",
                              "/adaptive_scale/resolution",
                              "/adaptive_scale/min",
                              "/adaptive_scale/max",
                              "/adaptive_scale/inflation",
                              "/view_guard/release_s",
                              "/view_guard/min_distance_m",
                              "/prediction/predictor",
                              "/prediction/instance_motion",
                              "/prediction/moving_margin_m",
                              "/evaluation/mode",
                              "/evaluation/pruned_histogram_stride",
                              "/evaluation/ray_epsilon_m",
                              "/evaluation/swept_collision",
                              "/evaluation/continuity",
                              "/evaluation/continuity_blend_s",
                              "/playback/switch_smoothing_s",
                              "/playback/look_damping_s",
                              "/threads/async",
                              "/threads/plan_priority"})
    EXPECT_TRUE(dump.contains(nlohmann::json::json_pointer(pointer))) << pointer;
  EXPECT_NE(text.find("\"blend\""), std::string::npos);
  EXPECT_NE(text.find("\"bullet\""), std::string::npos);
}

// The old layout's keys are refused, each with the key that replaced it (CHANGELOG.md).
TEST(PlannerConfig, EveryRenamedKeyNamesItsNewKey) {
  ASSERT_FALSE(renamedConfigKeys().empty());
  for (const RenamedConfigKey& renamed : renamedConfigKeys()) {
    const std::string oldPath = renamed.oldPath;
    EXPECT_EQ(findConfigKey(oldPath), nullptr) << oldPath << " is still a key";
    EXPECT_TRUE(findConfigKey(renamed.newPath) || isConfigGroup(renamed.newPath))
        << renamed.newPath << " is neither a key nor a group";
    const size_t dot = oldPath.find('.');
    const std::string text = dot == std::string::npos ? "{\"" + oldPath + "\": 1}"
                                                      : "{\"" + oldPath.substr(0, dot) + "\": {\"" +
                                                            oldPath.substr(dot + 1) + "\": 1}}";
    EXPECT_EQ(errorOf(text.c_str()),
              "config: " + oldPath + ": renamed to " + std::string(renamed.newPath))
        << text;
  }
  // A group of the new layout given the old key's value names the key too.
  EXPECT_EQ(errorOf(R"({"tracks": 800})"), "config: tracks: renamed to tracks.count");
  EXPECT_EQ(errorOf(R"({"evaluation": "pruned"})"),
            "config: evaluation: renamed to evaluation.mode");
  EXPECT_EQ(errorOf(R"({"schedule": 1})"), "config: schedule: expected an object, got an integer");
}

TEST(PlannerConfig, RoundTripsExactly) {
  const PlannerConfig defaults;
  const Result<PlannerConfig> again = parsePlannerConfig(plannerConfigToJson(defaults).c_str());
  ASSERT_TRUE(again.isOk()) << again.status().message();
  expectSameConfig(again.value(), defaults);

  PlannerConfig c;
  c.tracks.horizonS = 0.1 + 0.2;  // not a short decimal: needs all 17 digits
  c.tracks.steps = 7;
  c.tracks.count = 33;
  c.tracks.tangentRadius = 1.0 / 3.0;
  c.tracks.seed = 0xfedcba9876543210ull;
  c.target.offsetM = Vec3(-0.1, 1e-300, 345.678);
  c.target.samples = 255;
  c.evaluation.rayEpsilonM = 0.0;
  c.costs.weights = {0.1, 0.0, 3.0, 1e-9, 0.5, 2.0};
  c.costs.distanceChangeLambdaM2 = 1e-4;
  c.viewGuard.releaseS = 1.0 / 7.0;
  c.viewGuard.minDistanceM = 0.0;
  c.costs.decayFloor = 1.0;
  c.costs.distanceMinM = 0.4;
  c.costs.distanceMaxM = 1.0;
  c.costs.distanceRangeRampM = 0.0;
  c.goal.viewpoints = {{2.5, -89.999, 720}, {6, 60, -30}};
  c.adaptiveScale = {false, 64, 0.05, 3.5, 1.0};
  c.evaluation.continuity = Continuity::C1;
  c.evaluation.continuityBlendS = 1.0 / 7.0;
  c.prediction.predictor = PredictorKind::Host;
  c.playback.lookDampingS = 0.125;
  c.playback.switchSmoothingS = 0.375;
  c.threads.async = false;
  c.evaluation.sweptCollision = false;
  const std::string text = plannerConfigToJson(c);
  const Result<PlannerConfig> parsed = parsePlannerConfig(text.c_str());
  ASSERT_TRUE(parsed.isOk()) << parsed.status().message() << "\n" << text;
  expectSameConfig(parsed.value(), c);
  EXPECT_EQ(plannerConfigToJson(parsed.value()), text);
}

TEST(PlannerConfig, SweptCollisionIsABooleanOnByDefault) {
  EXPECT_TRUE(PlannerConfig{}.evaluation.sweptCollision);
  const Result<PlannerConfig> off =
      parsePlannerConfig(R"({"evaluation": {"swept_collision": false}})");
  ASSERT_TRUE(off.isOk()) << off.status().message();
  EXPECT_FALSE(off.value().evaluation.sweptCollision);
  const Result<PlannerConfig> on =
      parsePlannerConfig(R"({"evaluation": {"swept_collision": true}})");
  ASSERT_TRUE(on.isOk()) << on.status().message();
  EXPECT_TRUE(on.value().evaluation.sweptCollision);
  EXPECT_NE(plannerConfigToJson(off.value()).find("\"swept_collision\": false"), std::string::npos);

  EXPECT_ERROR_NAMES(R"({"evaluation": {"swept_collision": 1}})",
                     "evaluation.swept_collision: expected a boolean");
  EXPECT_ERROR_NAMES(R"({"evaluation": {"swept_collision": "true"}})",
                     "evaluation.swept_collision: expected a boolean");
  EXPECT_ERROR_NAMES(R"({"evaluation": {"swept_collision": null}})", "evaluation.swept_collision");
  EXPECT_ERROR_NAMES(R"({"swept_colision": true})", "swept_colision: unknown key");

  // The sweep rays and the inside probes count against the 2^32 - 1 rays of a plan:
  // 100000 * 1000 * 41 target rays and one probe per step (42 rays per step) fit, but not
  // with one sweep ray per step too (43 rays per step).
  EXPECT_ERROR_NAMES(R"({"tracks": {"count": 100000, "steps": 1000}, "target": {"samples": 41},
                         "evaluation": {"camera_radius_m": 0}})",
                     "sweep rays");
  EXPECT_TRUE(parsePlannerConfig(R"({
                                     "tracks": {"count": 100000, "steps": 1000},
                                     "target": {"samples": 41},
                                     "evaluation": {"swept_collision": false, "camera_radius_m": 0}})")
                  .isOk());
  // 42 target rays and the probe (43 per step) do not fit, sweep or no sweep.
  EXPECT_ERROR_NAMES(R"({
                         "tracks": {"count": 100000, "steps": 1000},
                         "target": {"samples": 42},
                         "evaluation": {"swept_collision": false, "camera_radius_m": 0}})",
                     "inside probes");
  // So do the 14 clearance rays of a camera radius: 27 target rays, the sweep, the probe
  // and 14 clearance rays are 43 per step.
  EXPECT_ERROR_NAMES(R"({"tracks": {"count": 100000, "steps": 1000}, "target": {"samples": 27}})",
                     "clearance rays");
  EXPECT_TRUE(parsePlannerConfig(R"({"tracks": {"count": 100000, "steps": 1000},
                                     "target": {"samples": 26}})")
                  .isOk());
  EXPECT_ERROR_NAMES(R"({"evaluation": {"camera_radius_m": -0.1}})", "evaluation.camera_radius_m");
  EXPECT_ERROR_NAMES(R"({"evaluation": {"camera_radius_m": 11}})", "evaluation.camera_radius_m");
}

}  // namespace
}  // namespace cinetrack
