// What the track-evaluation ray-generation and cost shaders share: the per-set and
// per-plan inputs (ShaderBindings.h, "Track evaluation") and a track's camera point at a
// step, the arithmetic of CpuTrackEvaluator / WorldTrack in float and relative to the
// plan's origin q_start: M(p) - q_start + h10(u_k) * correction.

layout(std430, set = 0, binding = CT_EVAL_BINDING_CANONICAL) readonly buffer Canonical {
  vec4 canonicalPositions[];
};
layout(std430, set = 0, binding = CT_EVAL_BINDING_START_TANGENTS) readonly buffer StartTangents {
  vec4 startTangents[];
};
layout(std430, set = 0, binding = CT_EVAL_BINDING_STEPS) readonly buffer Steps {
  TrackEvaluationStep stepData[];
};
layout(std430, set = 0, binding = CT_EVAL_BINDING_PLAN) readonly buffer Plan {
  TrackPlanParameters plan;
};

vec3 planAxisZ() { return vec3(plan.axisZX, plan.axisZY, plan.axisZZ); }
vec3 planUnitX() { return vec3(plan.unitXX, plan.unitXY, plan.unitXZ); }
vec3 planUnitY() { return vec3(plan.unitYX, plan.unitYY, plan.unitYZ); }

// AnimationTransform::toWorld less the origin; the signs of xSign and ySign pick the
// half-axes (the point's own coordinates, or a tangent's at the origin).
vec3 linearPart(vec3 p, float xSign, float ySign) {
  const float extentX = xSign >= 0.0 ? plan.extentPlusX : plan.extentMinusX;
  const float extentY = ySign >= 0.0 ? plan.extentPlusY : plan.extentMinusY;
  return p.z * planAxisZ() + (p.x * extentX) * planUnitX() + (p.y * extentY) * planUnitY();
}

// The C1 swap of WorldTrack: h * v_played - T, T the world start tangent as sampled;
// zero under penalty continuity.
vec3 startTangentCorrection(uint track) {
  if ((plan.flags & CT_EVAL_FLAG_REPLACE_START_VELOCITY) == 0u) return vec3(0.0);
  const vec3 d = startTangents[track].xyz;
  return vec3(plan.playedTangentX, plan.playedTangentY, plan.playedTangentZ) -
         linearPart(d, d.x, d.y);
}

// The camera point of a track at step k (0..steps), relative to q_start.
vec3 cameraOffset(uint track, uint k, vec3 correction) {
  const vec3 p = canonicalPositions[track * (plan.steps + 1u) + k].xyz;
  return linearPart(p, p.x, p.y) + stepData[k].startTangentWeight * correction;
}
