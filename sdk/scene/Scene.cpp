// SPDX-License-Identifier: MIT
#include "sdk/scene/Scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <new>
#include <string>

#include "sdk/ray/GuardedRaySnapshot.h"

namespace cinetrack {
namespace {

bool allFinite(const float* v, uint64_t n) {
  for (uint64_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

bool allWithinBounds(const float* v, uint64_t n) {
  for (uint64_t i = 0; i < n; ++i)
    if (!withinWorldBounds(v[i])) return false;
  return true;
}

Status checkVelocity(const Vec3& v, const char* argument) {
  if (!v.allFinite()) return invalidArgument(std::string(argument) + ": not finite");
  if (!(v.norm() <= kMaxInstanceSpeed))
    return invalidArgument(std::string(argument) + ": above the maximum speed of 1e4");
  return Status::ok();
}

}  // namespace

Mat4 InstanceRecord::transformAfter(double seconds) const {
  Mat4 moved = transform;
  moved.topRightCorner<3, 1>() += linearVelocity * seconds;
  const double angle = angularVelocity.norm() * seconds;
  if (angle > 0) {
    const Mat3 turn = Eigen::AngleAxisd(angle, angularVelocity.normalized()).toRotationMatrix();
    moved.topLeftCorner<3, 3>() = turn * transform.topLeftCorner<3, 3>();
  }
  return moved;
}

MeshBounds meshBounds(const MeshData& mesh) {
  MeshBounds bounds{Vec3::Constant(std::numeric_limits<double>::infinity()),
                    Vec3::Constant(-std::numeric_limits<double>::infinity())};
  for (size_t v = 0; v < mesh.vertexCount(); ++v) {
    const float* p = &mesh.positions[3 * v];
    bounds.lower = bounds.lower.cwiseMin(Vec3(p[0], p[1], p[2]));
    bounds.upper = bounds.upper.cwiseMax(Vec3(p[0], p[1], p[2]));
  }
  return bounds;
}

namespace {

// An instance's transform with its mesh first scaled about the centre of the mesh's
// bounds, so that every face of the bounds moves out by marginM in world space. Each
// local axis's scale is read through the transform's column for it, so a scaled instance
// grows by metres, not by local units; a flat axis (no extent) stays flat.
Mat4 grownBy(const Mat4& transform, const MeshBounds& bounds, double marginM) {
  const Vec3 centre = 0.5 * (bounds.lower + bounds.upper);
  const Vec3 halfExtent = 0.5 * (bounds.upper - bounds.lower);
  Mat4 grow = Mat4::Identity();
  for (int a = 0; a < 3; ++a) {
    const double worldPerLocal = transform.block<3, 1>(0, a).norm();
    if (!(halfExtent[a] > 0) || !(worldPerLocal > 0)) continue;
    const double scale = 1.0 + marginM / (worldPerLocal * halfExtent[a]);
    grow(a, a) = scale;
    grow(a, 3) = centre[a] * (1.0 - scale);
  }
  return transform * grow;
}

// The highest world Y of a mesh's bounds under an affine transform: the centre's image
// plus the half extents through the magnitudes of the transform's Y row. The mesh's
// vertices lie within the bounds, so no surface of the instance rises above it.
double topOf(const Mat4& transform, const MeshBounds& bounds) {
  const Vec3 centre = 0.5 * (bounds.lower + bounds.upper);
  const Vec3 halfExtent = 0.5 * (bounds.upper - bounds.lower);
  const Vec3 row = transform.block<1, 3>(1, 0).transpose();
  return row.dot(centre) + transform(1, 3) + row.cwiseAbs().dot(halfExtent);
}

constexpr double kNoSurface = -std::numeric_limits<double>::infinity();

}  // namespace

Scene::Scene(std::unique_ptr<RayBackend> backend) : backend_(std::move(backend)) {
  auto empty = std::make_shared<SceneSnapshot>();
  auto rays = backend_->commit();
  if (rays) {
    empty->rays = guarded(rays.value());
    empty->rays->surfaceTopY_.store(kNoSurface, std::memory_order_relaxed);
  }
  snapshot_ = std::move(empty);
}

Status Scene::checkTransform(const Mat4& t) const {
  for (int i = 0; i < 16; ++i) {
    if (!std::isfinite(t.data()[i]))
      return invalidArgument("transform16: element " + std::to_string(i) + " is not finite");
    if (!withinWorldBounds(t.data()[i]))
      return invalidArgument("transform16: element " + std::to_string(i) + " is beyond the bound of 1e7");
  }
  if (t(3, 0) != 0.0 || t(3, 1) != 0.0 || t(3, 2) != 0.0 || t(3, 3) != 1.0)
    return invalidArgument("transform16: last row must be (0, 0, 0, 1) (affine, column-major)");
  // One rule for static and dynamic instances (backends trace the first baked into world
  // space and the second through their inverse): every axis of the 3x3 part is at least
  // kMinAxisScale long, so the inverse magnifies by at most 1 / kMinAxisScale, and the
  // axes span a volume, measured on unit columns so that a large but invertible scale
  // such as diag(1e6, 1, 1) is accepted.
  Mat3 unit = t.topLeftCorner<3, 3>();
  for (int c = 0; c < 3; ++c) {
    const double n = unit.col(c).norm();
    if (!(n >= kMinAxisScale))
      return invalidArgument("transform16: column " + std::to_string(c) +
                             " of the 3x3 part is shorter than 1e-6 (near-singular scale)");
    unit.col(c) /= n;
  }
  if (!(std::abs(unit.determinant()) > 1e-9))
    return invalidArgument("transform16: the 3x3 part is singular (its axes span no volume)");
  return Status::ok();
}

Result<MeshId> Scene::addMesh(const float* positions, uint64_t vertexCount,
                              const uint32_t* indices, uint64_t triangleCount) {
  if (!positions) return invalidArgument("xyz: NULL");
  if (!indices) return invalidArgument("indices: NULL");
  if (vertexCount == 0) return invalidArgument("vertex_count: 0 (a mesh needs vertices)");
  if (triangleCount == 0) return invalidArgument("triangle_count: 0 (a mesh needs triangles)");
  if (vertexCount > kMaxMeshVertices)
    return invalidArgument("vertex_count: " + std::to_string(vertexCount) + " is above the maximum " +
                           std::to_string(kMaxMeshVertices));
  if (triangleCount > kMaxMeshTriangles)
    return invalidArgument("triangle_count: " + std::to_string(triangleCount) +
                           " is above the maximum " + std::to_string(kMaxMeshTriangles));
  if (!allFinite(positions, vertexCount * 3))
    return invalidArgument("xyz: a coordinate is NaN or infinite");
  if (!allWithinBounds(positions, vertexCount * 3))
    return invalidArgument("xyz: a coordinate is beyond the bound of 1e7 m");
  for (uint64_t i = 0; i < triangleCount * 3; ++i)
    if (indices[i] >= vertexCount)
      return invalidArgument("indices: index " + std::to_string(i) + " is " +
                             std::to_string(indices[i]) + ", past the vertex count " +
                             std::to_string(vertexCount));

  auto mesh = std::make_shared<MeshData>();
  mesh->positions.assign(positions, positions + vertexCount * 3);
  mesh->indices.assign(indices, indices + triangleCount * 3);

  const MeshId id = nextMeshId_;
  if (Status s = backend_->addMesh(id, mesh); !s) return s;
  ++nextMeshId_;
  meshBounds_[id] = meshBounds(*mesh);
  meshes_.emplace(id, std::move(mesh));
  meshUseCount_[id] = 0;
  dirty_ = true;
  return id;
}

Status Scene::removeMesh(MeshId mesh) {
  auto it = meshes_.find(mesh);
  if (it == meshes_.end()) return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this scene");
  if (meshUseCount_[mesh] != 0)
    return {StatusCode::InvalidState, "mesh_id: " + std::to_string(mesh) + " still has " +
                                          std::to_string(meshUseCount_[mesh]) +
                                          " instance(s); remove them first"};
  backend_->removeMesh(mesh);
  meshes_.erase(it);
  meshBounds_.erase(mesh);
  meshUseCount_.erase(mesh);
  dirty_ = true;
  return Status::ok();
}

Result<InstanceId> Scene::addInstance(MeshId mesh, const Mat4& transform, uint32_t flags) {
  if (meshes_.find(mesh) == meshes_.end())
    return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this scene");
  if (flags & ~kKnownInstanceFlags)
    return invalidArgument("flags: unknown bits 0x" + [&] {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%x", flags & ~kKnownInstanceFlags);
      return std::string(buf);
    }());
  if (Status s = checkTransform(transform); !s) return s;

  const InstanceId id = nextInstanceId_;
  if (Status s = backend_->addInstance(id, mesh, transform, flags); !s) return s;
  ++nextInstanceId_;
  instances_.emplace(id, InstanceRecord{mesh, transform, flags});
  ++meshUseCount_[mesh];
  dirty_ = true;
  return id;
}

Status Scene::setTransform(InstanceId instance, const Mat4& transform) {
  auto it = instances_.find(instance);
  if (it == instances_.end())
    return notFound("instance_id: " + std::to_string(instance) + " is not an instance of this scene");
  if (Status s = checkTransform(transform); !s) return s;
  // Hosts often push every transform every frame; one that did not move is no edit, so
  // the commit after it can keep the snapshot (and its version) instead of rebuilding.
  if (transform == it->second.transform) return Status::ok();
  backend_->setTransform(instance, transform);
  it->second.transform = transform;
  dirty_ = true;
  return Status::ok();
}

Status Scene::setVelocity(InstanceId instance, const Vec3& linear, const Vec3& angular) {
  auto it = instances_.find(instance);
  if (it == instances_.end())
    return notFound("instance_id: " + std::to_string(instance) +
                    " is not an instance of this scene");
  if (!(it->second.flags & kInstanceDynamic))
    return {StatusCode::InvalidState, "instance_id: " + std::to_string(instance) +
                                          " is static; only DYNAMIC instances have a velocity"};
  if (Status s = checkVelocity(linear, "linear_velocity"); !s) return s;
  if (Status s = checkVelocity(angular, "angular_velocity"); !s) return s;
  if (linear == it->second.linearVelocity && angular == it->second.angularVelocity)
    return Status::ok();
  it->second.linearVelocity = linear;
  it->second.angularVelocity = angular;
  dirty_ = true;
  return Status::ok();
}

Result<std::vector<RaySnapshotPtr>> Scene::motionSlices(const SceneSnapshot& snapshot,
                                                        double marginM) const {
  if (snapshot.version != version_ || dirty_) return std::vector<RaySnapshotPtr>{};
  for (const auto& [margin, slices] : slicesByMargin_)
    if (margin == marginM) return slices;
  auto built = commitMotionSlices(marginM);
  if (!built) return built.status();
  slicesByMargin_.emplace_back(marginM, built.value());
  return built;
}

Result<std::vector<RaySnapshotPtr>> Scene::commitMotionSlices(double marginM) const {
  std::vector<const std::pair<const InstanceId, InstanceRecord>*> moving;
  for (const auto& entry : instances_)
    if (entry.second.moves()) moving.push_back(&entry);
  std::vector<RaySnapshotPtr> slices;
  if (moving.empty()) return slices;
  // Each slice's surface top: that of the instances that stay, then each moving one's
  // where the slice has carried and grown it.
  double stayingTop = kNoSurface;
  for (const auto& entry : instances_) {
    const InstanceRecord& instance = entry.second;
    if (!instance.moves() && !(instance.flags & kInstanceNotOccluder))
      stayingTop = std::max(stayingTop, topOf(instance.transform, meshBounds_.at(instance.mesh)));
  }
  slices.reserve(kMotionSlices);
  Status status = Status::ok();
  for (int slice = 1; slice <= kMotionSlices && status; ++slice) {
    double top = stayingTop;
    for (const auto* entry : moving) {
      const MeshBounds& bounds = meshBounds_.at(entry->second.mesh);
      Mat4 transform = entry->second.transformAfter(slice * kMotionSliceS);
      if (marginM > 0) {
        transform = grownBy(transform, bounds, marginM);
      }
      backend_->setTransform(entry->first, transform);
      if (!(entry->second.flags & kInstanceNotOccluder))
        top = std::max(top, topOf(transform, bounds));
    }
    auto rays = backend_->commit();
    if (rays) {
      RaySnapshotPtr slice = guarded(std::move(rays).value());
      slice->surfaceTopY_.store(top, std::memory_order_relaxed);
      slices.push_back(std::move(slice));
    } else {
      status = rays.status();
    }
  }
  // The backend's pending state is the scene's again; the next commit rebuilds the
  // dynamic structure anyway.
  for (const auto* entry : moving) backend_->setTransform(entry->first, entry->second.transform);
  if (!status) return status;
  return slices;
}

Status Scene::removeInstance(InstanceId instance) {
  auto it = instances_.find(instance);
  if (it == instances_.end())
    return notFound("instance_id: " + std::to_string(instance) + " is not an instance of this scene");
  backend_->removeInstance(instance);
  --meshUseCount_[it->second.mesh];
  instances_.erase(it);
  dirty_ = true;
  return Status::ok();
}

Status Scene::commit() {
  // Nothing to publish: the current snapshot already is this scene. Keeping it (and its
  // version) tells the tracker that nothing new came into view, whatever the host's habit
  // of committing every frame.
  if (!dirty_) return Status::ok();
  auto rays = backend_->commit();
  if (!rays) return rays.status();
  double top = kNoSurface;
  for (const auto& entry : instances_) {
    const InstanceRecord& instance = entry.second;
    if (!(instance.flags & kInstanceNotOccluder))
      top = std::max(top, topOf(instance.transform, meshBounds_.at(instance.mesh)));
  }
  auto snap = std::make_shared<SceneSnapshot>();
  snap->version = ++version_;
  snap->rays = guarded(std::move(rays).value());
  snap->rays->surfaceTopY_.store(top, std::memory_order_relaxed);
  snap->meshes = meshes_;
  snap->instances = instances_;
  {
    std::lock_guard<std::mutex> lock(snapshotMutex_);
    snapshot_ = std::move(snap);
  }
  dirty_ = false;
  slicesByMargin_.clear();
  return Status::ok();
}

SceneSnapshotPtr Scene::snapshot() const {
  std::lock_guard<std::mutex> lock(snapshotMutex_);
  return snapshot_;
}

}  // namespace cinetrack
