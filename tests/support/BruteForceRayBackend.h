/* SPDX-License-Identifier: MIT */
#pragma once
// The reference ray backend for parity tests: every world-space triangle of every
// occluding instance, tested one by one in double precision (Moller-Trumbore, no
// culling, closest hit). Slow and obviously right, so a disagreement with it is the
// fast backend's problem or a numerically fragile ray, which this backend can name.

#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "sdk/core/Status.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack::test {

// Tolerances of the parity rule (docs/DESIGN.md#parity).
struct DegeneracyTolerances {
  double edge = 1e-4;      // hit this close to a triangle edge (metres)
  double tie = 1e-5;       // a back face this close to the tie window's far edge
  double endPoint = 1e-4;  // either end of the traced segment this close to a surface
};

class BruteForceRaySnapshot final : public RaySnapshot {
 public:
  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override;

  // As classify, and per ray whether another correct backend could legitimately answer
  // differently: the first hit (or a near miss in front of it or within the tie window
  // behind it, or any hit near tfar) is within tolerance of a triangle edge, a back face
  // lies within tolerance of the tie window's far edge behind the first front face
  // (sdk/ray/SurfaceTies.h), or either end of the traced segment is within tolerance of
  // a surface.
  void classifyWithDegeneracy(const RayQuery* rays, size_t count, float epsilon, RayClass* classes,
                              uint8_t* degenerate,
                              const DegeneracyTolerances& tolerances = {}) const;

  size_t triangleCount() const;

 private:
  friend class BruteForceRayBackend;

  struct Triangle {
    Vec3 v0, e1, e2;     // world space: v1 = v0 + e1, v2 = v0 + e2
    Vec3 outwardNormal;  // unit, physical: winding normal flipped for mirrored instances
    double heights[3];   // distance from vertex i to the opposite edge's line
  };
  struct Instance {
    Eigen::AlignedBox3d bounds;
    std::vector<Triangle> triangles;
  };
  struct RayResult {
    RayClass cls = RayClass::Visible;
    bool degenerate = false;
  };
  RayResult trace(const RayQuery& ray, float epsilon, bool wantDegeneracy,
                  const DegeneracyTolerances& tolerances) const;

  std::vector<Instance> instances_;
};

class BruteForceRayBackend final : public RayBackend {
 public:
  const char* name() const override { return "brute_force"; }

  Status addMesh(MeshId id, MeshDataPtr mesh) override;
  void removeMesh(MeshId id) override;
  Status addInstance(InstanceId id, MeshId mesh, const Mat4& transform, uint32_t flags) override;
  void setTransform(InstanceId id, const Mat4& transform) override;
  void removeInstance(InstanceId id) override;
  Result<RaySnapshotPtr> commit() override;

  // commit() with the concrete type, for callers that want classifyWithDegeneracy.
  std::shared_ptr<const BruteForceRaySnapshot> commitReference();

 private:
  struct InstanceEntry {
    MeshId mesh;
    Mat4 transform;
    uint32_t flags;
  };
  std::map<MeshId, MeshDataPtr> meshes_;
  std::map<InstanceId, InstanceEntry> instances_;
};

}  // namespace cinetrack::test
