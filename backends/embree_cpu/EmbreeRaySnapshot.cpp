// SPDX-License-Identifier: MIT
#include "backends/embree_cpu/EmbreeRaySnapshot.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "sdk/ray/StaticTriangles.h"
#include "sdk/ray/SurfaceTies.h"

namespace cinetrack {
namespace {

// Embree reports a triangle's geometric normal as +cross(v1 - v0, v2 - v0) (in the object
// space of the hit instance). The unit test EmbreeProbe.GeometricNormalIsCrossOfEdges
// pins this down, so a change in Embree fails a test instead of swapping every class.
constexpr float kEmbreeNormalSign = 1.0f;

constexpr size_t kPacketWidth = 16;
// Packets per TBB task: 1024 rays, large enough that scheduling costs nothing next to
// tracing, small enough that 2 cores balance on the planner's batches.
constexpr size_t kPacketsPerTask = 64;

// The segment a ray traces: unit direction, from tnear = kSurfaceTieEpsilon (a camera
// that close to a surface is on it, sdk/ray/SurfaceTies.h) to tfar = distance - epsilon.
// False when nothing can be hit (target within epsilon + kSurfaceTieEpsilon, or numbers
// that are not finite).
struct Segment {
  float dir[3];
  float tfar;
};
inline bool segmentOf(const RayQuery& ray, float epsilon, Segment& s) {
  const float dx = ray.target[0] - ray.origin[0];
  const float dy = ray.target[1] - ray.origin[1];
  const float dz = ray.target[2] - ray.origin[2];
  const float length = std::sqrt(dx * dx + dy * dy + dz * dz);
  s.tfar = length - epsilon;
  if (!(s.tfar > kSurfaceTieEpsilon) || !std::isfinite(s.tfar)) return false;
  const float inv = 1.0f / length;
  s.dir[0] = dx * inv;
  s.dir[1] = dy * inv;
  s.dir[2] = dz * inv;
  return true;
}

// Every query's context: per ray (by its id, the packet lane) the nearest front and back
// face the query has met, which the filter lowers. The Embree context comes first: it is
// what Embree hands the filter.
struct TieRuleContext {
  RTCIntersectContext base;
  float nearestFront[kPacketWidth];
  float nearestBack[kPacketWidth];

  void reset(size_t lanes) {
    std::fill(nearestFront, nearestFront + lanes, std::numeric_limits<float>::infinity());
    std::fill(nearestBack, nearestBack + lanes, std::numeric_limits<float>::infinity());
  }
};

// Records a hit at distance t as the ray's nearest front face (alongNormal < 0, the
// direction against Embree's geometric normal) or back face so far, and returns where the
// ray can be cut: the nearest back face (a front face behind it cannot come first) or
// the tie window behind the nearest front face (a back face behind that cannot tie),
// whichever is nearer.
inline float recordFace(float t, float alongNormal, float& nearestFront, float& nearestBack) {
  float& nearest = alongNormal < 0.0f ? nearestFront : nearestBack;
  nearest = std::min(nearest, t);
  return std::min(nearestBack, nearestFront + kSurfaceTieEpsilon);
}

}  // namespace

// The tie rule (sdk/ray/SurfaceTies.h) in one traversal. The filter records each
// candidate's distance as the ray's nearest front or back face so far and accepts it
// with the ray cut to where nothing further can change the class: the nearest back face
// (a front face behind it cannot come first) or the tie window behind the nearest front
// face (a back face behind that cannot tie), whichever is nearer. The class then follows
// from the two distances alone. Embree hands the filter the ray in the space of the
// geometry it hit (an instance's object space inside an instance, where Ng is too), so
// the facing test needs no transform: it is the physical facing. The candidate's distance
// is the ray's tfar, and a filter may set tfar for the rest of the query. It is the
// intersection filter of every geometry but the tie-free static triangles'.
void applyTieRule(const RTCFilterFunctionNArguments* args) {
  auto* context = reinterpret_cast<TieRuleContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const float alongNormal =
        kEmbreeNormalSign *
        (RTCHitN_Ng_x(args->hit, args->N, i) * RTCRayN_dir_x(args->ray, args->N, i) +
         RTCHitN_Ng_y(args->hit, args->N, i) * RTCRayN_dir_y(args->ray, args->N, i) +
         RTCHitN_Ng_z(args->hit, args->N, i) * RTCRayN_dir_z(args->ray, args->N, i));
    const unsigned id = RTCRayN_id(args->ray, args->N, i);
    float& tfar = RTCRayN_tfar(args->ray, args->N, i);
    tfar = recordFace(tfar, alongNormal, context->nearestFront[id], context->nearestBack[id]);
  }
}

void* filteredGeometryMarker() {
  static int marker = 0;
  return &marker;
}

namespace {

// The context filter of a second look at a hit near a tie-free triangle's edges: the tie
// rule for the geometries without a filter of their own.
void applyTieRuleToUnfiltered(const RTCFilterFunctionNArguments* args) {
  if (args->geometryUserPtr == filteredGeometryMarker()) return;
  applyTieRule(args);
}

// A hit on a tie-free static triangle (sdk/ray/TieFreeTriangles.h) joins the nearest
// faces, and the ray is cut as the filter cuts it: the dynamic instances' pass still sees
// the whole tie window behind it (tie-free is a property among static triangles only). ng
// is Embree's geometric normal, in world space there. True for a front face.
inline bool foldTieFreeHit(float t, const float ng[3], const float dir[3], float& nearestFront,
                           float& nearestBack, float& tfar) {
  const float alongNormal = kEmbreeNormalSign * (ng[0] * dir[0] + ng[1] * dir[1] + ng[2] * dir[2]);
  tfar = recordFace(t, alongNormal, nearestFront, nearestBack);
  return alongNormal < 0.0f;
}

// The class of a ray from its nearest front and back faces (infinite where none).
inline RayClass classByTieRule(float nearestFront, float nearestBack) {
  const float none = std::numeric_limits<float>::infinity();
  if (nearestBack < none && nearestBack <= nearestFront + kSurfaceTieEpsilon)
    return RayClass::Collided;
  return nearestFront < none ? RayClass::Occluded : RayClass::Visible;
}

class EmbreeRaySnapshot final : public RaySnapshot {
 public:
  EmbreeRaySnapshot(std::shared_ptr<EmbreeDevice> device, StaticScenesPtr staticScenes,
                    SharedScene dynamicScene, std::vector<SharedScene> instancedScenes,
                    EmbreeTraceMode mode)
      : device_(std::move(device)),
        instancedScenes_(std::move(instancedScenes)),
        static_(std::move(staticScenes)),
        dynamicScene_(std::move(dynamicScene)),
        mode_(mode) {}

  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override {
    trace(rays, count, epsilon, classes, /*mayFork=*/true);
  }

  void classifyOnCallingThread(const RayQuery* rays, size_t count, float epsilon,
                               RayClass* classes) const override {
    trace(rays, count, epsilon, classes, /*mayFork=*/false);
  }

 private:
  void trace(const RayQuery* rays, size_t count, float epsilon, RayClass* classes,
             bool mayFork) const {
    if (count == 0) return;
    if (!static_ && !dynamicScene_) {  // nothing that occludes: skip Embree entirely
      std::fill(classes, classes + count, RayClass::Visible);
      return;
    }
    const size_t units =
        mode_ == EmbreeTraceMode::SingleRays ? count : (count + kPacketWidth - 1) / kPacketWidth;
    const size_t unitsPerTask =
        mode_ == EmbreeTraceMode::SingleRays ? kPacketsPerTask * kPacketWidth : kPacketsPerTask;
    auto traceUnits = [&](size_t first, size_t last) {
      RTCIntersectContext context;
      rtcInitIntersectContext(&context);
      context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
      switch (mode_) {
        case EmbreeTraceMode::Packets16:
          for (size_t p = first; p < last; ++p)
            tracePacket(rays, count, p * kPacketWidth, epsilon, classes, context);
          break;
        case EmbreeTraceMode::SingleRays:
          for (size_t i = first; i < last; ++i) traceSingle(rays[i], epsilon, classes[i], context);
          break;
      }
    };
    if (!mayFork || units <= unitsPerTask || device_->threadCount() == 1) {
      traceUnits(0, units);
      return;
    }
    const uint32_t tasks = static_cast<uint32_t>((units + unitsPerTask - 1) / unitsPerTask);
    device_->pool().parallelFor(tasks, [&](uint32_t task) {
      traceUnits(task * unitsPerTask, std::min(units, (task + 1) * unitsPerTask));
    });
  }

  // Fills lanes [0, 16) from rays[first, first + 16); lanes past the batch or with nothing
  // to trace are switched off in the validity mask.
  static void loadPacket(const RayQuery* rays, size_t count, size_t first, float epsilon,
                         RayClass* classes, RTCRay16& packet, int* valid) {
    for (size_t lane = 0; lane < kPacketWidth; ++lane) {
      const size_t i = first + lane;
      Segment s;
      const bool active = i < count && segmentOf(rays[i], epsilon, s);
      if (i < count && !active) classes[i] = RayClass::Visible;
      valid[lane] = active ? -1 : 0;
      // Inactive lanes still get finite values: Embree loads whole vectors.
      packet.org_x[lane] = active ? rays[i].origin[0] : 0.0f;
      packet.org_y[lane] = active ? rays[i].origin[1] : 0.0f;
      packet.org_z[lane] = active ? rays[i].origin[2] : 0.0f;
      packet.dir_x[lane] = active ? s.dir[0] : 0.0f;
      packet.dir_y[lane] = active ? s.dir[1] : 0.0f;
      packet.dir_z[lane] = active ? s.dir[2] : 1.0f;
      packet.tnear[lane] = kSurfaceTieEpsilon;
      packet.tfar[lane] = active ? s.tfar : -1.0f;
      packet.time[lane] = 0.0f;
      packet.mask[lane] = ~0u;
      packet.id[lane] = static_cast<unsigned>(lane);
      packet.flags[lane] = 0;
    }
  }

  void tracePacket(const RayQuery* rays, size_t count, size_t first, float epsilon,
                   RayClass* classes, RTCIntersectContext& context) const {
    alignas(64) int valid[kPacketWidth];
    RTCRayHit16 packet;
    loadPacket(rays, count, first, epsilon, classes, packet.ray, valid);
    for (size_t lane = 0; lane < kPacketWidth; ++lane) {
      packet.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
      packet.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
    }
    TieRuleContext tieContext;
    tieContext.base = context;
    tieContext.base.filter = nullptr;
    tieContext.reset(kPacketWidth);
    if (static_) traceStaticPacket(valid, packet, tieContext);
    // The dynamic pass continues the same rays: the static passes' cut shortens tfar for
    // it, and the nearest faces accumulate over both.
    if (dynamicScene_) rtcIntersect16(valid, dynamicScene_.get(), &tieContext.base, &packet);
    for (size_t lane = 0; lane < kPacketWidth; ++lane) {
      if (!valid[lane]) continue;
      classes[first + lane] =
          classByTieRule(tieContext.nearestFront[lane], tieContext.nearestBack[lane]);
    }
  }

  // The static pass of a packet. A hit committed on a tie-free triangle joins the nearest
  // faces. A front face hit near its triangle's edges may tie with a face the commit cut
  // off (a ray clipping a box's edge leaves through the next face within the epsilon), so
  // the tie window behind it is traced again with the filter on every triangle.
  void traceStaticPacket(const int* valid, RTCRayHit16& packet, TieRuleContext& tieContext) const {
    const StaticScenes& scenes = *static_;
    rtcIntersect16(valid, scenes.scene.get(), &tieContext.base, &packet);
    alignas(64) int window[kPacketWidth];
    bool anyWindow = false;
    for (size_t lane = 0; lane < kPacketWidth; ++lane) {
      window[lane] = 0;
      if (!valid[lane] || packet.hit.geomID[lane] != kTieFreeGeometry) continue;
      const float t = packet.ray.tfar[lane];
      const float ng[3] = {packet.hit.Ng_x[lane], packet.hit.Ng_y[lane], packet.hit.Ng_z[lane]};
      const float dir[3] = {packet.ray.dir_x[lane], packet.ray.dir_y[lane], packet.ray.dir_z[lane]};
      const bool front = foldTieFreeHit(t, ng, dir, tieContext.nearestFront[lane],
                                        tieContext.nearestBack[lane], packet.ray.tfar[lane]);
      if (front &&
          scenes.nearEdge(packet.hit.primID[lane], packet.hit.u[lane], packet.hit.v[lane])) {
        window[lane] = -1;
        anyWindow = true;
        packet.ray.tnear[lane] = t;
      }
    }
    if (!anyWindow) return;
    tieContext.base.filter = &applyTieRuleToUnfiltered;
    rtcIntersect16(window, scenes.scene.get(), &tieContext.base, &packet);
    tieContext.base.filter = nullptr;
    for (size_t lane = 0; lane < kPacketWidth; ++lane)
      if (window[lane]) packet.ray.tnear[lane] = kSurfaceTieEpsilon;
  }

  // As traceStaticPacket, for one ray.
  void traceStaticSingle(RTCRayHit& rayHit, TieRuleContext& tieContext) const {
    const StaticScenes& scenes = *static_;
    rtcIntersect1(scenes.scene.get(), &tieContext.base, &rayHit);
    if (rayHit.hit.geomID != kTieFreeGeometry) return;
    const float t = rayHit.ray.tfar;
    const float ng[3] = {rayHit.hit.Ng_x, rayHit.hit.Ng_y, rayHit.hit.Ng_z};
    const float dir[3] = {rayHit.ray.dir_x, rayHit.ray.dir_y, rayHit.ray.dir_z};
    const bool front = foldTieFreeHit(t, ng, dir, tieContext.nearestFront[0],
                                      tieContext.nearestBack[0], rayHit.ray.tfar);
    if (!front || !scenes.nearEdge(rayHit.hit.primID, rayHit.hit.u, rayHit.hit.v)) return;
    rayHit.ray.tnear = t;
    tieContext.base.filter = &applyTieRuleToUnfiltered;
    rtcIntersect1(scenes.scene.get(), &tieContext.base, &rayHit);
    tieContext.base.filter = nullptr;
    rayHit.ray.tnear = kSurfaceTieEpsilon;
  }

  void traceSingle(const RayQuery& ray, float epsilon, RayClass& out,
                   RTCIntersectContext& context) const {
    Segment s;
    if (!segmentOf(ray, epsilon, s)) {
      out = RayClass::Visible;
      return;
    }
    RTCRayHit rayHit;
    rayHit.ray.org_x = ray.origin[0];
    rayHit.ray.org_y = ray.origin[1];
    rayHit.ray.org_z = ray.origin[2];
    rayHit.ray.dir_x = s.dir[0];
    rayHit.ray.dir_y = s.dir[1];
    rayHit.ray.dir_z = s.dir[2];
    rayHit.ray.tnear = kSurfaceTieEpsilon;
    rayHit.ray.tfar = s.tfar;
    rayHit.ray.time = 0.0f;
    rayHit.ray.mask = ~0u;
    rayHit.ray.id = 0;
    rayHit.ray.flags = 0;
    rayHit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayHit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    TieRuleContext tieContext;
    tieContext.base = context;
    tieContext.base.filter = nullptr;
    tieContext.reset(1);
    if (static_) traceStaticSingle(rayHit, tieContext);
    if (dynamicScene_) rtcIntersect1(dynamicScene_.get(), &tieContext.base, &rayHit);
    out = classByTieRule(tieContext.nearestFront[0], tieContext.nearestBack[0]);
  }

  // Declaration order is release order in reverse: the traced scenes go first, then the
  // mesh scenes the top scene instances, then (possibly) the device.
  std::shared_ptr<EmbreeDevice> device_;
  std::vector<SharedScene> instancedScenes_;
  // Traced in order: the static scene, then the top scene of dynamic instances; either
  // may be missing, both missing means nothing occludes.
  StaticScenesPtr static_;
  SharedScene dynamicScene_;
  EmbreeTraceMode mode_;
};

}  // namespace

bool StaticScenes::nearEdge(unsigned primID, float u, float v) const {
  return withinTieFreeEdgeBand(&edgeHeights[3 * size_t{primID}], u, v);
}

RaySnapshotPtr makeEmbreeRaySnapshot(std::shared_ptr<EmbreeDevice> device,
                                     StaticScenesPtr staticScenes, SharedScene dynamicScene,
                                     std::vector<SharedScene> instanced, EmbreeTraceMode mode) {
  return std::make_shared<EmbreeRaySnapshot>(std::move(device), std::move(staticScenes),
                                             std::move(dynamicScene), std::move(instanced), mode);
}

}  // namespace cinetrack
