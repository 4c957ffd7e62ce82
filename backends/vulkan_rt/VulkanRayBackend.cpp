// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanRayBackend.h"

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "backends/vulkan_rt/VulkanAccelerationStructures.h"
#include "backends/vulkan_rt/VulkanClassifyPipeline.h"

namespace cinetrack {
namespace {

// Refits degrade the top-level tree as instances wander; a rebuild after this many in a
// row keeps tracing speed from drifting.
constexpr int kMaxConsecutiveRefits = 16;

}  // namespace

// ---- VulkanRaySnapshot ----------------------------------------------------------------------

struct VulkanRaySnapshot::Impl {
  std::shared_ptr<VulkanContext> context;
  std::shared_ptr<const ClassifyPipeline> pipeline;
  SharedAccelerationStructure tlas;
  std::shared_ptr<const VulkanBuffer> instances;
  std::vector<SharedAccelerationStructure> blases;  // every structure tlas instances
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
  Status status = impl_->pipeline->classify(impl_->tlas->handle, rays, count, epsilon, classes,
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

struct MeshEntry {
  MeshDataPtr data;
  SharedAccelerationStructure blas;
};

struct InstanceEntry {
  MeshId mesh = kInvalidId;
  Mat4 transform = Mat4::Identity();
  uint32_t flags = 0;

  bool occludes() const { return (flags & kInstanceNotOccluder) == 0; }
};

}  // namespace

struct VulkanRayBackend::Impl {
  std::shared_ptr<VulkanContext> context;
  std::shared_ptr<const ClassifyPipeline> pipeline;
  std::map<MeshId, MeshEntry> meshes;
  // Ordered by id, so the same edits give the same top-level instance order.
  std::map<InstanceId, InstanceEntry> instances;
  bool dirty = true;
  RaySnapshotPtr lastSnapshot;
  size_t maxRaysPerLaunchOverride = 0;
  uint64_t builds = 0;
  uint64_t refits = 0;
  int consecutiveRefits = 0;
  // The last top-level structure and what it instanced, in order: a commit whose
  // occluders are the same (ids and structures) refits it into a new one.
  SharedAccelerationStructure lastTlas;
  std::vector<std::pair<InstanceId, const AccelerationStructure*>> lastTlasKey;
  VkDeviceSize lastTlasSize = 0;

  Result<RaySnapshotPtr> buildSnapshot();
};

namespace {

// The top-level instances of a commit: every occluding instance in id order.
struct Occluders {
  std::vector<VkAccelerationStructureInstanceKHR> records;
  std::vector<SharedAccelerationStructure> blases;  // records[i] instances blases[i]
  std::vector<std::pair<InstanceId, const AccelerationStructure*>> key;
};

VkAccelerationStructureInstanceKHR instanceRecord(const Mat4& transform, uint32_t index,
                                                  const AccelerationStructure& blas) {
  VkAccelerationStructureInstanceKHR record{};
  // Row-major 3x4, the transpose of the column-major layout of Mat4.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) record.transform.matrix[r][c] = static_cast<float>(transform(r, c));
  record.instanceCustomIndex = index & 0xFFFFFFu;
  record.mask = 0xFF;
  record.instanceShaderBindingTableRecordOffset = 0;
  // No facing flip for mirrors: the hit kind is decided in object space, which is the
  // physical facing (README.md, "Facing").
  record.flags = VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR;
  record.accelerationStructureReference = blas.address;
  return record;
}

Occluders collectOccluders(const std::map<MeshId, MeshEntry>& meshes,
                           const std::map<InstanceId, InstanceEntry>& instances) {
  Occluders out;
  for (const auto& [id, instance] : instances) {
    if (!instance.occludes()) continue;
    const SharedAccelerationStructure& blas = meshes.at(instance.mesh).blas;
    out.records.push_back(
        instanceRecord(instance.transform, static_cast<uint32_t>(out.records.size()), *blas));
    out.blases.push_back(blas);
    out.key.emplace_back(id, blas.get());
  }
  return out;
}

}  // namespace

Result<RaySnapshotPtr> VulkanRayBackend::Impl::buildSnapshot() {
  Occluders occluders = collectOccluders(meshes, instances);
  const uint32_t count = static_cast<uint32_t>(occluders.records.size());
  const bool refit = lastTlas && occluders.key == lastTlasKey && count > 0 &&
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
  return RaySnapshotPtr(std::make_shared<VulkanRaySnapshot>(std::move(snapshot)));
}

VulkanRayBackend::VulkanRayBackend(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VulkanRayBackend::~VulkanRayBackend() = default;

Result<std::unique_ptr<VulkanRayBackend>> VulkanRayBackend::create(
    std::shared_ptr<VulkanContext> context) {
  if (!context) return Status(StatusCode::InvalidArgument, "vulkan: no context");
  if (context->isDeviceLost()) return context->deviceLostStatus("create ray backend");
  auto pipeline = ClassifyPipeline::create(context);
  if (!pipeline) return pipeline.status();
  auto impl = std::make_unique<Impl>();
  impl->context = std::move(context);
  impl->pipeline = std::move(pipeline).value();
  return std::unique_ptr<VulkanRayBackend>(new VulkanRayBackend(std::move(impl)));
}

Status VulkanRayBackend::addMesh(MeshId id, MeshDataPtr mesh) {
  // Built now, once: a failure reaches the caller as this add's own Status.
  auto blas = buildBottomLevel(impl_->context, *mesh);
  if (!blas) return blas.status();
  impl_->meshes[id] = MeshEntry{std::move(mesh), std::move(blas).value()};
  impl_->dirty = true;
  return Status::ok();
}

void VulkanRayBackend::removeMesh(MeshId id) {
  // Snapshots that instance the mesh hold their own reference on its structure.
  impl_->meshes.erase(id);
  impl_->dirty = true;
}

Status VulkanRayBackend::addInstance(InstanceId id, MeshId mesh, const Mat4& transform,
                                     uint32_t flags) {
  if (impl_->meshes.find(mesh) == impl_->meshes.end())
    return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this backend");
  impl_->instances[id] = InstanceEntry{mesh, transform, flags};
  impl_->dirty = true;
  return Status::ok();
}

void VulkanRayBackend::setTransform(InstanceId id, const Mat4& transform) {
  auto it = impl_->instances.find(id);
  if (it == impl_->instances.end()) return;
  it->second.transform = transform;
  impl_->dirty = true;
}

void VulkanRayBackend::removeInstance(InstanceId id) {
  if (impl_->instances.erase(id)) impl_->dirty = true;
}

Result<RaySnapshotPtr> VulkanRayBackend::commit() {
  Impl& impl = *impl_;
  if (impl.context->isDeviceLost()) return impl.context->deviceLostStatus("commit");
  if (!impl.dirty && impl.lastSnapshot) return impl.lastSnapshot;
  auto snapshot = impl.buildSnapshot();
  if (!snapshot) return snapshot.status();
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

void VulkanRayBackend::setMaxRaysPerLaunchForTesting(size_t rays) {
  impl_->maxRaysPerLaunchOverride = rays;
  impl_->dirty = true;
}

}  // namespace cinetrack
