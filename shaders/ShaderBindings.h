/* SPDX-License-Identifier: MIT */
// Binding numbers, push-constant layouts and shared constants of every shader, included
// by the GLSL sources (GL_GOOGLE_include_directive) and by the C++ host code, so the two
// sides cannot drift apart. Only scalar 32-bit members in push-constant structs: their
// layout is then the same under std430 and in C++.
#ifndef CINETRACK_SHADER_BINDINGS_H
#define CINETRACK_SHADER_BINDINGS_H

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
#define CT_SHADER_UINT uint32_t
#define CT_SHADER_FLOAT float
namespace cinetrack::shader {
#else
#define CT_SHADER_UINT uint
#define CT_SHADER_FLOAT float
#endif

// ---- Ray classification (classify.rgen) ---------------------------------------------

// The values of cinetrack::RayClass (sdk/ray/RayTypes.h), one 32-bit word per ray.
#define CT_RAY_CLASS_VISIBLE 0
#define CT_RAY_CLASS_OCCLUDED 1
#define CT_RAY_CLASS_COLLIDED 2
// The ray guard's bound (sdk/ray/GuardedRaySnapshot.h, kMaxRayCoordinate): a ray with an
// end beyond it, or not a number, is not traced and reads collided.
#define CT_MAX_RAY_COORDINATE 1.0e8

// The tie rule's window, metres along the ray (surface_ties.glsl): kSurfaceTieEpsilon of
// sdk/ray/SurfaceTies.h, which the host code checks it against.
#define CT_SURFACE_TIE_EPSILON 1e-4

// The top-level structure of a snapshot (backends/vulkan_rt/VulkanStaticOccluders.h):
// the static occluders under CT_TLAS_MASK_STATIC, their tie-free parts opaque
// (sdk/ray/TieFreeTriangles.h) and the rest forced non-opaque, and every moving instance
// forced non-opaque under CT_TLAS_MASK_MOVING. A tie-free part's custom index (24 bits)
// is where its primitives' edge heights start, in triangles.
#define CT_TLAS_MASK_STATIC 0x01u
#define CT_TLAS_MASK_MOVING 0x02u
// kTieFreeEdgeBand (sdk/ray/TieFreeTriangles.h), metres: behind a front face this near
// to the edges of its tie-free triangle the window is traced again among the static ones.
#define CT_TIE_FREE_EDGE_BAND 2e-4

// Descriptor set 0 of the classification pipeline.
#define CT_CLASSIFY_BINDING_TLAS 0     // accelerationStructureEXT
#define CT_CLASSIFY_BINDING_RAYS 1     // readonly float[6 * rayCount]: origin xyz, target xyz
#define CT_CLASSIFY_BINDING_CLASSES 2  // writeonly uint[rayCount]
// readonly float[3 * tie-free triangles]: per primitive of each tie-free part, from its
// offset on, the height of each corner over the opposite edge (sdk/ray/StaticTriangles.h).
#define CT_CLASSIFY_BINDING_TIE_FREE_EDGES 3
// readonly float[6 * boxes]: world boxes (lo xyz, hi xyz) that hold every moving
// occluder's surface grown by more than the tie epsilon; a tie window behind a tie-free
// hit outside all of them holds no moving face.
#define CT_CLASSIFY_BINDING_MOVER_BOUNDS 4

// Floats per ray in the rays buffer: the layout of cinetrack::RayQuery. A vec4 layout
// would not fit the 128 MiB storage-buffer limit of some drivers at useful batch sizes.
#define CT_FLOATS_PER_RAY 6

// The launch is 2D (launchWidth x height) to stay within per-dimension limits; the ray
// of an invocation is y * launchWidth + x, and invocations past rayCount do nothing.
struct ClassifyPushConstants {
  CT_SHADER_UINT rayCount;
  CT_SHADER_UINT launchWidth;
  CT_SHADER_FLOAT epsilon;  // the ray stops this short of its target
  CT_SHADER_UINT reserved;
};

#ifdef __cplusplus
static_assert(sizeof(ClassifyPushConstants) == 16, "push constants must match the GLSL layout");
}  // namespace cinetrack::shader
#endif

// ==== Track evaluation (evaluate_tracks.rgen, track_costs.comp) =========================
// Owned by backends/vulkan_rt/VulkanTrackEvaluator; appended as its own section. Both
// pipelines share one descriptor set layout. Everything is float (no device feature
// beyond ray tracing is needed); camera points are computed relative to the plan's
// origin q_start, so their error is that of a few metres, not of world coordinates.

#ifdef __cplusplus
namespace cinetrack::shader {
#endif

// Uploaded once per track set.
#define CT_EVAL_BINDING_TLAS 0       // accelerationStructureEXT
#define CT_EVAL_BINDING_CANONICAL 1  // vec4[tracks * (steps + 1)]: canonical p(u_k), k = 0..steps
#define CT_EVAL_BINDING_START_TANGENTS 2  // vec4[2 * tracks]: canonical start tangent, curvature
#define CT_EVAL_BINDING_BINS 3            // ivec2[tracks * steps]: flat x, y bin of k >= 1, or -1
// Uploaded per plan.
#define CT_EVAL_BINDING_STEPS 4    // TrackEvaluationStep[steps + 1]
#define CT_EVAL_BINDING_TARGETS 5  // float[3 * steps * N]: world ray targets, k = 1..steps
#define CT_EVAL_BINDING_PLAN 6     // TrackPlanParameters
// Written by the shaders.
#define CT_EVAL_BINDING_TEXTURE 7     // uint[tracks * steps]: occluded | collided << 8 | crossed
#define CT_EVAL_BINDING_COSTS 8       // float[CT_EVAL_COSTS_PER_TRACK * tracks]
#define CT_EVAL_BINDING_HISTOGRAMS 9  // uint[CT_EVAL_HISTOGRAM_WORDS], zeroed per plan
// The scene's, as CT_CLASSIFY_BINDING_TIE_FREE_EDGES and CT_CLASSIFY_BINDING_MOVER_BOUNDS.
#define CT_EVAL_BINDING_TIE_FREE_EDGES 10
#define CT_EVAL_BINDING_MOVER_BOUNDS 11
#define CT_EVAL_BINDING_COUNT 12

// A texel packs the step's occluded target rays in bits 0-7 and its collided ones in bits
// 8-15: each count is at most the request's target samples, CT_EVAL_MAX_TARGET_SAMPLES
// at most (kMaxTargetSamples, sdk/evaluator/EvaluationRequest.h, checked by the host code).
#define CT_EVAL_MAX_TARGET_SAMPLES 255
#define CT_EVAL_TEXEL_COUNT_MASK 0xFFu
#define CT_EVAL_TEXEL_COLLIDED_SHIFT 8u
// The texel bit set when the step's sweep ray (camera point k - 1 to k) hit a surface,
// or when its inside probe (camera point k straight up, sdk/ray/InsideProbe.h) read
// Collided: the camera is inside a closed mesh.
#define CT_EVAL_TEXEL_CROSSED (1u << 16)
// Bits 17-24: with a histogram stride above 1, how many of the step's histogram rays
// (cinetrack::EvaluationRequest::isHistogramRay) are occluded or collided.
#define CT_EVAL_TEXEL_HISTOGRAM_FAILS_SHIFT 17u
// How far above the camera point an inside probe ends at least, metres: the value of
// cinetrack::kInsideProbeClearanceM (checked by the evaluator's host code).
#define CT_EVAL_PROBE_CLEARANCE 1.0
// Its lean off the vertical per metre of rise (sdk/ray/InsideProbe.h, kInsideProbeLean*).
#define CT_EVAL_PROBE_LEAN_X 0.0137
#define CT_EVAL_PROBE_LEAN_Z 0.0219
// Clearance rays per (track, step) when the plan's cameraRadius is above 0: to the face
// centres and corners of the cube of half-size cameraRadius; any hit sets
// CT_EVAL_TEXEL_CROSSED (cinetrack::kClearanceRays, sdk/ray/CameraClearance.h).
#define CT_EVAL_CLEARANCE_RAYS 14

// Per track in the costs buffer: the unweighted time integrals of occlusion, collision,
// distance range, view angle and distance change, then 1 when some camera point came
// within CT_EVAL_DISTANCE_RANGE_MARGIN of a distance-range bound (the host then
// recomputes that track's distance-range integral in double, as the CPU does), then 1
// when some camera point came within the same margin of the near-target distance (the
// host then recomputes that track's occlusion integral from its texels in double).
#define CT_EVAL_COSTS_PER_TRACK 7
#define CT_EVAL_COST_OCCLUSION 0
#define CT_EVAL_COST_COLLISION 1
#define CT_EVAL_COST_DISTANCE_RANGE 2
#define CT_EVAL_COST_VIEW_ANGLE 3
#define CT_EVAL_COST_DISTANCE_CHANGE 4
#define CT_EVAL_COST_DISTANCE_RANGE_AMBIGUOUS 5
#define CT_EVAL_COST_NEAR_TARGET_AMBIGUOUS 6
#define CT_EVAL_DISTANCE_RANGE_MARGIN 1e-4
// The histogram buffer: fail[4 * R], success[4 * R] at fixed offsets for the largest R,
// then the plan's occluded and collided target-ray counts and its crossed steps.
#define CT_EVAL_MAX_HISTOGRAM_BINS 256  // 4 half-axes * kMaxHistogramResolution
#define CT_EVAL_HISTOGRAM_SUCCESS_OFFSET CT_EVAL_MAX_HISTOGRAM_BINS
#define CT_EVAL_OCCLUDED_COUNT_OFFSET (2 * CT_EVAL_MAX_HISTOGRAM_BINS)
#define CT_EVAL_COLLIDED_COUNT_OFFSET (2 * CT_EVAL_MAX_HISTOGRAM_BINS + 1)
#define CT_EVAL_CROSSED_COUNT_OFFSET (2 * CT_EVAL_MAX_HISTOGRAM_BINS + 2)
#define CT_EVAL_HISTOGRAM_WORDS (2 * CT_EVAL_MAX_HISTOGRAM_BINS + 3)

#define CT_EVAL_FLAG_START_CONTINUITY 1u  // C1 or blend: candidates start with the played velocity
#define CT_EVAL_FLAG_SWEPT_COLLISION 2u   // one sweep ray per track and step, after the target rays
#define CT_EVAL_FLAG_MATCH_START_ACCELERATION 4u  // blend: and with the played acceleration
#define CT_EVAL_COSTS_WORKGROUP_SIZE 64

// One time step k = 0..steps. Scalars only: the same layout in std430 and C++.
struct TrackEvaluationStep {
  CT_SHADER_FLOAT centreX, centreY, centreZ;  // sphere centre - q_start
  CT_SHADER_FLOAT weightDt;                   // weight(t_k) * dt (0 at k = 0)
  CT_SHADER_FLOAT velocityWeight;             // w_v(u_k) of StartContinuity.h
  CT_SHADER_FLOAT accelerationWeight;         // w_a(u_k)
  CT_SHADER_FLOAT reserved1, reserved2;
};

struct TrackPlanParameters {
  CT_SHADER_FLOAT originX, originY, originZ, rayEpsilon;  // q_start in world; tfar rule
  CT_SHADER_FLOAT axisZX, axisZY, axisZZ, distanceMin;
  CT_SHADER_FLOAT unitXX, unitXY, unitXZ, distanceMax;
  CT_SHADER_FLOAT unitYX, unitYY, unitYZ, distanceChangeLambda;
  // baseLength * scale of each half-axis: +x, -x, +y, -y.
  CT_SHADER_FLOAT extentPlusX, extentMinusX, extentPlusY, extentMinusY;
  // h * v_played (C1 and blend), and 1 / N.
  CT_SHADER_FLOAT playedTangentX, playedTangentY, playedTangentZ, inverseSamples;
  // h^2 * a_played (blend), and the world Y where the inside probes end: above the
  // scene and every motion slice of the plan (insideProbeTopY).
  CT_SHADER_FLOAT playedCurvatureX, playedCurvatureY, playedCurvatureZ, probeTopY;
  CT_SHADER_UINT trackCount, steps, samples, flags;  // flags: CT_EVAL_FLAG_*
  // The camera's radius, metres: 0 casts no clearance ray and leaves the sweeps' ends.
  // Nearer the sphere's centre than nearTarget metres a camera point sees none of the
  // target (cinetrack::TrackCostAccumulator::occlusionCount). distanceRangeRamp: metres
  // beyond a bound of the distance range to its full cost (cinetrack::distanceRangeCost).
  // The histograms count target ray s of step k where (k + s) % histogramStride == 0
  // (cinetrack::EvaluationRequest::isHistogramRay and answeredHistogramStride), 1 or more.
  CT_SHADER_FLOAT cameraRadius, nearTarget, distanceRangeRamp;
  CT_SHADER_UINT histogramStride;
};

// One ray-generation invocation per ray of one run of steps, stepFirst .. stepFirst +
// stepCount - 1 (1-based), all traced against the one scene (or motion slice) bound for
// the run; without slices the run is every step. Within a run the target rays come
// first, numbered track-major: ray = (track * stepCount + k - stepFirst) * N + sample,
// below tracks * stepCount * N. With CT_EVAL_FLAG_SWEPT_COLLISION the run's sweep rays
// follow: ray = tracks * stepCount * N + track * stepCount + k - stepFirst. The run's
// inside probes follow, one per (track, step) in the same order, after the sweeps
// where there are any. With a camera radius the run's clearance rays come last,
// CT_EVAL_CLEARANCE_RAYS per (track, step) in the same order. A launch is a
// 2D grid (each dimension within the device's limits) over the run's rays firstRay ..
// firstRay + rayCount - 1: ray = firstRay + y * launchWidth + x.
struct TrackEvaluationPushConstants {
  CT_SHADER_UINT firstRay;
  CT_SHADER_UINT rayCount;
  CT_SHADER_UINT launchWidth;
  CT_SHADER_UINT stepFirst;
  CT_SHADER_UINT stepCount;
  CT_SHADER_UINT reserved0, reserved1, reserved2;
};

#ifdef __cplusplus
static_assert(sizeof(TrackEvaluationStep) == 32, "TrackEvaluationStep must match std430");
static_assert(sizeof(TrackPlanParameters) == 36 * 4, "TrackPlanParameters must match std430");
static_assert(offsetof(TrackPlanParameters, probeTopY) == 27 * 4,
              "TrackPlanParameters::probeTopY must match std430");
static_assert(sizeof(TrackEvaluationPushConstants) == 32,
              "push constants must match the GLSL layout");
}  // namespace cinetrack::shader
#endif

#endif  // CINETRACK_SHADER_BINDINGS_H
