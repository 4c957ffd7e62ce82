// SPDX-License-Identifier: MIT
#include "tests/support/BruteForceRayBackend.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sdk/prediction/CapsuleTriangle.h"
#include "sdk/ray/SurfaceTies.h"

namespace cinetrack::test {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double lengthSquared = ab.squaredNorm();
  const double s =
      lengthSquared > 0.0 ? std::clamp((p - a).dot(ab) / lengthSquared, 0.0, 1.0) : 0.0;
  return (p - (a + s * ab)).norm();
}

// Does the segment origin + t * dir, t in [t0, t1], touch the box?
bool segmentTouchesBox(const Vec3& origin, const Vec3& dir, double t0, double t1,
                       const Eigen::AlignedBox3d& box) {
  for (int axis = 0; axis < 3; ++axis) {
    if (dir[axis] == 0.0) {
      if (origin[axis] < box.min()[axis] || origin[axis] > box.max()[axis]) return false;
      continue;
    }
    const double inv = 1.0 / dir[axis];
    double near = (box.min()[axis] - origin[axis]) * inv;
    double far = (box.max()[axis] - origin[axis]) * inv;
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace

size_t BruteForceRaySnapshot::triangleCount() const {
  size_t n = 0;
  for (const auto& instance : instances_) n += instance.triangles.size();
  return n;
}

BruteForceRaySnapshot::RayResult BruteForceRaySnapshot::trace(
    const RayQuery& ray, float epsilon, bool wantDegeneracy,
    const DegeneracyTolerances& tol) const {
  RayResult result;
  const Vec3 origin(ray.origin[0], ray.origin[1], ray.origin[2]);
  const Vec3 target(ray.target[0], ray.target[1], ray.target[2]);
  Vec3 dir = target - origin;
  const double length = dir.norm();
  const double tfar = length - static_cast<double>(epsilon);
  // The ray starts kSurfaceTieEpsilon past its origin (sdk/ray/SurfaceTies.h).
  const double tnear = static_cast<double>(kSurfaceTieEpsilon);
  if (!(tfar > tnear) || !std::isfinite(tfar)) return result;  // nothing to trace: visible
  dir /= length;
  const Vec3 startPoint = origin + tnear * dir;
  const Vec3 endPoint = origin + tfar * dir;

  double frontT = kInfinity, backT = kInfinity;
  double nearEdgeT = kInfinity;    // smallest t of a hit or near miss close to an edge
  bool endPointOnSurface = false;  // the start point or the end point
  const double margin = wantDegeneracy ? std::max({tol.edge, tol.endPoint}) : 0.0;

  for (const Instance& instance : instances_) {
    Eigen::AlignedBox3d bounds = instance.bounds;
    bounds.min().array() -= margin;
    bounds.max().array() += margin;
    if (!segmentTouchesBox(origin, dir, -margin, tfar + margin, bounds)) continue;
    const bool checkEndPoint = wantDegeneracy && bounds.contains(endPoint);
    const bool checkStartPoint = wantDegeneracy && bounds.contains(startPoint);

    for (const Triangle& tri : instance.triangles) {
      const Vec3 p = dir.cross(tri.e2);
      const double det = tri.e1.dot(p);
      if (det != 0.0) {
        const double inv = 1.0 / det;
        const Vec3 s = origin - tri.v0;
        const double u = s.dot(p) * inv;
        const Vec3 q = s.cross(tri.e1);
        const double v = dir.dot(q) * inv;
        const double t = tri.e2.dot(q) * inv;
        const double w = 1.0 - u - v;
        if (u >= 0.0 && v >= 0.0 && w >= 0.0 && t >= tnear && t <= tfar) {
          double& first = tri.outwardNormal.dot(dir) < 0.0 ? frontT : backT;
          first = std::min(first, t);
        }
        if (wantDegeneracy && t >= -tol.endPoint && t <= tfar + tol.endPoint) {
          // Signed distances from the plane point to the three edge lines; only points
          // near the triangle's boundary need the exact distance to its edges.
          const double toEdge0 = w * tri.heights[0];  // edge v1-v2, opposite v0
          const double toEdge1 = u * tri.heights[1];  // edge v0-v2
          const double toEdge2 = v * tri.heights[2];  // edge v0-v1
          const bool nearBoundary = std::min({toEdge0, toEdge1, toEdge2}) <= tol.edge &&
                                    toEdge0 >= -tol.edge && toEdge1 >= -tol.edge &&
                                    toEdge2 >= -tol.edge;
          if (nearBoundary && t < nearEdgeT) {
            const Vec3 point = origin + t * dir;
            const Vec3 v1 = tri.v0 + tri.e1, v2 = tri.v0 + tri.e2;
            const double edgeDistance =
                std::min({distanceToSegment(point, tri.v0, v1), distanceToSegment(point, v1, v2),
                          distanceToSegment(point, tri.v0, v2)});
            if (edgeDistance <= tol.edge) nearEdgeT = t;
          }
        }
      }
      for (const Vec3* point :
           {checkEndPoint ? &endPoint : nullptr, checkStartPoint ? &startPoint : nullptr}) {
        if (!point || endPointOnSurface ||
            std::abs(tri.outwardNormal.dot(*point - tri.v0)) > tol.endPoint)
          continue;
        const Vec3 closest = closestOnTriangle(*point, tri.v0, tri.v0 + tri.e1, tri.v0 + tri.e2);
        endPointOnSurface = (closest - *point).norm() <= tol.endPoint;
      }
    }
  }

  const double firstT = std::min(frontT, backT);
  // The tie rule (docs/ARCHITECTURE.md, "When surfaces meet"): a back face within
  // kSurfaceTieEpsilon behind the first front face wins, so the first hit is a front face
  // only when no back face follows it that closely (both within tfar).
  const double tieWindow = static_cast<double>(kSurfaceTieEpsilon);
  if (firstT < kInfinity)
    result.cls = frontT + tieWindow < backT ? RayClass::Occluded : RayClass::Collided;
  if (wantDegeneracy) {
    // Under the rule a front/back pair is ambiguous only where the back face lies at the
    // window's edge behind the front one: float backends may put it on either side.
    const bool tie =
        frontT < kInfinity && backT < kInfinity && std::abs(backT - frontT - tieWindow) <= tol.tie;
    // A near-edge event counts if it could be (or come before) the first hit, or be the
    // back face the tie window looks for; with no hit at all, every one up to tfar +
    // tolerance counts.
    const bool nearEdge =
        nearEdgeT < kInfinity && (firstT == kInfinity || nearEdgeT <= firstT + tieWindow + tol.tie);
    result.degenerate = tie || nearEdge || endPointOnSurface;
  }
  return result;
}

void BruteForceRaySnapshot::classify(const RayQuery* rays, size_t count, float epsilon,
                                     RayClass* classes) const {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i < r.end(); ++i)
                        classes[i] = trace(rays[i], epsilon, false, {}).cls;
                    });
}

void BruteForceRaySnapshot::classifyWithDegeneracy(const RayQuery* rays, size_t count,
                                                   float epsilon, RayClass* classes,
                                                   uint8_t* degenerate,
                                                   const DegeneracyTolerances& tolerances) const {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i < r.end(); ++i) {
                        const RayResult result = trace(rays[i], epsilon, true, tolerances);
                        classes[i] = result.cls;
                        degenerate[i] = result.degenerate ? 1 : 0;
                      }
                    });
}

Status BruteForceRayBackend::addMesh(MeshId id, MeshDataPtr mesh) {
  meshes_[id] = std::move(mesh);
  return Status::ok();
}

void BruteForceRayBackend::removeMesh(MeshId id) {
  meshes_.erase(id);
}

Status BruteForceRayBackend::addInstance(InstanceId id, MeshId mesh, const Mat4& transform,
                                         uint32_t flags) {
  if (meshes_.find(mesh) == meshes_.end())
    return notFound("mesh_id: " + std::to_string(mesh) + " is not a mesh of this backend");
  instances_[id] = InstanceEntry{mesh, transform, flags};
  return Status::ok();
}

void BruteForceRayBackend::setTransform(InstanceId id, const Mat4& transform) {
  auto it = instances_.find(id);
  if (it != instances_.end()) it->second.transform = transform;
}

void BruteForceRayBackend::removeInstance(InstanceId id) {
  instances_.erase(id);
}

std::shared_ptr<const BruteForceRaySnapshot> BruteForceRayBackend::commitReference() {
  auto snapshot = std::make_shared<BruteForceRaySnapshot>();
  for (const auto& item : instances_) {
    // A plain reference, not a structured binding: C++17 lambdas cannot capture those.
    const auto& entry = item.second;
    if (entry.flags & kInstanceNotOccluder) continue;
    const MeshData& mesh = *meshes_.at(entry.mesh);
    // A mirror reverses the world-space winding; the outside stays outside, so the
    // physical normal is the winding normal flipped.
    const double facing = entry.transform.topLeftCorner<3, 3>().determinant() < 0.0 ? -1.0 : 1.0;
    BruteForceRaySnapshot::Instance instance;
    auto world = [&](uint32_t i) {
      return transformPoint(entry.transform, Vec3(mesh.positions[3 * i], mesh.positions[3 * i + 1],
                                                  mesh.positions[3 * i + 2]));
    };
    for (size_t t = 0; t < mesh.triangleCount(); ++t) {
      const Vec3 a = world(mesh.indices[3 * t]);
      const Vec3 b = world(mesh.indices[3 * t + 1]);
      const Vec3 c = world(mesh.indices[3 * t + 2]);
      const Vec3 winding = (b - a).cross(c - a);
      const double twiceArea = winding.norm();
      if (!(twiceArea > 0.0)) continue;  // no area: nothing can hit it
      BruteForceRaySnapshot::Triangle tri;
      tri.v0 = a;
      tri.e1 = b - a;
      tri.e2 = c - a;
      tri.outwardNormal = facing * winding / twiceArea;
      tri.heights[0] = twiceArea / (c - b).norm();
      tri.heights[1] = twiceArea / (c - a).norm();
      tri.heights[2] = twiceArea / (b - a).norm();
      instance.bounds.extend(a);
      instance.bounds.extend(b);
      instance.bounds.extend(c);
      instance.triangles.push_back(tri);
    }
    if (!instance.triangles.empty()) snapshot->instances_.push_back(std::move(instance));
  }
  return snapshot;
}

Result<RaySnapshotPtr> BruteForceRayBackend::commit() {
  return RaySnapshotPtr(commitReference());
}

}  // namespace cinetrack::test
