// SPDX-License-Identifier: MIT
#include <algorithm>
#include <array>
#include <string>

#include "backends/vulkan_rt/VulkanEvaluationDevice.h"
#include "sdk/adaptive/HalfAxisHistograms.h"
#include "sdk/costs/CostTerms.h"
#include "sdk/costs/TrackCostAccumulator.h"
#include "sdk/evaluator/EvaluationRequest.h"
#include "sdk/evaluator/WorldTrack.h"

namespace cinetrack {
namespace {

using shader::TrackEvaluationStep;
using shader::TrackPlanParameters;

static_assert(CT_EVAL_MAX_HISTOGRAM_BINS == 4 * kMaxHistogramResolution,
              "the shader's histogram buffer holds four half-axes at the largest resolution");
static_assert(CT_EVAL_COST_NEAR_TARGET_AMBIGUOUS + 1 == CT_EVAL_COSTS_PER_TRACK,
              "every cost slot of a track is named");
static_assert(CT_EVAL_MAX_TARGET_SAMPLES == kMaxTargetSamples &&
                  CT_EVAL_MAX_TARGET_SAMPLES <= CT_EVAL_TEXEL_COUNT_MASK,
              "a texel's occluded and collided counts hold every target ray of a step");
static_assert((CT_EVAL_TEXEL_COUNT_MASK << CT_EVAL_TEXEL_COLLIDED_SHIFT) < CT_EVAL_TEXEL_CROSSED,
              "the crossed bit lies above both counts of a texel");
static_assert(CT_EVAL_TEXEL_CROSSED < (1u << CT_EVAL_TEXEL_HISTOGRAM_FAILS_SHIFT) &&
                  (CT_EVAL_TEXEL_COUNT_MASK << CT_EVAL_TEXEL_HISTOGRAM_FAILS_SHIFT) >>
                          CT_EVAL_TEXEL_HISTOGRAM_FAILS_SHIFT ==
                      CT_EVAL_TEXEL_COUNT_MASK,
              "a texel's histogram fails lie above its crossed bit, whole");

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;

// What depends only on the track set, as the shaders read it.
struct PreparedTrackData {
  std::vector<float> canonical;  // vec4 per track and step k = 0..steps
  // Per track its start tangent, then its start curvature d^2p/du^2 (blend continuity).
  std::vector<float> startTangents;
  std::vector<int32_t> bins;  // x, y bin per track and step k >= 1
};

PreparedTrackData preparedTrackData(const PreparedTrackSetKey& key) {
  const std::vector<CanonicalTrack>& tracks = key.tracks;
  const int steps = key.steps;
  const size_t trackCount = tracks.size();
  const size_t points = static_cast<size_t>(steps) + 1;
  PreparedTrackData d;
  d.canonical.assign(trackCount * points * 4, 0.0f);
  d.startTangents.assign(trackCount * 8, 0.0f);
  d.bins.resize(trackCount * steps * 2);
  for (size_t j = 0; j < trackCount; ++j) {
    const Vec3 curvature = tracks[j].curvature(0.0);
    for (int a = 0; a < 3; ++a) {
      d.startTangents[8 * j + a] = static_cast<float>(tracks[j].startTangent[a]);
      d.startTangents[8 * j + 4 + a] = static_cast<float>(curvature[a]);
    }
    for (int k = 0; k <= steps; ++k) {
      // The same expression as CpuTrackEvaluator's preparation, and so the same bins.
      const Vec3 p = tracks[j].position(static_cast<double>(k) / steps);
      for (int a = 0; a < 3; ++a) d.canonical[4 * (j * points + k) + a] = static_cast<float>(p[a]);
      if (k == 0) continue;
      const size_t texel = j * steps + (k - 1);
      d.bins[2 * texel] = HalfAxisHistograms::xBinIndex(p, key.extents, key.resolution);
      d.bins[2 * texel + 1] = HalfAxisHistograms::yBinIndex(p, key.extents, key.resolution);
    }
  }
  return d;
}

void setVector(float& x, float& y, float& z, const Vec3& v) {
  x = static_cast<float>(v.x());
  y = static_cast<float>(v.y());
  z = static_cast<float>(v.z());
}

TrackPlanParameters planParameters(const EvaluationRequest& r, float probeTopY) {
  const AnimationTransform& m = r.transform;
  TrackPlanParameters plan{};
  setVector(plan.originX, plan.originY, plan.originZ, m.origin());
  plan.rayEpsilon = r.rayEpsilon;
  setVector(plan.axisZX, plan.axisZY, plan.axisZZ, m.axisZ());
  setVector(plan.unitXX, plan.unitXY, plan.unitXZ, m.unitX());
  setVector(plan.unitYX, plan.unitYY, plan.unitYZ, m.unitY());
  plan.distanceMin = static_cast<float>(r.costs.distanceMin);
  plan.distanceMax = static_cast<float>(r.costs.distanceMax);
  plan.distanceChangeLambda = static_cast<float>(r.costs.distanceChangeLambda);
  const auto& scales = m.scales().value;
  plan.extentPlusX = static_cast<float>(m.baseLength() * scales[kPlusX]);
  plan.extentMinusX = static_cast<float>(m.baseLength() * scales[kMinusX]);
  plan.extentPlusY = static_cast<float>(m.baseLength() * scales[kPlusY]);
  plan.extentMinusY = static_cast<float>(m.baseLength() * scales[kMinusY]);
  setVector(plan.playedTangentX, plan.playedTangentY, plan.playedTangentZ,
            r.horizon() * r.playedVelocity);
  setVector(plan.playedCurvatureX, plan.playedCurvatureY, plan.playedCurvatureZ,
            r.horizon() * r.horizon() * r.playedAcceleration);
  plan.probeTopY = probeTopY;
  plan.cameraRadius = r.cameraRadius;
  plan.nearTarget = static_cast<float>(r.costs.nearTarget);
  plan.distanceRangeRamp = static_cast<float>(r.costs.distanceRangeRamp);
  plan.histogramStride = static_cast<uint32_t>(r.answeredHistogramStride());
  const int samples = r.targetSamples();
  plan.inverseSamples = static_cast<float>(1.0 / samples);
  plan.trackCount = static_cast<uint32_t>(r.tracks->size());
  plan.steps = static_cast<uint32_t>(r.steps);
  plan.samples = static_cast<uint32_t>(samples);
  const StartContinuity continuity = r.startContinuity();
  plan.flags = (continuity.corrects() ? CT_EVAL_FLAG_START_CONTINUITY : 0u) |
               (continuity.matchesAcceleration() ? CT_EVAL_FLAG_MATCH_START_ACCELERATION : 0u) |
               (r.sweptCollision ? CT_EVAL_FLAG_SWEPT_COLLISION : 0u);
  return plan;
}

}  // namespace

Status VulkanTrackEvaluator::DeviceState::ensureBuffer(std::unique_ptr<VulkanBuffer>& buffer,
                                                       VkDeviceSize bytes, VkBufferUsageFlags usage,
                                                       bool hostVisible) {
  bytes = std::max<VkDeviceSize>(bytes, 16);
  if (buffer && buffer->size() >= bytes) return Status::ok();
  buffer.reset();
  auto created = VulkanBuffer::create(context, bytes, usage, hostVisible);
  if (!created) return created.status();
  buffer = std::move(created).value();
  return Status::ok();
}

Status VulkanTrackEvaluator::DeviceState::prepare(const EvaluationRequest& r) {
  prepared = false;
  key = PreparedTrackSetKey::of(r);
  const PreparedTrackData data = preparedTrackData(key);
  const size_t trackCount = key.tracks.size();
  const int steps = key.steps;
  // The largest buffer a shader binds: one canonical position per track and step.
  const VkDeviceSize largest = data.canonical.size() * sizeof(float);
  if (largest > context->limits().maxStorageBufferRange)
    return invalidArgument(std::to_string(trackCount) + " tracks x " + std::to_string(steps + 1) +
                           " steps need a " + std::to_string(largest >> 20) +
                           " MiB storage buffer, more than this device binds (" +
                           std::to_string(context->limits().maxStorageBufferRange >> 20) + " MiB)");
  struct Upload {
    std::unique_ptr<VulkanBuffer>& buffer;
    const void* data;
    VkDeviceSize bytes;
  };
  const Upload uploads[] = {
      {canonicalBuffer, data.canonical.data(), data.canonical.size() * sizeof(float)},
      {startTangentBuffer, data.startTangents.data(), data.startTangents.size() * sizeof(float)},
      {binBuffer, data.bins.data(), data.bins.size() * sizeof(int32_t)},
  };
  for (const Upload& u : uploads) {
    if (Status s = ensureBuffer(u.buffer, u.bytes, kStorage, false); !s) return s;
    if (Status s = u.buffer->upload(u.data, u.bytes); !s) return s;
  }
  const VkDeviceSize texels = static_cast<VkDeviceSize>(trackCount) * steps;
  if (Status s = ensureBuffer(textureBuffer, texels * sizeof(uint32_t), kStorage, false); !s)
    return s;
  // Read back every plan: host-visible, so no staging copy on a discrete GPU either.
  if (Status s = ensureBuffer(costBuffer, trackCount * CT_EVAL_COSTS_PER_TRACK * sizeof(float),
                              kStorage, true);
      !s)
    return s;
  prepared = true;
  return Status::ok();
}

Status VulkanTrackEvaluator::DeviceState::uploadPlan(const EvaluationRequest& r, float probeTopY) {
  const TrackPlanParameters plan = planParameters(r, probeTopY);
  const StartContinuity continuity = r.startContinuity();
  const Vec3& origin = r.transform.origin();
  r.weightDtInto(weightDt);
  stepData.assign(r.steps + 1, TrackEvaluationStep{});
  for (int k = 0; k <= r.steps; ++k) {
    TrackEvaluationStep& s = stepData[k];
    setVector(s.centreX, s.centreY, s.centreZ, r.sphereCentres[k] - origin);
    s.weightDt = static_cast<float>(weightDt[k]);
    const StartContinuityWeights w = continuity.weights(static_cast<double>(k) / r.steps);
    s.velocityWeight = static_cast<float>(w.velocity);
    s.accelerationWeight = static_cast<float>(w.acceleration);
  }
  r.floatTargetsInto(targets);
  if (Status s = uploadStepsAndTargets(); !s) return s;
  if (Status s = ensureBuffer(planBuffer, sizeof(plan), kStorage, true); !s) return s;
  if (Status s = ensureBuffer(histogramBuffer, CT_EVAL_HISTOGRAM_WORDS * sizeof(uint32_t),
                              kStorage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
      !s)
    return s;
  return planBuffer->upload(&plan, sizeof(plan));
}

Status VulkanTrackEvaluator::DeviceState::uploadStepsAndTargets() {
  const VkDeviceSize stepBytes = stepData.size() * sizeof(TrackEvaluationStep);
  const VkDeviceSize targetBytes = targets.size() * sizeof(float);
  if (Status s = ensureBuffer(stepBuffer, stepBytes, kStorage, true); !s) return s;
  if (Status s = ensureBuffer(targetBuffer, targetBytes, kStorage, true); !s) return s;
  if (Status s = stepBuffer->upload(stepData.data(), stepBytes); !s) return s;
  return targetBuffer->upload(targets.data(), targetBytes);
}

Status VulkanTrackEvaluator::DeviceState::downloadTexels(const EvaluationRequest& r) {
  texels.resize(r.tracks->size() * r.steps);
  return textureBuffer->download(texels.data(), texels.size() * sizeof(uint32_t));
}

Status VulkanTrackEvaluator::DeviceState::readVisibilityTexture(const EvaluationRequest& r,
                                                                EvaluationResult& result) {
  const size_t trackCount = r.tracks->size();
  VisibilityTexture& t = result.visibilityTexture;
  t.tracks = static_cast<int>(trackCount);
  t.steps = r.steps;
  t.occluded.resize(texels.size());
  t.collided.resize(texels.size());
  t.crossed.resize(texels.size());
  for (size_t i = 0; i < texels.size(); ++i) {
    t.occluded[i] = static_cast<uint8_t>(texels[i] & CT_EVAL_TEXEL_COUNT_MASK);
    t.collided[i] = static_cast<uint8_t>((texels[i] >> CT_EVAL_TEXEL_COLLIDED_SHIFT) &
                                         CT_EVAL_TEXEL_COUNT_MASK);
    t.crossed[i] = (texels[i] & CT_EVAL_TEXEL_CROSSED) != 0u ? 1 : 0;
  }
  return Status::ok();
}

// The distance-range integral of one track in the CPU evaluator's double arithmetic, for
// a track with a camera point within the margin of a bound.
double VulkanTrackEvaluator::DeviceState::exactDistanceRange(const EvaluationRequest& r,
                                                             size_t track) const {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  double distanceRange = 0;
  for (int k = 1; k <= r.steps; ++k) {
    const Vec3 position = world.position(static_cast<double>(k) / r.steps);
    distanceRange += distanceRangeCost((r.sphereCentres[k] - position).norm(), r.costs.distanceMin,
                                       r.costs.distanceMax, r.costs.distanceRangeRamp) *
                     weightDt[k];
  }
  return distanceRange;
}

// The occlusion integral of one track in the CPU evaluator's double arithmetic, from its
// texels (downloadTexels), for a track with a camera point within the margin of the
// near-target distance.
double VulkanTrackEvaluator::DeviceState::exactOcclusion(const EvaluationRequest& r,
                                                         size_t track) const {
  const WorldTrack world = WorldTrack::fromRequest(r, track);
  const int samples = r.targetSamples();
  const double inverseSamples = 1.0 / samples;
  const uint32_t* texel = &texels[track * r.steps];
  double occlusion = 0;
  for (int k = 1; k <= r.steps; ++k, ++texel) {
    const Vec3 position = world.position(static_cast<double>(k) / r.steps);
    const int occluded = static_cast<int>(*texel & CT_EVAL_TEXEL_COUNT_MASK);
    const int collided =
        static_cast<int>((*texel >> CT_EVAL_TEXEL_COLLIDED_SHIFT) & CT_EVAL_TEXEL_COUNT_MASK);
    const bool near = (r.sphereCentres[k] - position).norm() < r.costs.nearTarget;
    occlusion += TrackCostAccumulator::occlusionCount(occluded, collided, near, samples) *
                 inverseSamples * weightDt[k];
  }
  return occlusion;
}

Result<EvaluationResult> VulkanTrackEvaluator::DeviceState::collect(const EvaluationRequest& r) {
  const size_t trackCount = r.tracks->size();
  const int R = r.histogramResolution;
  costs.resize(trackCount * CT_EVAL_COSTS_PER_TRACK);
  if (Status s = costBuffer->download(costs.data(), costs.size() * sizeof(float)); !s) return s;
  std::array<uint32_t, CT_EVAL_HISTOGRAM_WORDS> words{};
  if (Status s = histogramBuffer->download(words.data(), sizeof(words)); !s) return s;

  EvaluationResult result;
  result.histograms = HalfAxisHistograms::zeros(R);
  for (int i = 0; i < 4 * R; ++i) {
    result.histograms.fail[i] = words[i];
    result.histograms.success[i] = words[CT_EVAL_HISTOGRAM_SUCCESS_OFFSET + i];
  }
  result.occludedRays = words[CT_EVAL_OCCLUDED_COUNT_OFFSET];
  result.collidedRays = words[CT_EVAL_COLLIDED_COUNT_OFFSET];
  result.crossedSteps = words[CT_EVAL_CROSSED_COUNT_OFFSET];
  result.rayCount = static_cast<uint64_t>(trackCount) * r.steps * r.raysPerStep();
  result.histogramStride = static_cast<uint32_t>(r.answeredHistogramStride());
  bool nearAmbiguous = false;
  for (size_t j = 0; j < trackCount && !nearAmbiguous; ++j)
    nearAmbiguous = costs[j * CT_EVAL_COSTS_PER_TRACK + CT_EVAL_COST_NEAR_TARGET_AMBIGUOUS] != 0.0f;
  if (r.wantVisibilityTexture || nearAmbiguous)
    if (Status s = downloadTexels(r); !s) return s;
  if (r.wantVisibilityTexture)
    if (Status s = readVisibilityTexture(r, result); !s) return s;

  const CostWeights& w = r.costs.weights;
  const bool scoreTransition = r.scoresTransition();
  result.costs.resize(trackCount);
  for (size_t j = 0; j < trackCount; ++j) {
    const float* raw = &costs[j * CT_EVAL_COSTS_PER_TRACK];
    const double distanceRange = raw[CT_EVAL_COST_DISTANCE_RANGE_AMBIGUOUS] != 0.0f
                                     ? exactDistanceRange(r, j)
                                     : raw[CT_EVAL_COST_DISTANCE_RANGE];
    const double occlusion = raw[CT_EVAL_COST_NEAR_TARGET_AMBIGUOUS] != 0.0f
                                 ? exactOcclusion(r, j)
                                 : raw[CT_EVAL_COST_OCCLUSION];
    CostBreakdown& c = result.costs[j];
    c.occlusion = w.occlusion * occlusion;
    c.collision = w.collision * raw[CT_EVAL_COST_COLLISION];
    c.distanceRange = w.distanceRange * distanceRange;
    c.viewAngle = w.viewAngle * raw[CT_EVAL_COST_VIEW_ANGLE];
    c.distanceChange = w.distanceChange * raw[CT_EVAL_COST_DISTANCE_CHANGE];
    c.transition =
        scoreTransition
            ? startCost(r.playedVelocity,
                        WorldTrack::sampledStartTangent(key.tracks[j], r.transform) / r.horizon(),
                        w.transition, w.velocityChange)
            : 0.0;
    c.total = c.sum();
  }
  result.bestTrack = lowestCostTrack(result.costs);
  return result;
}

}  // namespace cinetrack
