// SPDX-License-Identifier: MIT
#version 460
#extension GL_GOOGLE_include_directive : require
// Every track's costs (docs/DESIGN.md#costs) and the plan's half-axis histograms (docs/DESIGN.md#adaptive-scale)
// from the visibility texture, one invocation per track: the TrackCostAccumulator of the
// CPU evaluator step by step, in float with compensated sums (so 100 steps add no more
// than a rounding or two). The distance-range cost is a step: a track with a camera point
// within CT_EVAL_DISTANCE_RANGE_MARGIN of a bound is flagged, and the host recomputes
// that one term in double. A crossed step (CT_EVAL_TEXEL_CROSSED: its sweep ray hit, or
// its inside probe read Collided) counts as N collided rays in the collision cost, as TrackCostAccumulator::collisionCount
// does; the histograms and ray counts stay those of the target rays. Histograms and ray
// counts are summed per workgroup in shared memory, then added to the plan's totals with
// atomics. Nearer the sphere's centre than plan.nearTarget a step's every ray that is not
// collided counts as occluded in the occlusion cost (TrackCostAccumulator::occlusionCount);
// a track with a camera point within CT_EVAL_DISTANCE_RANGE_MARGIN of that distance is
// flagged, and the host recomputes its occlusion integral in double. The histograms and ray
// counts stay those of the rays. The histograms count target ray s of step k where
// (k + s) % plan.histogramStride == 0 (its fails counted apart in the texel by the
// ray-generation shader): a pruned request's subsample, which the CPU's pruned
// evaluation counts too, so both backends answer it with the same scales.

#include "ShaderBindings.h"
#include "evaluate_tracks.glsl"

layout(local_size_x = CT_EVAL_COSTS_WORKGROUP_SIZE) in;

layout(std430, set = 0, binding = CT_EVAL_BINDING_BINS) readonly buffer Bins {
  ivec2 bins[];
};
layout(std430, set = 0, binding = CT_EVAL_BINDING_TEXTURE) readonly buffer Texture {
  uint texels[];
};
layout(std430, set = 0, binding = CT_EVAL_BINDING_COSTS) writeonly buffer Costs {
  float costs[];
};
layout(std430, set = 0, binding = CT_EVAL_BINDING_HISTOGRAMS) buffer Histograms {
  uint histogramWords[];
};

shared uint localWords[CT_EVAL_HISTOGRAM_WORDS];

const float kPi = 3.14159265358979323846;

// angleBetween (sdk/costs/CostTerms.h): atan2 of the cross and dot products, 0 for a
// zero vector (where GLSL's atan(0, 0) is undefined).
float angleBetween(vec3 a, vec3 b) {
  const float crossNorm = length(cross(a, b));
  const float dotProduct = dot(a, b);
  if (crossNorm == 0.0 && dotProduct >= 0.0) return 0.0;
  return atan(crossNorm, dotProduct);
}

// Kahan summation: sum.x the sum, sum.y the running compensation. precise keeps the
// compiler from simplifying the compensation away.
void addCompensated(inout vec2 sum, float value) {
  precise float y = value - sum.y;
  precise float t = sum.x + y;
  precise float c = (t - sum.x) - y;
  sum = vec2(t, c);
}

void countRays(int bin, uint fails, uint successes) {
  if (bin < 0) return;
  if (fails != 0u) atomicAdd(localWords[bin], fails);
  if (successes != 0u) atomicAdd(localWords[CT_EVAL_HISTOGRAM_SUCCESS_OFFSET + bin], successes);
}

bool nearBound(float distance, float bound) {
  return abs(distance - bound) <= CT_EVAL_DISTANCE_RANGE_MARGIN;
}

void scoreTrack(uint track) {
  const uint steps = plan.steps;
  const StartCorrections correction = startCorrections(track);
  const TrackEvaluationStep first = stepData[0];

  vec3 previousView = vec3(first.centreX, first.centreY, first.centreZ) -
                      cameraOffset(track, 0u, correction);
  float previousDistance = length(previousView);
  vec2 occlusion = vec2(0.0), collision = vec2(0.0), distanceRange = vec2(0.0),
       viewAngle = vec2(0.0), distanceChange = vec2(0.0);
  bool ambiguous = false, nearAmbiguous = false;
  uint trackOccluded = 0u, trackCollided = 0u, trackCrossed = 0u;
  for (uint k = 1u; k <= steps; ++k) {
    const uint texelIndex = track * steps + (k - 1u);
    const uint texel = texels[texelIndex];
    const uint occluded = texel & CT_EVAL_TEXEL_COUNT_MASK;
    const uint collided = (texel >> CT_EVAL_TEXEL_COLLIDED_SHIFT) & CT_EVAL_TEXEL_COUNT_MASK;
    const bool crossed = (texel & CT_EVAL_TEXEL_CROSSED) != 0u;
    const TrackEvaluationStep step = stepData[k];
    const float weightDt = step.weightDt;

    const vec3 view = vec3(step.centreX, step.centreY, step.centreZ) -
                      cameraOffset(track, k, correction);
    const float distance = length(view);
    const uint occlusionCount = distance < plan.nearTarget ? plan.samples - collided : occluded;
    nearAmbiguous = nearAmbiguous || nearBound(distance, plan.nearTarget);
    addCompensated(occlusion, float(occlusionCount) * plan.inverseSamples * weightDt);
    addCompensated(collision,
                   float(crossed ? plan.samples : collided) * plan.inverseSamples * weightDt);
    const float excess = distance < plan.distanceMin   ? plan.distanceMin - distance
                         : distance > plan.distanceMax ? distance - plan.distanceMax
                                                       : 0.0;
    if (excess > 0.0)
      addCompensated(distanceRange,
                     (plan.distanceRangeRamp > 0.0 ? min(excess / plan.distanceRangeRamp, 1.0)
                                                   : 1.0) *
                         weightDt);
    // Only the step jumps at a bound; the ramp is continuous there, so float suffices.
    ambiguous = ambiguous || (plan.distanceRangeRamp <= 0.0 &&
                              (nearBound(distance, plan.distanceMin) ||
                               nearBound(distance, plan.distanceMax)));
    addCompensated(viewAngle, angleBetween(previousView, view) / kPi * weightDt);
    const float change = previousDistance - distance;
    addCompensated(distanceChange,
                   (1.0 - exp(-(change * change) / plan.distanceChangeLambda)) * weightDt);
    previousView = view;
    previousDistance = distance;

    {
      const uint stride = plan.histogramStride;
      const uint fails = stride == 1u ? occluded + collided
                                      : (texel >> CT_EVAL_TEXEL_HISTOGRAM_FAILS_SHIFT) &
                                            CT_EVAL_TEXEL_COUNT_MASK;
      // The step's histogram rays: samples first, first + stride, ... below N.
      const uint first = (stride - k % stride) % stride;
      const uint rays = first < plan.samples ? (plan.samples - 1u - first) / stride + 1u : 0u;
      const ivec2 bin = bins[texelIndex];
      countRays(bin.x, fails, rays - fails);
      countRays(bin.y, fails, rays - fails);
    }
    trackOccluded += occluded;
    trackCollided += collided;
    if (crossed) ++trackCrossed;
  }

  const uint base = track * CT_EVAL_COSTS_PER_TRACK;
  costs[base + CT_EVAL_COST_OCCLUSION] = occlusion.x;
  costs[base + CT_EVAL_COST_COLLISION] = collision.x;
  costs[base + CT_EVAL_COST_DISTANCE_RANGE] = distanceRange.x;
  costs[base + CT_EVAL_COST_VIEW_ANGLE] = viewAngle.x;
  costs[base + CT_EVAL_COST_DISTANCE_CHANGE] = distanceChange.x;
  costs[base + CT_EVAL_COST_DISTANCE_RANGE_AMBIGUOUS] = ambiguous ? 1.0 : 0.0;
  costs[base + CT_EVAL_COST_NEAR_TARGET_AMBIGUOUS] = nearAmbiguous ? 1.0 : 0.0;
  if (trackOccluded != 0u) atomicAdd(localWords[CT_EVAL_OCCLUDED_COUNT_OFFSET], trackOccluded);
  if (trackCollided != 0u) atomicAdd(localWords[CT_EVAL_COLLIDED_COUNT_OFFSET], trackCollided);
  if (trackCrossed != 0u) atomicAdd(localWords[CT_EVAL_CROSSED_COUNT_OFFSET], trackCrossed);
}

void main() {
  for (uint i = gl_LocalInvocationIndex; i < CT_EVAL_HISTOGRAM_WORDS; i += gl_WorkGroupSize.x)
    localWords[i] = 0u;
  barrier();

  const uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
  const uint track = group * gl_WorkGroupSize.x + gl_LocalInvocationIndex;
  if (track < plan.trackCount) scoreTrack(track);
  barrier();

  for (uint i = gl_LocalInvocationIndex; i < CT_EVAL_HISTOGRAM_WORDS; i += gl_WorkGroupSize.x)
    if (localWords[i] != 0u) atomicAdd(histogramWords[i], localWords[i]);
}
