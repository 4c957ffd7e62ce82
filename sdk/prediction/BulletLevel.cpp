// SPDX-License-Identifier: MIT
#include "sdk/prediction/BulletLevel.h"

#include <LinearMath/btAabbUtil2.h>

#include <climits>
#include <cmath>
#include <new>
#include <string>

#include "sdk/prediction/CapsuleTriangle.h"

namespace cinetrack::bullet {
namespace {

// Bullet has no shape type of its own for "a whole instanced scene"; this concave type is
// unused by Bullet itself, so no built-in algorithm or query treats it specially.
constexpr int kLevelShapeType = FAST_CONCAVE_MESH_PROXYTYPE;

// The float box enclosing a double one: the level's tree is in float, and rounding
// inwards could miss a contact.
void toFloatBounds(const Vec3& lo, const Vec3& hi, btVector3& floatLo, btVector3& floatHi) {
  for (int c = 0; c < 3; ++c) {
    float l = static_cast<float>(lo[c]);
    float h = static_cast<float>(hi[c]);
    if (static_cast<double>(l) > lo[c]) l = std::nextafter(l, -INFINITY);
    if (static_cast<double>(h) < hi[c]) h = std::nextafter(h, INFINITY);
    floatLo[c] = l;
    floatHi[c] = h;
  }
}

// A hand-built snapshot may hold anything, and Bullet would read out of bounds; Scene's
// own snapshots always pass. Runs once per BVH build, never per prediction.
Status checkMesh(MeshId id, const MeshData& mesh) {
  const std::string name = "mesh " + std::to_string(id);
  if (mesh.positions.size() % 3 != 0 || mesh.indices.size() % 3 != 0)
    return invalidArgument(name + ": positions or indices not a multiple of three");
  if (mesh.vertexCount() == 0 || mesh.triangleCount() == 0)
    return invalidArgument(name + ": no vertices or no triangles");
  if (mesh.vertexCount() > static_cast<size_t>(INT_MAX) ||
      mesh.triangleCount() > static_cast<size_t>(INT_MAX / 3))
    return invalidArgument(name + ": too large for Bullet's int counts");
  for (float p : mesh.positions)
    if (!std::isfinite(p)) return invalidArgument(name + ": a coordinate is NaN or infinite");
  for (uint32_t index : mesh.indices)
    if (index >= mesh.vertexCount())
      return invalidArgument(name + ": index " + std::to_string(index) + " out of range");
  return Status::ok();
}

}  // namespace

// The axis-aligned box enclosing box [lo, hi] mapped by x -> linear x + offset.
void mapBounds(const Mat3& linear, const Vec3& offset, const Vec3& lo, const Vec3& hi, Vec3& outLo,
               Vec3& outHi) {
  const Vec3 centre = linear * (0.5 * (lo + hi)) + offset;
  const Vec3 half = linear.cwiseAbs() * (0.5 * (hi - lo));
  outLo = centre - half;
  outHi = centre + half;
}

Result<std::unique_ptr<MeshShape>> buildMeshShape(MeshId id, const MeshDataPtr& mesh) {
  Status valid = checkMesh(id, *mesh);
  if (!valid) return valid;
  auto shape = std::make_unique<MeshShape>();
  shape->mesh = mesh;
  const float* vertices = mesh->positions.data();
  const MeshBounds bounds = meshBounds(*mesh);
  shape->boundsMin = bounds.lower;
  shape->boundsMax = bounds.upper;
  btIndexedMesh part;
  part.m_numTriangles = static_cast<int>(mesh->triangleCount());
  part.m_triangleIndexBase = reinterpret_cast<const unsigned char*>(mesh->indices.data());
  part.m_triangleIndexStride = 3 * sizeof(uint32_t);
  part.m_numVertices = static_cast<int>(mesh->vertexCount());
  part.m_vertexBase = reinterpret_cast<const unsigned char*>(vertices);
  part.m_vertexStride = 3 * sizeof(float);
  part.m_indexType = PHY_INTEGER;  // indices are below 2^31 (checked), so the bits agree
  part.m_vertexType = PHY_FLOAT;
  shape->triangles.addIndexedMesh(part, PHY_INTEGER);
  shape->bvh = std::make_unique<btBvhTriangleMeshShape>(&shape->triangles,
                                                        /*useQuantizedAabbCompression=*/true);
  return shape;
}

void LevelIndex::rebuildTree() {
  tree.clear();
  bool first = true;
  for (auto& [id, entry] : instances) {
    (void)id;
    btVector3 lo, hi;
    toFloatBounds(entry.boundsMin, entry.boundsMax, lo, hi);
    tree.insert(btDbvtVolume::FromMM(lo, hi), &entry);
    boundsMin = first ? entry.boundsMin : boundsMin.cwiseMin(entry.boundsMin);
    boundsMax = first ? entry.boundsMax : boundsMax.cwiseMax(entry.boundsMax);
    first = false;
  }
  treeStale = false;
}

LevelShape::LevelShape(const LevelIndex& index, const Vec3& origin)
    : index_(index), origin_(origin) {
  m_shapeType = kLevelShapeType;
  toFloatBounds(index.boundsMin - origin, index.boundsMax - origin, localMin_, localMax_);
}

template <typename Visit>
void LevelShape::forEachTriangle(const Vec3& lo, const Vec3& hi, Visit&& visit) const {
  if (index_.tree.empty()) return;
  struct TriangleCallback final : btTriangleCallback {
    const InstanceShape* instance = nullptr;
    Vec3 offset;
    Visit* visit = nullptr;
    void processTriangle(btVector3* triangle, int, int triangleIndex) override {
      const Vec3 v[3] = {instance->linear * toVec3(triangle[0]) + offset,
                         instance->linear * toVec3(triangle[1]) + offset,
                         instance->linear * toVec3(triangle[2]) + offset};
      (*visit)(v, triangleIndex);
    }
  };
  struct InstanceCollector final : btDbvt::ICollide {
    const Vec3* lo = nullptr;
    const Vec3* hi = nullptr;
    const Vec3* origin = nullptr;
    TriangleCallback* triangles = nullptr;
    void Process(const btDbvtNode* leaf) override {
      const auto* instance = static_cast<const InstanceShape*>(leaf->data);
      triangles->instance = instance;
      triangles->offset = instance->translation - *origin;
      Vec3 localLo, localHi;
      mapBounds(instance->inverseLinear, -(instance->inverseLinear * triangles->offset), *lo, *hi,
                localLo, localHi);
      instance->meshShape->bvh->processAllTriangles(triangles, toBullet(localLo),
                                                    toBullet(localHi));
    }
  };
  TriangleCallback triangles;
  triangles.visit = &visit;
  InstanceCollector collector;
  collector.lo = &lo;
  collector.hi = &hi;
  collector.origin = &origin_;
  collector.triangles = &triangles;
  btVector3 worldLo, worldHi;
  toFloatBounds(lo + origin_, hi + origin_, worldLo, worldHi);
  index_.tree.collideTVNoStackAlloc(index_.tree.m_root, btDbvtVolume::FromMM(worldLo, worldHi),
                                    stack_, collector);
}

void LevelShape::processAllTriangles(btTriangleCallback* callback, const btVector3& aabbMin,
                                     const btVector3& aabbMax) const {
  forEachTriangle(toVec3(aabbMin), toVec3(aabbMax), [callback](const Vec3(&v)[3], int index) {
    btVector3 triangle[3] = {toBullet(v[0]), toBullet(v[1]), toBullet(v[2])};
    callback->processTriangle(triangle, 0, index);
  });
}

void LevelShape::getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const {
  btTransformAabb(localMin_, localMax_, getMargin(), t, aabbMin, aabbMax);
}

namespace {

class CapsuleLevelAlgorithm final : public btCollisionAlgorithm {
 public:
  CapsuleLevelAlgorithm(const btCollisionAlgorithmConstructionInfo& info,
                        const btCollisionObject* capsule, const btCollisionObject* level,
                        bool capsuleSecond)
      : btCollisionAlgorithm(info),
        manifold_(m_dispatcher->getNewManifold(capsule, level)),
        capsuleSecond_(capsuleSecond) {}
  ~CapsuleLevelAlgorithm() override { m_dispatcher->releaseManifold(manifold_); }

  // The manifold has the capsule as body 0, so points are reported on the level with its
  // normal pointing at the capsule, as Bullet's own convex-concave algorithm does.
  void processCollision(const btCollisionObjectWrapper* body0,
                        const btCollisionObjectWrapper* body1, const btDispatcherInfo&,
                        btManifoldResult* result) override {
    const btCollisionObjectWrapper* capsuleWrap = capsuleSecond_ ? body1 : body0;
    const btCollisionObjectWrapper* levelWrap = capsuleSecond_ ? body0 : body1;
    const auto* capsule = static_cast<const btCapsuleShape*>(capsuleWrap->getCollisionShape());
    const auto* level = static_cast<const LevelShape*>(levelWrap->getCollisionShape());
    result->setPersistentManifold(manifold_);

    // The level's transform is the identity: the capsule's frame is the level's.
    const btTransform& pose = capsuleWrap->getWorldTransform();
    btVector3 axis(0, 0, 0);
    axis[capsule->getUpAxis()] = capsule->getHalfHeight();
    const Vec3 p0 = toVec3(pose * -axis), p1 = toVec3(pose * axis);
    const double radius = capsule->getRadius();
    const double reach =
        radius + manifold_->getContactBreakingThreshold() + result->m_closestPointDistanceThreshold;
    const Vec3 extent = Vec3::Constant(reach);
    level->forEachTriangle(
        p0.cwiseMin(p1) - extent, p0.cwiseMax(p1) + extent, [&](const Vec3(&v)[3], int) {
          CapsuleContact contact;
          if (capsuleTriangleContact(p0, p1, radius, reach, v, contact))
            result->addContactPoint(toBullet(contact.normal), toBullet(contact.point),
                                    static_cast<btScalar>(contact.depth));
        });
    result->refreshContactPoints();
  }

  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;  // the discrete world's continuous collision sweeps through processAllTriangles
  }

  void getAllContactManifolds(btManifoldArray& manifolds) override {
    manifolds.push_back(manifold_);
  }

 private:
  btPersistentManifold* manifold_;
  bool capsuleSecond_;
};

}  // namespace

btCollisionAlgorithm* CapsuleLevelCreateFunc::CreateCollisionAlgorithm(
    btCollisionAlgorithmConstructionInfo& info, const btCollisionObjectWrapper* body0,
    const btCollisionObjectWrapper* body1) {
  void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(CapsuleLevelAlgorithm));
  const btCollisionObject* capsule = (m_swapped ? body1 : body0)->getCollisionObject();
  const btCollisionObject* level = (m_swapped ? body0 : body1)->getCollisionObject();
  return new (memory) CapsuleLevelAlgorithm(info, capsule, level, m_swapped);
}

btDefaultCollisionConstructionInfo smallPools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 16;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
  return info;
}

StepWorld::StepWorld(const LevelIndex& index, const Vec3& origin,
                     btCollisionConfiguration* configuration, btConstraintSolver* solver,
                     btCollisionAlgorithmCreateFunc* capsuleFirst,
                     btCollisionAlgorithmCreateFunc* capsuleSecond)
    : level(index, origin),
      dispatcher(configuration),
      world(&dispatcher, &broadphase, solver, configuration) {
  dispatcher.registerCollisionCreateFunc(CAPSULE_SHAPE_PROXYTYPE, kLevelShapeType, capsuleFirst);
  dispatcher.registerCollisionCreateFunc(kLevelShapeType, CAPSULE_SHAPE_PROXYTYPE, capsuleSecond);
}

void StepWorld::addLevelObject() {
  levelObject.setCollisionShape(&level);
  levelObject.setCollisionFlags(levelObject.getCollisionFlags() |
                                btCollisionObject::CF_STATIC_OBJECT);
  levelObject.forceActivationState(ISLAND_SLEEPING);
  world.addCollisionObject(&levelObject, btBroadphaseProxy::StaticFilter,
                           btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
}

}  // namespace cinetrack::bullet
