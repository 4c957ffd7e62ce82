/* SPDX-License-Identifier: MIT */
#pragma once
// The vocabulary shared by every ray backend: a ray runs from a camera point to a point
// on the target, and its class says what stood in between (docs/DESIGN.md#rays).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "sdk/math/Types.h"

namespace cinetrack {

enum class RayClass : uint8_t {
  Visible = 0,   // nothing hit before target - epsilon
  Occluded = 1,  // first hit is a front face: something stands between camera and target
  Collided = 2,  // first hit is a back face: the camera is inside a closed mesh
};

// World-space ray from origin to target, in float as the acceleration structures are.
// Plain layout (24 bytes) so batches can be handed to any backend or across the C ABI.
struct RayQuery {
  float origin[3];
  float target[3];

  // The ray from a to b, each end rounded to float by roundToFloat.
  static RayQuery between(const Vec3& a, const Vec3& b);
};

// A point rounded to float: the one conversion every ray end goes through, so that every
// evaluator and check traces the same bits.
inline void roundToFloat(const Vec3& p, float* out) {
  out[0] = static_cast<float>(p.x());
  out[1] = static_cast<float>(p.y());
  out[2] = static_cast<float>(p.z());
}

inline RayQuery RayQuery::between(const Vec3& a, const Vec3& b) {
  RayQuery q;
  roundToFloat(a, q.origin);
  roundToFloat(b, q.target);
  return q;
}
static_assert(sizeof(RayQuery) == 24, "RayQuery must stay a packed array of six floats");

using MeshId = uint32_t;
using InstanceId = uint32_t;
constexpr uint32_t kInvalidId = 0;

// Instance flags, the same bit values as the C ABI's CT_INSTANCE_*.
enum InstanceFlag : uint32_t {
  kInstanceDynamic = 1u << 0,      // moves often: kept out of the static structure
  kInstanceNotOccluder = 1u << 1,  // mirrored but never hit by any ray (e.g. the target)
};
constexpr uint32_t kKnownInstanceFlags = kInstanceDynamic | kInstanceNotOccluder;

// Triangle soup of one mesh: xyz per vertex, three indices per triangle, counter-
// clockwise seen from outside. Shared, immutable once added.
struct MeshData {
  std::vector<float> positions;
  std::vector<uint32_t> indices;

  size_t vertexCount() const { return positions.size() / 3; }
  size_t triangleCount() const { return indices.size() / 3; }
};
using MeshDataPtr = std::shared_ptr<const MeshData>;

// Motion slices (Scene::motionSlices, EvaluationRequest::motionSlices): the committed
// scene with its moving instances carried on every kMotionSliceS seconds, kMotionSlices
// of them (1.5 s); evaluators trace at most kMaxMotionSlices in one request.
constexpr double kMotionSliceS = 0.125;
constexpr int kMotionSlices = 12;
constexpr int kMaxMotionSlices = 16;
static_assert(kMotionSlices <= kMaxMotionSlices, "every evaluator must trace the scene's slices");

}  // namespace cinetrack
