// SPDX-License-Identifier: MIT
#include "sdk/evaluator/EvaluationRequest.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/costs/TimeWeight.h"
#include "sdk/math/FibonacciSphere.h"
#include "sdk/scene/Scene.h"

namespace cinetrack {

EvaluationRequest EvaluationRequest::fromConfig(const PlannerConfig& config) {
  EvaluationRequest r;
  r.dt = config.dt();
  r.steps = config.tracks.steps;
  r.sampleOffsets = fibonacciSphere(config.target.samples);
  for (Vec3& offset : r.sampleOffsets) offset *= config.target.radiusM;
  r.costs = CostParameters::fromConfig(config);
  r.rayEpsilon = static_cast<float>(config.evaluation.rayEpsilonM);
  r.continuity = config.evaluation.continuity;
  r.continuityBlendS = config.evaluation.continuityBlendS;
  r.histogramResolution = config.adaptiveScale.resolution;
  r.sweptCollision = config.evaluation.sweptCollision;
  r.cameraRadius = static_cast<float>(config.evaluation.cameraRadiusM);
  return r;
}

void EvaluationRequest::weightDtInto(std::vector<double>& out) const {
  const TimeWeight weight(startTime, costs.decaySigma, costs.decayFloor);
  out.assign(steps + 1, 0.0);
  for (int k = 1; k <= steps; ++k) out[k] = weight(startTime + k * dt) * dt;
}

void EvaluationRequest::floatTargetsInto(std::vector<float>& out) const {
  const size_t samples = sampleOffsets.size();
  out.resize(static_cast<size_t>(steps) * samples * 3);
  float* point = out.data();
  for (int k = 1; k <= steps; ++k)
    for (size_t s = 0; s < samples; ++s, point += 3)
      roundToFloat(sphereCentres[k] + sampleOffsets[s], point);
}

namespace {

bool finite(double v) {
  return std::isfinite(v);
}
bool finite(const Vec3& v) {
  return v.allFinite();
}

Status fieldError(const std::string& field, const std::string& problem) {
  return invalidArgument("evaluation request: " + field + " " + problem);
}

Status validateTransform(const AnimationTransform& m) {
  if (!finite(m.origin()) || !finite(m.axisZ()) || !finite(m.unitX()) || !finite(m.unitY()) ||
      !finite(m.baseLength()))
    return fieldError("transform", "has non-finite numbers");
  for (double s : m.scales().value)
    if (!finite(s) || s < 0)
      return fieldError("transform", "has a half-axis scale that is not finite and >= 0");
  return Status::ok();
}

Status validateCosts(const CostParameters& c) {
  const CostWeights& w = c.weights;
  for (double weight : {w.occlusion, w.collision, w.distanceRange, w.viewAngle, w.distanceChange,
                        w.transition, w.velocityChange})
    if (!finite(weight) || weight < 0)
      return fieldError("costs.weights", "must be finite and >= 0");
  if (!finite(c.distanceChangeLambda) || c.distanceChangeLambda <= 0)
    return fieldError("costs.distanceChangeLambda", "must be finite and > 0");
  if (!finite(c.decaySigma) || c.decaySigma <= 0)
    return fieldError("costs.decaySigma", "must be finite and > 0");
  if (!finite(c.decayFloor) || c.decayFloor < 0 || c.decayFloor > 1)
    return fieldError("costs.decayFloor", "must be in [0, 1]");
  if (!finite(c.distanceMin) || !finite(c.distanceMax) || c.distanceMin > c.distanceMax)
    return fieldError("costs.distanceMin/distanceMax", "must be finite with min <= max");
  if (!finite(c.distanceRangeRamp) || c.distanceRangeRamp < 0)
    return fieldError("costs.distanceRangeRamp", "must be finite and >= 0");
  return Status::ok();
}

}  // namespace

Status EvaluationRequest::validate() const {
  if (tracks == nullptr || tracks->size() == 0) return fieldError("tracks", "is missing or empty");
  if (steps < 1) return fieldError("steps", "must be >= 1");
  if (!finite(startTime)) return fieldError("startTime", "is not finite");
  if (!finite(dt) || dt <= 0) return fieldError("dt", "must be finite and > 0");
  if (sphereCentres.size() != static_cast<size_t>(steps) + 1)
    return fieldError("sphereCentres", "must hold steps + 1 = " + std::to_string(steps + 1) +
                                           " centres, has " + std::to_string(sphereCentres.size()));
  for (const Vec3& c : sphereCentres)
    if (!finite(c)) return fieldError("sphereCentres", "has non-finite numbers");
  if (sampleOffsets.empty() || sampleOffsets.size() > static_cast<size_t>(kMaxTargetSamples))
    return fieldError("sampleOffsets", "must hold 1.." + std::to_string(kMaxTargetSamples) +
                                           " samples, has " + std::to_string(sampleOffsets.size()));
  for (const Vec3& s : sampleOffsets)
    if (!finite(s)) return fieldError("sampleOffsets", "has non-finite numbers");

  const uint64_t raysPerTrack = static_cast<uint64_t>(steps) * raysPerStep();
  if (raysPerTrack > kMaxRaysPerCall)
    return fieldError("steps * samples", "exceeds the rays one classify call may take");
  if (raysPerTrack * tracks->size() > std::numeric_limits<uint32_t>::max())
    return fieldError("tracks * steps * samples",
                      "plus the sweep, inside and clearance rays exceeds 2^32 - 1 rays");

  if (Status s = validateTransform(transform); !s) return s;
  if (Status s = validateCosts(costs); !s) return s;
  if (!std::isfinite(rayEpsilon) || rayEpsilon < 0)
    return fieldError("rayEpsilon", "must be finite and >= 0");
  if (!(std::isfinite(cameraRadius) && cameraRadius >= 0 && cameraRadius <= kMaxCameraRadiusM))
    return fieldError("cameraRadius", "must be in [0, " + std::to_string(kMaxCameraRadiusM) + "]");
  if (!firstPlan && !finite(playedVelocity)) return fieldError("playedVelocity", "is not finite");
  if (!firstPlan && !finite(playedAcceleration))
    return fieldError("playedAcceleration", "is not finite");
  if (continuity == Continuity::Blend &&
      !(finite(continuityBlendS) && continuityBlendS > 0 && continuityBlendS <= horizon()))
    return fieldError("continuityBlendS", "must be finite and in (0, steps * dt]");
  if (histogramResolution < 1 || histogramResolution > kMaxHistogramResolution)
    return fieldError("histogramResolution",
                      "must be in [1, " + std::to_string(kMaxHistogramResolution) + "]");
  const TrackSet::HalfAxisExtents& e = halfAxisExtents;
  for (double extent : {e.plusX, e.minusX, e.plusY, e.minusY})
    if (!finite(extent) || extent < 0)
      return fieldError("halfAxisExtents", "must be finite and >= 0");
  if (!motionSlices.empty()) {
    if (!(finite(motionSliceS) && motionSliceS > 0))
      return fieldError("motionSliceS", "must be finite and > 0");
    if (motionSlices.size() > static_cast<size_t>(kMaxMotionSlices))
      return fieldError("motionSlices", "more than " + std::to_string(kMaxMotionSlices));
    for (const RaySnapshotPtr& slice : motionSlices)
      if (!slice) return fieldError("motionSlices", "holds a null snapshot");
  }
  return Status::ok();
}

}  // namespace cinetrack
