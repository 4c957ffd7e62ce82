// SPDX-License-Identifier: MIT
#include "backends/embree_cpu/EmbreeRayBackend.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "sdk/ray/SurfaceTies.h"
#include "sdk/threads/TbbWorkerPool.h"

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

struct SceneReleaser {
  void operator()(RTCSceneTy* scene) const noexcept {
    if (scene) rtcReleaseScene(scene);
  }
};
// Scenes are shared between the backend and every snapshot that traces them; the last
// owner releases the Embree reference.
using SharedScene = std::shared_ptr<RTCSceneTy>;
SharedScene adoptScene(RTCScene scene) {
  return SharedScene(scene, SceneReleaser{});
}

struct GeometryReleaser {
  void operator()(RTCGeometryTy* geometry) const noexcept {
    if (geometry) rtcReleaseGeometry(geometry);
  }
};
using OwnedGeometry = std::unique_ptr<RTCGeometryTy, GeometryReleaser>;

const char* embreeErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE:
      return "no error";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "unrecognised error";
}

// Owns the RTCDevice and holds the worker pool every build and trace runs on. Shared by the
// backend and all its snapshots, so it outlives the last scene anyone can still trace.
class EmbreeDevice {
 public:
  static Result<std::shared_ptr<EmbreeDevice>> create(WorkerPoolPtr pool) {
    RTCDevice device = rtcNewDevice("verbose=0");
    if (!device) {
      const RTCError code = rtcGetDeviceError(nullptr);
      return Status(StatusCode::BackendUnavailable,
                    std::string("embree: rtcNewDevice failed: ") + embreeErrorName(code));
    }
    return std::shared_ptr<EmbreeDevice>(new EmbreeDevice(device, std::move(pool)));
  }

  ~EmbreeDevice() { rtcReleaseDevice(device_); }
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice handle() const { return device_; }
  WorkerPool& pool() { return *pool_; }
  int threadCount() const { return pool_->concurrency(); }

  void setMemoryLimit(size_t bytes) { memoryLimit_.store(bytes); }

  // The first Embree error on this thread since the last call, as a Status naming the
  // operation; Ok when there was none. Clears the error.
  Status takeError(const std::string& during) {
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) return Status::ok();
    std::string detail;
    {
      std::lock_guard<std::mutex> lock(messageMutex_);
      detail.swap(lastMessage_);
    }
    // Only our memory monitor cancels operations, and it does so for lack of memory.
    const bool outOfMemory = code == RTC_ERROR_OUT_OF_MEMORY || code == RTC_ERROR_CANCELLED;
    std::string message = "embree: " + during + ": " + embreeErrorName(code);
    if (!detail.empty()) message += " (" + detail + ")";
    return {outOfMemory ? StatusCode::OutOfMemory : StatusCode::Internal, std::move(message)};
  }

 private:
  EmbreeDevice(RTCDevice device, WorkerPoolPtr pool) : device_(device), pool_(std::move(pool)) {
    rtcSetDeviceErrorFunction(device_, &EmbreeDevice::onError, this);
    rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeDevice::onMemory, this);
  }

  static void onError(void* self, RTCError, const char* message) {
    auto* device = static_cast<EmbreeDevice*>(self);
    std::lock_guard<std::mutex> lock(device->messageMutex_);
    if (device->lastMessage_.empty() && message) device->lastMessage_ = message;
  }

  static bool onMemory(void* self, ssize_t bytes, bool post) {
    auto* device = static_cast<EmbreeDevice*>(self);
    const size_t limit = device->memoryLimit_.load(std::memory_order_relaxed);
    if (bytes > 0 && !post && limit != 0 &&
        device->bytesInUse_.load(std::memory_order_relaxed) + bytes > static_cast<int64_t>(limit))
      return false;  // refused before allocating: must not be counted
    device->bytesInUse_.fetch_add(bytes, std::memory_order_relaxed);
    return true;
  }

  RTCDevice device_;
  WorkerPoolPtr pool_;
  std::mutex messageMutex_;
  std::string lastMessage_;
  std::atomic<size_t> memoryLimit_{0};
  std::atomic<int64_t> bytesInUse_{0};
};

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

// Every query's context: per ray (by its id, the packet lane) the nearest front face the
// query has met, which the filter lowers. The Embree context comes first: it is what
// Embree hands the filter.
struct TieRuleContext {
  RTCIntersectContext base;
  float nearestFront[kPacketWidth];
  float nearestBack[kPacketWidth];

  void reset(size_t lanes) {
    std::fill(nearestFront, nearestFront + lanes, std::numeric_limits<float>::infinity());
    std::fill(nearestBack, nearestBack + lanes, std::numeric_limits<float>::infinity());
  }
};

// The tie rule (sdk/ray/SurfaceTies.h) in one traversal. The filter records each
// candidate's distance as the ray's nearest front or back face so far and accepts it
// with the ray cut to where nothing further can change the class: the nearest back face
// (a front face behind it cannot come first) or the tie window behind the nearest front
// face (a back face behind that cannot tie), whichever is nearer. The class then follows
// from the two distances alone. Embree hands the filter the ray in the space of the
// geometry it hit (an instance's object space inside an instance, where Ng is too), so
// the facing test needs no transform: it is the physical facing. The candidate's distance
// is the ray's tfar, and a filter may set tfar for the rest of the query.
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
    float& nearest = alongNormal < 0.0f ? context->nearestFront[id] : context->nearestBack[id];
    nearest = std::min(nearest, tfar);
    tfar = std::min(context->nearestBack[id], context->nearestFront[id] + kSurfaceTieEpsilon);
  }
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
  EmbreeRaySnapshot(std::shared_ptr<EmbreeDevice> device, std::vector<SharedScene> passes,
                    std::vector<SharedScene> instancedScenes, EmbreeTraceMode mode)
      : device_(std::move(device)),
        instancedScenes_(std::move(instancedScenes)),
        passes_(std::move(passes)),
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
    if (passes_.empty()) {  // nothing that occludes: skip Embree entirely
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
    tieContext.base.filter = &applyTieRule;
    tieContext.reset(kPacketWidth);
    // The passes continue the same rays: a cut in one shortens tfar for the next, and the
    // nearest faces accumulate over them.
    for (const SharedScene& scene : passes_)
      rtcIntersect16(valid, scene.get(), &tieContext.base, &packet);
    for (size_t lane = 0; lane < kPacketWidth; ++lane) {
      if (!valid[lane]) continue;
      classes[first + lane] =
          classByTieRule(tieContext.nearestFront[lane], tieContext.nearestBack[lane]);
    }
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
    tieContext.base.filter = &applyTieRule;
    tieContext.reset(1);
    for (const SharedScene& scene : passes_) rtcIntersect1(scene.get(), &tieContext.base, &rayHit);
    out = classByTieRule(tieContext.nearestFront[0], tieContext.nearestBack[0]);
  }

  // Declaration order is release order in reverse: the traced scenes go first, then the
  // mesh scenes the top scene instances, then (possibly) the device.
  std::shared_ptr<EmbreeDevice> device_;
  std::vector<SharedScene> instancedScenes_;
  // Traced in order: the static scene, then the top scene of dynamic instances; either
  // may be missing, both missing means nothing occludes.
  std::vector<SharedScene> passes_;
  EmbreeTraceMode mode_;
};

struct MeshEntry {
  MeshDataPtr data;
  SharedScene scene;  // the mesh alone, in object space: what dynamic instances instance
};

struct InstanceEntry {
  MeshId mesh = kInvalidId;
  Mat4 transform = Mat4::Identity();
  uint32_t flags = 0;

  bool occludes() const { return (flags & kInstanceNotOccluder) == 0; }
  bool isDynamic() const { return (flags & kInstanceDynamic) != 0; }
  bool isBaked() const { return occludes() && !isDynamic(); }
};

}  // namespace

struct EmbreeRayBackend::Impl {
  std::shared_ptr<EmbreeDevice> device;
  std::map<MeshId, MeshEntry> meshes;
  // Ordered by id so the baked static scene is the same for the same edits.
  std::map<InstanceId, InstanceEntry> instances;
  SharedScene staticScene;  // null when no baked instance exists
  bool staticDirty = false;
  bool dirty = true;
  RaySnapshotPtr lastSnapshot;
  EmbreeTraceMode mode = EmbreeTraceMode::Packets16;
  uint64_t staticBuilds = 0;

  Status buildMeshScene(const MeshData& mesh, SharedScene& out);
  Status buildStaticScene(SharedScene& out);
  template <typename FillVertices, typename FillIndices>
  Status buildTriangleScene(const char* during, size_t vertexCount, size_t triangleCount,
                            FillVertices&& fillVertices, FillIndices&& fillIndices,
                            SharedScene& out);
  Result<RaySnapshotPtr> buildSnapshot();
  Result<SharedScene> newScene(RTCBuildQuality quality, const char* during);
};

Result<SharedScene> EmbreeRayBackend::Impl::newScene(RTCBuildQuality quality, const char* during) {
  SharedScene scene = adoptScene(rtcNewScene(device->handle()));
  if (!scene) {
    Status s = device->takeError(during);
    return s.isOk() ? Status(StatusCode::Internal,
                             std::string("embree: ") + during + ": rtcNewScene failed")
                    : s;
  }
  // ROBUST would cost 10-25 % of tracing speed; edge-exact answers are not needed, the
  // parity rule already tolerates disagreements on edges. The context filter is the tie
  // rule's (keepBackFacesOnly); Embree runs it in every scene a query passes through,
  // instanced ones included, only where the scene allows it.
  rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(scene.get(), quality);
  return scene;
}

namespace {

// Adds one triangle geometry holding the given vertices and index triples to scene.
// Embree allocates (and pads) the buffers itself, so the caller's arrays can go away.
template <typename FillVertices, typename FillIndices>
void attachTriangles(RTCDevice device, RTCScene scene, size_t vertexCount, size_t triangleCount,
                     FillVertices&& fillVertices, FillIndices&& fillIndices) {
  OwnedGeometry geometry(rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE));
  if (!geometry) return;
  auto* vertices = static_cast<float*>(
      rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                              3 * sizeof(float), vertexCount));
  auto* indices = static_cast<uint32_t*>(
      rtcSetNewGeometryBuffer(geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                              3 * sizeof(uint32_t), triangleCount));
  if (!vertices || !indices) return;
  fillVertices(vertices);
  fillIndices(indices);
  rtcCommitGeometry(geometry.get());
  rtcAttachGeometry(scene, geometry.get());
}

// The baked instances' vertices in world space, instance after instance in id order.
void fillBakedVertices(const std::map<MeshId, MeshEntry>& meshes,
                       const std::map<InstanceId, InstanceEntry>& instances, float* v) {
  for (const auto& [id, instance] : instances) {
    if (!instance.isBaked()) continue;
    const MeshData& mesh = *meshes.at(instance.mesh).data;
    for (size_t k = 0; k < mesh.vertexCount(); ++k) {
      const Vec3 p(mesh.positions[3 * k], mesh.positions[3 * k + 1], mesh.positions[3 * k + 2]);
      const Vec3 world = transformPoint(instance.transform, p);
      *v++ = static_cast<float>(world.x());
      *v++ = static_cast<float>(world.y());
      *v++ = static_cast<float>(world.z());
    }
  }
}

// The baked instances' index triples, in the order of fillBakedVertices.
void fillBakedIndices(const std::map<MeshId, MeshEntry>& meshes,
                      const std::map<InstanceId, InstanceEntry>& instances, uint32_t* out3) {
  uint32_t base = 0;
  for (const auto& [id, instance] : instances) {
    if (!instance.isBaked()) continue;
    const MeshData& mesh = *meshes.at(instance.mesh).data;
    // A mirror turns counter-clockwise into clockwise; swapping two indices restores
    // the winding, so the baked normal keeps pointing physically outward.
    const bool mirrored = instance.transform.topLeftCorner<3, 3>().determinant() < 0.0;
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1],
                     c = mesh.indices[3 * t + 2];
      *out3++ = base + a;
      *out3++ = base + (mirrored ? c : b);
      *out3++ = base + (mirrored ? b : c);
    }
    base += static_cast<uint32_t>(mesh.vertexCount());
  }
}

}  // namespace

// A scene of one triangle geometry, built at high quality on the pool's threads; out is
// set only when the build succeeded. during names the operation in errors.
template <typename FillVertices, typename FillIndices>
Status EmbreeRayBackend::Impl::buildTriangleScene(const char* during, size_t vertexCount,
                                                  size_t triangleCount, FillVertices&& fillVertices,
                                                  FillIndices&& fillIndices, SharedScene& out) {
  Status status;
  device->pool().runConfined([&] {
    auto scene = newScene(RTC_BUILD_QUALITY_HIGH, during);
    if (!scene) {
      status = scene.status();
      return;
    }
    attachTriangles(device->handle(), scene.value().get(), vertexCount, triangleCount, fillVertices,
                    fillIndices);
    status = device->takeError(during);
    if (!status) return;
    rtcCommitScene(scene.value().get());
    status = device->takeError(std::string(during) + ": build");
    if (status) out = std::move(scene).value();
  });
  return status;
}

Status EmbreeRayBackend::Impl::buildMeshScene(const MeshData& mesh, SharedScene& out) {
  return buildTriangleScene(
      "add mesh", mesh.vertexCount(), mesh.triangleCount(),
      [&](float* v) { std::copy(mesh.positions.begin(), mesh.positions.end(), v); },
      [&](uint32_t* i) { std::copy(mesh.indices.begin(), mesh.indices.end(), i); }, out);
}

Status EmbreeRayBackend::Impl::buildStaticScene(SharedScene& out) {
  size_t vertexCount = 0;
  size_t triangleCount = 0;
  for (const auto& [id, instance] : instances) {
    if (!instance.isBaked()) continue;
    const MeshData& mesh = *meshes.at(instance.mesh).data;
    vertexCount += mesh.vertexCount();
    triangleCount += mesh.triangleCount();
  }
  if (triangleCount == 0) {
    out.reset();
    return Status::ok();
  }
  if (vertexCount > std::numeric_limits<uint32_t>::max())
    return {StatusCode::OutOfMemory,
            "embree: static scene: more than 2^32 vertices in static instances; mark some dynamic"};
  Status status = buildTriangleScene(
      "commit: static scene", vertexCount, triangleCount,
      [&](float* v) { fillBakedVertices(meshes, instances, v); },
      [&](uint32_t* i) { fillBakedIndices(meshes, instances, i); }, out);
  if (status) ++staticBuilds;
  return status;
}

Result<RaySnapshotPtr> EmbreeRayBackend::Impl::buildSnapshot() {
  std::vector<SharedScene> passes;
  std::vector<SharedScene> instanced;
  // The static scene is traced directly rather than instanced (with the identity) into
  // the top scene: one instancing level less makes tracing 11-13 % faster with dynamic
  // instances about, and 17 % when there are none. See README.md.
  if (staticScene) passes.push_back(staticScene);

  const bool anyDynamic = std::any_of(instances.begin(), instances.end(), [](const auto& entry) {
    return entry.second.occludes() && entry.second.isDynamic();
  });
  if (anyDynamic) {
    // Built on the calling thread alone, outside the pool: the top scene holds one
    // primitive per instance, which Embree builds sequentially anyway, and waiting for
    // the pool could queue the commit behind a plan that is tracing there.
    auto top = newScene(RTC_BUILD_QUALITY_MEDIUM, "commit: top-level scene");
    if (!top) return top.status();
    for (const auto& [id, instance] : instances) {
      if (!instance.occludes() || !instance.isDynamic()) continue;
      OwnedGeometry geometry(rtcNewGeometry(device->handle(), RTC_GEOMETRY_TYPE_INSTANCE));
      if (!geometry) break;
      const SharedScene& child = meshes.at(instance.mesh).scene;
      rtcSetGeometryInstancedScene(geometry.get(), child.get());
      float xfm[12];
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) xfm[c * 3 + r] = static_cast<float>(instance.transform(r, c));
      rtcSetGeometryTransform(geometry.get(), 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(geometry.get());
      rtcAttachGeometryByID(top.value().get(), geometry.get(),
                            static_cast<unsigned>(instanced.size()));
      instanced.push_back(child);
    }
    if (Status s = device->takeError("commit: dynamic instances"); !s) return s;
    runOnCallingThreadAlone([&] { rtcCommitScene(top.value().get()); });
    if (Status s = device->takeError("commit: top-level build"); !s) return s;
    passes.push_back(std::move(top).value());
  }
  return RaySnapshotPtr(
      std::make_shared<EmbreeRaySnapshot>(device, std::move(passes), std::move(instanced), mode));
}

EmbreeRayBackend::EmbreeRayBackend(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
EmbreeRayBackend::~EmbreeRayBackend() = default;

Result<std::unique_ptr<EmbreeRayBackend>> EmbreeRayBackend::create(int threads) {
  return create(sharedTbbWorkerPool(threads));
}

Result<std::unique_ptr<EmbreeRayBackend>> EmbreeRayBackend::create(WorkerPoolPtr pool) {
  auto device = EmbreeDevice::create(std::move(pool));
  if (!device) return device.status();
  auto impl = std::make_unique<Impl>();
  impl->device = std::move(device).value();
  return std::unique_ptr<EmbreeRayBackend>(new EmbreeRayBackend(std::move(impl)));
}

Status EmbreeRayBackend::addMesh(MeshId id, MeshDataPtr mesh) {
  // Built now, once: every dynamic instance of the mesh shares this immutable scene, and
  // a failure here reaches the caller as the add's own Status.
  MeshEntry entry{std::move(mesh), nullptr};
  if (Status s = impl_->buildMeshScene(*entry.data, entry.scene); !s) return s;
  impl_->meshes[id] = std::move(entry);
  impl_->dirty = true;
  return Status::ok();
}

void EmbreeRayBackend::removeMesh(MeshId id) {
  // Snapshots that instanced the mesh hold their own reference to its scene.
  impl_->meshes.erase(id);
  impl_->dirty = true;
}

Status EmbreeRayBackend::addInstance(InstanceId id, MeshId mesh, const Mat4& transform,
                                     uint32_t flags) {
  if (impl_->meshes.find(mesh) == impl_->meshes.end())
    return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this backend");
  InstanceEntry entry{mesh, transform, flags};
  if (entry.isBaked()) impl_->staticDirty = true;
  impl_->instances[id] = entry;
  impl_->dirty = true;
  return Status::ok();
}

void EmbreeRayBackend::setTransform(InstanceId id, const Mat4& transform) {
  auto it = impl_->instances.find(id);
  if (it == impl_->instances.end()) return;
  it->second.transform = transform;
  if (it->second.isBaked()) impl_->staticDirty = true;
  impl_->dirty = true;
}

void EmbreeRayBackend::removeInstance(InstanceId id) {
  auto it = impl_->instances.find(id);
  if (it == impl_->instances.end()) return;
  if (it->second.isBaked()) impl_->staticDirty = true;
  impl_->instances.erase(it);
  impl_->dirty = true;
}

Result<RaySnapshotPtr> EmbreeRayBackend::commit() {
  Impl& impl = *impl_;
  if (!impl.dirty && impl.lastSnapshot) return impl.lastSnapshot;
  // The old static scene stays untouched (snapshots may trace it); a rebuild makes a new
  // one and swaps it in only when the whole commit succeeded.
  SharedScene previousStatic = impl.staticScene;
  if (impl.staticDirty) {
    SharedScene rebuilt;
    if (Status s = impl.buildStaticScene(rebuilt); !s) return s;
    impl.staticScene = std::move(rebuilt);
  }
  auto snapshot = impl.buildSnapshot();
  if (!snapshot) {
    impl.staticScene = std::move(previousStatic);
    return snapshot.status();
  }
  impl.staticDirty = false;
  impl.dirty = false;
  impl.lastSnapshot = snapshot.value();
  return snapshot;
}

void EmbreeRayBackend::setTraceMode(EmbreeTraceMode mode) {
  if (mode == impl_->mode) return;
  impl_->mode = mode;
  impl_->dirty = true;  // the next commit must make a snapshot that uses it
}

EmbreeTraceMode EmbreeRayBackend::traceMode() const {
  return impl_->mode;
}

int EmbreeRayBackend::threadCount() const {
  return impl_->device->threadCount();
}

uint64_t EmbreeRayBackend::staticSceneBuildCount() const {
  return impl_->staticBuilds;
}

void EmbreeRayBackend::setMemoryLimitForTesting(size_t limitBytes) {
  impl_->device->setMemoryLimit(limitBytes);
}

std::unique_ptr<RayBackend> createEmbreeRayBackend(int threads) {
  auto backend = EmbreeRayBackend::create(threads);
  if (!backend) return nullptr;
  return std::move(backend).value();
}

}  // namespace cinetrack
