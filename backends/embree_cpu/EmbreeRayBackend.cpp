// SPDX-License-Identifier: MIT
#include "backends/embree_cpu/EmbreeRayBackend.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "backends/embree_cpu/EmbreeDevice.h"
#include "backends/embree_cpu/EmbreeRaySnapshot.h"
#include "sdk/ray/StaticTriangles.h"
#include "sdk/threads/TbbWorkerPool.h"

namespace cinetrack {
namespace {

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
  StaticScenesPtr staticScenes;  // null when no baked instance exists
  bool staticDirty = false;
  bool dirty = true;
  RaySnapshotPtr lastSnapshot;
  EmbreeTraceMode mode = EmbreeTraceMode::Packets16;
  uint64_t staticBuilds = 0;
  size_t tieFreeTriangles = 0;  // of the last static scene built

  Status buildMeshScene(const MeshData& mesh, SharedScene& out);
  Status buildStaticScenes(StaticScenesPtr& out);
  template <typename Attach>
  Status buildTriangleScene(const char* during, Attach&& attach, SharedScene& out);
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
  // parity rule already tolerates disagreements on edges. Context filters are allowed for
  // the tie rule's second look at hits near the edges of tie-free triangles; a query
  // without one costs nothing more for it.
  rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  rtcSetSceneBuildQuality(scene.get(), quality);
  return scene;
}

namespace {

// Which triangles of a geometry the tie rule's filter sees.
enum class TieFilter { Applied, TieFree };

// Adds one triangle geometry holding the given vertices and index triples to scene under
// geometryID. Embree allocates (and pads) the buffers itself, so the caller's arrays can
// go away.
template <typename FillVertices, typename FillIndices>
void attachTriangles(RTCDevice device, RTCScene scene, unsigned geometryID, TieFilter filter,
                     size_t vertexCount, size_t triangleCount, FillVertices&& fillVertices,
                     FillIndices&& fillIndices) {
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
  if (filter == TieFilter::Applied) {
    rtcSetGeometryIntersectFilterFunction(geometry.get(), &applyTieRule);
    rtcSetGeometryUserData(geometry.get(), filteredGeometryMarker());
  }
  rtcCommitGeometry(geometry.get());
  rtcAttachGeometryByID(scene, geometry.get(), geometryID);
}

}  // namespace

// A scene of the triangle geometries that attach(scene) adds, built at high quality on the
// pool's threads; out is set only when the build succeeded. during names the operation in
// errors.
template <typename Attach>
Status EmbreeRayBackend::Impl::buildTriangleScene(const char* during, Attach&& attach,
                                                  SharedScene& out) {
  Status status;
  device->pool().runConfined([&] {
    auto scene = newScene(RTC_BUILD_QUALITY_HIGH, during);
    if (!scene) {
      status = scene.status();
      return;
    }
    attach(scene.value().get());
    status = device->takeError(during);
    if (!status) return;
    rtcCommitScene(scene.value().get());
    status = device->takeError(std::string(during) + ": build");
    if (status) out = std::move(scene).value();
  });
  return status;
}

Status EmbreeRayBackend::Impl::buildMeshScene(const MeshData& mesh, SharedScene& out) {
  // A mesh is what dynamic instances instance: where it moves to is not known here, so
  // the filter sees all its triangles.
  return buildTriangleScene(
      "add mesh",
      [&](RTCScene scene) {
        attachTriangles(
            device->handle(), scene, 0, TieFilter::Applied, mesh.vertexCount(),
            mesh.triangleCount(),
            [&](float* v) { std::copy(mesh.positions.begin(), mesh.positions.end(), v); },
            [&](uint32_t* i) { std::copy(mesh.indices.begin(), mesh.indices.end(), i); });
      },
      out);
}

Status EmbreeRayBackend::Impl::buildStaticScenes(StaticScenesPtr& out) {
  std::vector<StaticInstance> baked;
  for (const auto& [id, instance] : instances)
    if (instance.isBaked())
      baked.push_back({meshes.at(instance.mesh).data.get(), instance.transform});
  StaticTriangles triangles;
  if (Status s = bakeStaticTriangles(baked, &device->pool(), triangles); !s)
    return {s.code(), "embree: " + s.message()};
  if (triangles.empty()) {
    out.reset();
    return Status::ok();
  }
  auto scenes = std::make_shared<StaticScenes>();
  const std::vector<uint32_t> split[2] = {splitTriangles(triangles, false),
                                          splitTriangles(triangles, true, &scenes->edgeHeights)};
  // Both geometries hold every vertex; each indexes its own triangles.
  auto fillVertices = [&](float* v) {
    for (double x : triangles.vertices) *v++ = static_cast<float>(x);
  };
  Status status = buildTriangleScene(
      "commit: static scene",
      [&](RTCScene scene) {
        for (unsigned id : {kTieProneGeometry, kTieFreeGeometry}) {
          if (split[id].empty()) continue;
          attachTriangles(device->handle(), scene, id,
                          id == kTieFreeGeometry ? TieFilter::TieFree : TieFilter::Applied,
                          triangles.vertexCount(), split[id].size() / 3, fillVertices,
                          [&](uint32_t* i) { std::copy(split[id].begin(), split[id].end(), i); });
        }
      },
      scenes->scene);
  if (!status) return status;
  ++staticBuilds;
  tieFreeTriangles = split[kTieFreeGeometry].size() / 3;
  out = std::move(scenes);
  return Status::ok();
}

Result<RaySnapshotPtr> EmbreeRayBackend::Impl::buildSnapshot() {
  SharedScene dynamicScene;
  std::vector<SharedScene> instanced;
  // The static scene is traced directly rather than instanced (with the identity) into
  // the top scene: one instancing level less makes tracing 11-13 % faster with dynamic
  // instances about, and 17 % when there are none. See README.md.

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
    dynamicScene = std::move(top).value();
  }
  return makeEmbreeRaySnapshot(device, staticScenes, std::move(dynamicScene), std::move(instanced),
                               mode);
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
  StaticScenesPtr previousStatic = impl.staticScenes;
  if (impl.staticDirty) {
    StaticScenesPtr rebuilt;
    if (Status s = impl.buildStaticScenes(rebuilt); !s) return s;
    impl.staticScenes = std::move(rebuilt);
  }
  auto snapshot = impl.buildSnapshot();
  if (!snapshot) {
    impl.staticScenes = std::move(previousStatic);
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

size_t EmbreeRayBackend::staticTieFreeTriangleCount() const {
  return impl_->tieFreeTriangles;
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
