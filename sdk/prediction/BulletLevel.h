// SPDX-License-Identifier: MIT
#pragma once
// The level as the physics predictor's Bullet world sees it (BulletPredictor.h): one
// triangle BVH per mesh, the collidable instances placing them, a tree over the instances'
// bounds, and the one static collision shape through which the capsule meets all of it.
//
// Bullet would walk every collision object of the world several times per substep and
// answer each capsule-triangle pair with GJK, which with a few hundred instances costs most
// of a prediction. Here the capsule meets the level through one collision algorithm: the
// tree over the instances' bounds, each nearby instance's BVH, and the exact closest points
// between the capsule's axis and each triangle (CapsuleTriangle.h). One contact per
// triangle, as GJK gives.
//
// Private to the core: this header includes Bullet's.

#include <BulletCollision/BroadphaseCollision/btDbvt.h>
#include <btBulletDynamicsCommon.h>

#include <cstdint>
#include <map>
#include <memory>

#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/scene/Scene.h"

namespace cinetrack::bullet {

inline btVector3 toBullet(const Vec3& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()), static_cast<btScalar>(v.z())};
}

inline Vec3 toVec3(const btVector3& v) {
  return {v.x(), v.y(), v.z()};
}

// The axis-aligned box enclosing box [lo, hi] mapped by x -> linear x + offset.
void mapBounds(const Mat3& linear, const Vec3& offset, const Vec3& lo, const Vec3& hi, Vec3& outLo,
               Vec3& outHi);

// One mesh's triangle BVH in the mesh's own coordinates, shared by every instance of it:
// instance transforms (scale, shear and mirroring included) are applied per triangle at
// query time, so moving or rescaling an instance rebuilds no BVH.
struct MeshShape {
  MeshDataPtr mesh;  // keeps the vertex and index arrays the BVH reads alive
  btTriangleIndexVertexArray triangles;
  std::unique_ptr<btBvhTriangleMeshShape> bvh;
  Vec3 boundsMin = Vec3::Zero();  // of the vertices, exact
  Vec3 boundsMax = Vec3::Zero();
  uint64_t lastUsedPass = 0;
};

// A mesh Scene could not have produced (counts not multiples of three, no triangles,
// counts beyond Bullet's ints, NaN coordinates, indices out of range) is InvalidArgument
// naming the mesh: Bullet would read out of bounds.
Result<std::unique_ptr<MeshShape>> buildMeshShape(MeshId id, const MeshDataPtr& mesh);

// One collidable instance: its mesh's BVH and the affine map that places it.
struct InstanceShape {
  MeshDataPtr mesh;
  Mat4 transform = Mat4::Identity();  // the snapshot's, to notice changes
  MeshShape* meshShape = nullptr;
  Mat3 linear = Mat3::Identity();
  Mat3 inverseLinear = Mat3::Identity();
  Vec3 translation = Vec3::Zero();
  Vec3 boundsMin = Vec3::Zero();  // world space
  Vec3 boundsMax = Vec3::Zero();
  uint64_t lastUsedPass = 0;
};

// Every collidable instance, in id order, with a tree over their world bounds. Rebuilt
// from scratch (in id order) whenever an instance changes, so its layout, and with it the
// order contacts are found in, depends only on the snapshot.
struct LevelIndex {
  std::map<InstanceId, InstanceShape> instances;
  btDbvt tree;
  bool treeStale = true;
  Vec3 boundsMin = Vec3::Zero();  // world space, of all instances
  Vec3 boundsMax = Vec3::Zero();

  void rebuildTree();
};

// The level as Bullet sees it for one prediction: a static concave shape in the frame
// centred on the target's start (origin). Contacts come from the capsule-level algorithm
// that CapsuleLevelCreateFunc makes; processAllTriangles serves Bullet's own queries
// (continuous collision's sweeps).
class LevelShape final : public btConcaveShape {
 public:
  LevelShape(const LevelIndex& index, const Vec3& origin);

  // Calls visit(v, triangleIndex) with each triangle v (in this frame, double) of the
  // instances whose bounds meet box [lo, hi] (this frame), culled by each mesh's BVH
  // against the box mapped into the mesh's own coordinates.
  template <typename Visit>
  void forEachTriangle(const Vec3& lo, const Vec3& hi, Visit&& visit) const;

  void processAllTriangles(btTriangleCallback* callback, const btVector3& aabbMin,
                           const btVector3& aabbMax) const override;
  void getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const override;
  void setLocalScaling(const btVector3&) override {}  // instances carry their own scale
  const btVector3& getLocalScaling() const override { return unitScaling_; }
  void calculateLocalInertia(btScalar, btVector3& inertia) const override { inertia.setZero(); }
  const char* getName() const override { return "CinetrackLevel"; }

 private:
  const LevelIndex& index_;
  Vec3 origin_;
  btVector3 localMin_, localMax_;
  btVector3 unitScaling_{1, 1, 1};
  mutable btNodeStack stack_;  // reused by every query: no allocation per substep
};

// Makes the capsule-level collision algorithm, for the capsule as the pair's first body
// (capsuleSecond false) or as its second.
struct CapsuleLevelCreateFunc final : btCollisionAlgorithmCreateFunc {
  explicit CapsuleLevelCreateFunc(bool capsuleSecond) { m_swapped = capsuleSecond; }

  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                 const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override;
};

// Bullet's defaults pool 4096 manifolds and algorithms (some 4 MB, cleared at
// construction); one capsule against one level uses a handful, and overflow falls back to
// the heap.
btDefaultCollisionConstructionInfo smallPools();

// The per-prediction part of the world. Made fresh each time so that no pair cache, tree
// layout, manifold or proxy id carries over. Members are destroyed in reverse: the world
// first, releasing its proxies and manifolds while everything else still exists.
struct StepWorld {
  LevelShape level;
  btCollisionObject levelObject;
  btDbvtBroadphase broadphase;
  btCollisionDispatcher dispatcher;
  btDiscreteDynamicsWorld world;

  StepWorld(const LevelIndex& index, const Vec3& origin, btCollisionConfiguration* configuration,
            btConstraintSolver* solver, btCollisionAlgorithmCreateFunc* capsuleFirst,
            btCollisionAlgorithmCreateFunc* capsuleSecond);

  // Adds the level as one static, sleeping collision object that collides with everything
  // but other static objects.
  void addLevelObject();
};

}  // namespace cinetrack::bullet
