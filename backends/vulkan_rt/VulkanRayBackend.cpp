// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanRayBackend.h"

#include <algorithm>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "backends/vulkan_rt/VulkanAccelerationStructures.h"
#include "backends/vulkan_rt/VulkanClassifyPipeline.h"
#include "backends/vulkan_rt/VulkanStaticOccluders.h"
#include "sdk/ray/TieFreeTriangles.h"
#include "shaders/ShaderBindings.h"

static_assert(static_cast<float>(CT_TIE_FREE_EDGE_BAND) ==
                  static_cast<float>(cinetrack::kTieFreeEdgeBand),
              "the shaders' edge band is the tie-free marking's");

namespace cinetrack {
namespace {

// Refits degrade the top-level tree as instances wander; a rebuild after this many in a
// row keeps tracing speed from drifting.
constexpr int kMaxConsecutiveRefits = 16;

// How far past a moving occluder's box a tie-free hit may still have a face of it in its
// tie window (metres): the window reaches kSurfaceTieEpsilon either way, and hit points
// are rounded to float.
constexpr double kMoverBoundsMarginM = 10.0 * kSurfaceTieEpsilon;
// Movers the shaders test one by one; beyond, every tie-free hit traces their window.
constexpr size_t kMaxMoverBounds = 64;
constexpr float kHuge = 1e30f;

}  // namespace

// ---- VulkanRaySnapshot ----------------------------------------------------------------------

struct VulkanRaySnapshot::Impl {
  std::shared_ptr<VulkanContext> context;
  std::shared_ptr<const ClassifyPipeline> pipeline;
  SharedAccelerationStructure tlas;
  std::shared_ptr<const VulkanBuffer> instances;
  std::vector<SharedAccelerationStructure> blases;         // every structure tlas instances
  std::shared_ptr<const StaticOccluders> staticOccluders;  // holds the parts' structures
  // Their edge heights, or the backend's placeholder without any.
  std::shared_ptr<const VulkanBuffer> tieFreeEdges;
  std::shared_ptr<const VulkanBuffer> moverBounds;  // CT_CLASSIFY_BINDING_MOVER_BOUNDS
  uint32_t instanceCount = 0;
  size_t maxRaysPerLaunch = 1;
};

VulkanRaySnapshot::VulkanRaySnapshot(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VulkanRaySnapshot::~VulkanRaySnapshot() = default;

Status VulkanRaySnapshot::classifyChecked(const RayQuery* rays, size_t count, float epsilon,
                                          RayClass* classes) const {
  if (count == 0) return Status::ok();
  if (impl_->instanceCount == 0) {  // nothing occludes: no need for the GPU
    std::fill(classes, classes + count, RayClass::Visible);
    return Status::ok();
  }
  Status status = impl_->pipeline->classify(tracedScene(), rays, count, epsilon, classes,
                                            impl_->maxRaysPerLaunch);
  // Launches before the failing one have written real classes: overwrite them too, so
  // a failed batch never mixes real and conservative answers.
  if (!status) std::fill(classes, classes + count, RayClass::Occluded);
  return status;
}

void VulkanRaySnapshot::classify(const RayQuery* rays, size_t count, float epsilon,
                                 RayClass* classes) const {
  (void)classifyChecked(rays, count, epsilon, classes);
}

VkAccelerationStructureKHR VulkanRaySnapshot::tlas() const {
  return impl_->tlas->handle;
}
TracedScene VulkanRaySnapshot::tracedScene() const {
  return TracedScene{impl_->tlas->handle, impl_->tieFreeEdges->handle(),
                     impl_->moverBounds->handle()};
}
VkDeviceAddress VulkanRaySnapshot::tlasDeviceAddress() const {
  return impl_->tlas->address;
}
uint32_t VulkanRaySnapshot::instanceCount() const {
  return impl_->instanceCount;
}
std::shared_ptr<VulkanContext> VulkanRaySnapshot::context() const {
  return impl_->context;
}

// ---- VulkanRayBackend -----------------------------------------------------------------------

namespace {

struct InstanceEntry {
  MeshId mesh = kInvalidId;
  Mat4 transform = Mat4::Identity();
  uint32_t flags = 0;

  bool occludes() const { return (flags & kInstanceNotOccluder) == 0; }
  bool isMoving() const { return occludes() && (flags & kInstanceDynamic) != 0; }
  bool isStatic() const { return occludes() && (flags & kInstanceDynamic) == 0; }
};

}  // namespace

struct VulkanRayBackend::Impl {
  std::shared_ptr<VulkanContext> context;
  std::shared_ptr<const ClassifyPipeline> pipeline;
  WorkerPoolPtr pool;  // runs the tie-free marking; may be null
  std::map<MeshId, MeshStructure> meshes;
  // Ordered by id, so the same edits give the same split and instance order.
  std::map<InstanceId, InstanceEntry> instances;
  std::shared_ptr<const StaticOccluders> staticOccluders;  // null: no static occluder
  SplitStructureCache splitStructures;
  std::shared_ptr<const VulkanBuffer> noTieFreeEdges;  // bound when nothing is tie-free
  std::shared_ptr<const VulkanBuffer> noMoverBounds;   // bound when nothing moves
  bool staticDirty = false;
  bool dirty = true;
  uint64_t staticBuilds = 0;
  RaySnapshotPtr lastSnapshot;
  size_t maxRaysPerLaunchOverride = 0;
  uint64_t builds = 0;
  uint64_t refits = 0;
  int consecutiveRefits = 0;
  // The last top-level structure and what it instanced, in order: a commit whose
  // occluders are the same (ids and structures) refits it into a new one.
  SharedAccelerationStructure lastTlas;
  std::vector<std::pair<InstanceId, const AccelerationStructure*>> lastTlasKey;
  const StaticOccluders* lastTlasStatic = nullptr;
  VkDeviceSize lastTlasSize = 0;

  Result<RaySnapshotPtr> buildSnapshot();
  Result<std::shared_ptr<const StaticOccluders>> buildStaticOccluders();
};

namespace {

// The top-level instances of a commit: the static occluders' parts, then every moving
// occluder in id order (the instance masks and opacity of ShaderBindings.h).
struct Occluders {
  std::vector<VkAccelerationStructureInstanceKHR> records;
  std::vector<SharedAccelerationStructure> blases;  // records[i] instances blases[i]
  std::vector<std::pair<InstanceId, const AccelerationStructure*>> key;
};

VkAccelerationStructureInstanceKHR instanceRecord(const Mat4& transform, uint32_t customIndex,
                                                  uint32_t mask, bool opaque,
                                                  const AccelerationStructure& blas) {
  VkAccelerationStructureInstanceKHR record{};
  // Row-major 3x4, the transpose of the column-major layout of Mat4.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) record.transform.matrix[r][c] = static_cast<float>(transform(r, c));
  record.instanceCustomIndex = customIndex & 0xFFFFFFu;
  record.mask = mask & 0xFFu;
  record.instanceShaderBindingTableRecordOffset = 0;
  // No facing flip for mirrors: the hit kind is decided in object space, which is the
  // physical facing (README.md, "Facing").
  record.flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR;
  if (!opaque) record.flags |= VK_GEOMETRY_INSTANCE_FORCE_NO_OPAQUE_BIT_KHR;
  record.accelerationStructureReference = blas.address;
  return record;
}

Occluders collectOccluders(const std::map<MeshId, MeshStructure>& meshes,
                           const std::map<InstanceId, InstanceEntry>& instances,
                           const StaticOccluders* statics) {
  Occluders out;
  auto add = [&](InstanceId id, const SharedAccelerationStructure& blas,
                 const VkAccelerationStructureInstanceKHR& record) {
    out.records.push_back(record);
    out.blases.push_back(blas);
    out.key.emplace_back(id, blas.get());
  };
  if (statics)
    for (const StaticPart& part : statics->parts)
      add(kInvalidId, part.blas,
          instanceRecord(part.transform, part.tieFree ? part.heightsOffset : 0u,
                         CT_TLAS_MASK_STATIC, part.tieFree, *part.blas));
  for (const auto& [id, instance] : instances) {
    if (!instance.isMoving()) continue;
    const SharedAccelerationStructure& blas = meshes.at(instance.mesh).blas;
    add(id, blas, instanceRecord(instance.transform, 0, CT_TLAS_MASK_MOVING, false, *blas));
  }
  return out;
}

// The world box of the object-space box [lo, hi] under transform.
void worldBox(const Mat4& transform, const Vec3& lo, const Vec3& hi, Vec3& outLo, Vec3& outHi) {
  outLo = Vec3::Constant(std::numeric_limits<double>::infinity());
  outHi = -outLo;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p((corner & 1) ? hi.x() : lo.x(), (corner & 2) ? hi.y() : lo.y(),
                 (corner & 4) ? hi.z() : lo.z());
    const Vec3 world = transformPoint(transform, p);
    outLo = outLo.cwiseMin(world);
    outHi = outHi.cwiseMax(world);
  }
}

// The mover bounds of a commit (CT_CLASSIFY_BINDING_MOVER_BOUNDS): each moving occluder's
// world box grown by kMoverBoundsMarginM plus float rounding at its coordinates; one box
// holding everything when there are more than kMaxMoverBounds of them (every tie-free hit
// then traces the movers' window); empty when nothing moves.
std::vector<float> moverBounds(const std::map<MeshId, MeshStructure>& meshes,
                               const std::map<InstanceId, InstanceEntry>& instances) {
  std::vector<float> out;
  for (const auto& [id, instance] : instances) {
    if (!instance.isMoving()) continue;
    const MeshStructure& mesh = meshes.at(instance.mesh);
    Vec3 lo, hi;
    worldBox(instance.transform, mesh.lo, mesh.hi, lo, hi);
    const double scale = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
    const double margin = kMoverBoundsMarginM + 1e-5 * scale;
    for (double x : {lo.x() - margin, lo.y() - margin, lo.z() - margin, hi.x() + margin,
                     hi.y() + margin, hi.z() + margin})
      out.push_back(static_cast<float>(x));
  }
  if (out.size() > 6 * kMaxMoverBounds) out = {-kHuge, -kHuge, -kHuge, kHuge, kHuge, kHuge};
  return out;
}

// A device buffer holding values.
Result<std::shared_ptr<const VulkanBuffer>> uploadFloats(
    const std::shared_ptr<VulkanContext>& context, const std::vector<float>& values) {
  const VkDeviceSize bytes = values.size() * sizeof(float);
  auto buffer = VulkanBuffer::create(context, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, false);
  if (!buffer) return buffer.status();
  if (Status s = buffer.value()->upload(values.data(), bytes); !s) return s;
  return std::shared_ptr<const VulkanBuffer>(std::move(buffer).value());
}

}  // namespace

Result<std::shared_ptr<const StaticOccluders>> VulkanRayBackend::Impl::buildStaticOccluders() {
  std::vector<StaticPlacement> placements;
  for (const auto& [id, instance] : instances)
    if (instance.isStatic()) placements.push_back({&meshes.at(instance.mesh), instance.transform});
  if (placements.empty()) return std::shared_ptr<const StaticOccluders>();
  return cinetrack::buildStaticOccluders(context, placements, pool.get(), splitStructures);
}

Result<RaySnapshotPtr> VulkanRayBackend::Impl::buildSnapshot() {
  Occluders occluders = collectOccluders(meshes, instances, staticOccluders.get());
  const uint32_t count = static_cast<uint32_t>(occluders.records.size());
  // A new split may keep every structure and yet change the parts' opacity or heights.
  const bool refit = lastTlas && occluders.key == lastTlasKey &&
                     staticOccluders.get() == lastTlasStatic && count > 0 &&
                     consecutiveRefits < kMaxConsecutiveRefits;
  // An update writes a new structure from the old one (snapshots never change), which
  // must be as large as the old one was made.
  const TopLevelRefit from = refit ? TopLevelRefit{lastTlas.get(), lastTlasSize} : TopLevelRefit{};
  auto tlas = buildTopLevel(context, occluders.records, from);
  if (!tlas) return tlas.status();

  auto snapshot = std::make_unique<VulkanRaySnapshot::Impl>();
  snapshot->context = context;
  snapshot->pipeline = pipeline;
  snapshot->tlas = tlas.value().structure;
  snapshot->instances = std::move(tlas.value().instances);
  snapshot->blases = std::move(occluders.blases);
  snapshot->staticOccluders = staticOccluders;
  const std::vector<float> bounds = moverBounds(meshes, instances);
  if (bounds.empty()) {
    snapshot->moverBounds = noMoverBounds;
  } else {
    auto uploaded = uploadFloats(context, bounds);
    if (!uploaded) return uploaded.status();
    snapshot->moverBounds = std::move(uploaded).value();
  }
  snapshot->tieFreeEdges = staticOccluders && staticOccluders->tieFreeEdges
                               ? staticOccluders->tieFreeEdges
                               : noTieFreeEdges;
  snapshot->instanceCount = count;
  snapshot->maxRaysPerLaunch =
      maxRaysPerLaunchOverride ? maxRaysPerLaunchOverride : pipeline->deviceMaxRaysPerLaunch();

  if (refit) {
    ++refits;
    ++consecutiveRefits;
  } else {
    ++builds;
    consecutiveRefits = 0;
    lastTlasSize = tlas.value().buildSize;
  }
  lastTlas = snapshot->tlas;
  lastTlasKey = std::move(occluders.key);
  lastTlasStatic = staticOccluders.get();
  return RaySnapshotPtr(std::make_shared<VulkanRaySnapshot>(std::move(snapshot)));
}

VulkanRayBackend::VulkanRayBackend(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VulkanRayBackend::~VulkanRayBackend() = default;

Result<std::unique_ptr<VulkanRayBackend>> VulkanRayBackend::create(
    std::shared_ptr<VulkanContext> context, WorkerPoolPtr pool) {
  if (!context) return Status(StatusCode::InvalidArgument, "vulkan: no context");
  if (context->isDeviceLost()) return context->deviceLostStatus("create ray backend");
  auto pipeline = ClassifyPipeline::create(context);
  if (!pipeline) return pipeline.status();
  // The shaders read the heights only behind a tie-free hit, which a snapshot without
  // tie-free triangles never has, but a binding must still name a buffer. The empty mover
  // box holds nothing.
  auto noHeights = uploadFloats(context, {0.0f, 0.0f, 0.0f});
  if (!noHeights) return noHeights.status();
  auto noMovers = uploadFloats(context, {kHuge, kHuge, kHuge, -kHuge, -kHuge, -kHuge});
  if (!noMovers) return noMovers.status();
  auto impl = std::make_unique<Impl>();
  impl->context = std::move(context);
  impl->pipeline = std::move(pipeline).value();
  impl->pool = std::move(pool);
  impl->noTieFreeEdges = std::move(noHeights).value();
  impl->noMoverBounds = std::move(noMovers).value();
  return std::unique_ptr<VulkanRayBackend>(new VulkanRayBackend(std::move(impl)));
}

Status VulkanRayBackend::addMesh(MeshId id, MeshDataPtr mesh) {
  // Built now, once: a failure reaches the caller as this add's own Status.
  auto blas =
      buildBottomLevel(impl_->context, TriangleInput{mesh->positions.data(), mesh->vertexCount(),
                                                     mesh->indices.data(), mesh->triangleCount()});
  if (!blas) return blas.status();
  MeshStructure entry{id, mesh, std::move(blas.value().structure),
                      std::move(blas.value().primitiveOrder)};
  entry.lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  entry.hi = -entry.lo;
  for (size_t k = 0; k < mesh->vertexCount(); ++k) {
    const Vec3 p(mesh->positions[3 * k], mesh->positions[3 * k + 1], mesh->positions[3 * k + 2]);
    entry.lo = entry.lo.cwiseMin(p);
    entry.hi = entry.hi.cwiseMax(p);
  }
  impl_->meshes[id] = std::move(entry);
  impl_->dirty = true;
  return Status::ok();
}

void VulkanRayBackend::removeMesh(MeshId id) {
  // Snapshots that instance the mesh hold their own reference on its structure.
  impl_->meshes.erase(id);
  // A mesh added later under the same id must not find this one's split structures.
  SplitStructureCache& cache = impl_->splitStructures;
  for (auto it = cache.begin(); it != cache.end();)
    it = it->first.first == id ? cache.erase(it) : std::next(it);
  impl_->dirty = true;
}

Status VulkanRayBackend::addInstance(InstanceId id, MeshId mesh, const Mat4& transform,
                                     uint32_t flags) {
  if (impl_->meshes.find(mesh) == impl_->meshes.end())
    return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this backend");
  const InstanceEntry entry{mesh, transform, flags};
  auto previous = impl_->instances.find(id);
  if (entry.isStatic() || (previous != impl_->instances.end() && previous->second.isStatic()))
    impl_->staticDirty = true;
  impl_->instances[id] = entry;
  impl_->dirty = true;
  return Status::ok();
}

void VulkanRayBackend::setTransform(InstanceId id, const Mat4& transform) {
  auto it = impl_->instances.find(id);
  if (it == impl_->instances.end()) return;
  it->second.transform = transform;
  if (it->second.isStatic()) impl_->staticDirty = true;
  impl_->dirty = true;
}

void VulkanRayBackend::removeInstance(InstanceId id) {
  auto it = impl_->instances.find(id);
  if (it == impl_->instances.end()) return;
  if (it->second.isStatic()) impl_->staticDirty = true;
  impl_->instances.erase(it);
  impl_->dirty = true;
}

Result<RaySnapshotPtr> VulkanRayBackend::commit() {
  Impl& impl = *impl_;
  if (impl.context->isDeviceLost()) return impl.context->deviceLostStatus("commit");
  if (!impl.dirty && impl.lastSnapshot) return impl.lastSnapshot;
  // The old static structures stay untouched (snapshots trace them); rebuilt ones are
  // swapped in only when the whole commit succeeded.
  std::shared_ptr<const StaticOccluders> previousStatic = impl.staticOccluders;
  if (impl.staticDirty) {
    auto rebuilt = impl.buildStaticOccluders();
    if (!rebuilt) return rebuilt.status();
    impl.staticOccluders = std::move(rebuilt).value();
  }
  auto snapshot = impl.buildSnapshot();
  if (!snapshot) {
    impl.staticOccluders = std::move(previousStatic);
    return snapshot.status();
  }
  if (impl.staticDirty) ++impl.staticBuilds;
  impl.staticDirty = false;
  impl.dirty = false;
  impl.lastSnapshot = snapshot.value();
  return snapshot;
}

const std::shared_ptr<VulkanContext>& VulkanRayBackend::context() const {
  return impl_->context;
}
uint64_t VulkanRayBackend::topLevelBuildCount() const {
  return impl_->builds;
}
uint64_t VulkanRayBackend::topLevelRefitCount() const {
  return impl_->refits;
}
uint64_t VulkanRayBackend::staticBuildCount() const {
  return impl_->staticBuilds;
}
size_t VulkanRayBackend::staticTieFreeTriangleCount() const {
  return impl_->staticOccluders ? impl_->staticOccluders->tieFreeTriangles : 0;
}

void VulkanRayBackend::setMaxRaysPerLaunchForTesting(size_t rays) {
  impl_->maxRaysPerLaunchOverride = rays;
  impl_->dirty = true;
}

}  // namespace cinetrack
