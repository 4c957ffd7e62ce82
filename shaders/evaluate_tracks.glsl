// SPDX-License-Identifier: MIT
// What the track-evaluation ray-generation and cost shaders share: the per-set and
// per-plan inputs (ShaderBindings.h, "Track evaluation") and a track's camera point at a
// step, the arithmetic of CpuTrackEvaluator / WorldTrack in float and relative to the
// plan's origin q_start: M(p) - q_start + w_v(u_k) * c_v + w_a(u_k) * c_a
// (sdk/evaluator/StartContinuity.h).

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

// A track's continuity corrections: c_v = h * v_played - T and c_a = h^2 * a_played - A,
// T and A the world start tangent and curvature as sampled; zero where the flags say so.
struct StartCorrections {
  vec3 velocity;
  vec3 acceleration;
};

// AnimationTransform::curvatureToWorld's choice of side on the axis: the tangent's sign,
// or where the tangent lies on the axis too, the curvature's.
float curvatureSide(float tangent, float curvature) {
  return abs(tangent) >= 1e-6 ? tangent : curvature;
}

StartCorrections startCorrections(uint track) {
  StartCorrections c;
  c.velocity = vec3(0.0);
  c.acceleration = vec3(0.0);
  if ((plan.flags & CT_EVAL_FLAG_START_CONTINUITY) == 0u) return c;
  const vec3 d = startTangents[2u * track].xyz;
  c.velocity = vec3(plan.playedTangentX, plan.playedTangentY, plan.playedTangentZ) -
               linearPart(d, d.x, d.y);
  if ((plan.flags & CT_EVAL_FLAG_MATCH_START_ACCELERATION) != 0u) {
    const vec3 a = startTangents[2u * track + 1u].xyz;
    c.acceleration = vec3(plan.playedCurvatureX, plan.playedCurvatureY, plan.playedCurvatureZ) -
                     linearPart(a, curvatureSide(d.x, a.x), curvatureSide(d.y, a.y));
  }
  return c;
}

// The camera point of a track at step k (0..steps), relative to q_start.
vec3 cameraOffset(uint track, uint k, StartCorrections c) {
  const vec3 p = canonicalPositions[track * (plan.steps + 1u) + k].xyz;
  return linearPart(p, p.x, p.y) + stepData[k].velocityWeight * c.velocity +
         stepData[k].accelerationWeight * c.acceleration;
}
