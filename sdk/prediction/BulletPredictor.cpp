// SPDX-License-Identifier: MIT
#include "sdk/prediction/BulletPredictor.h"

#include <btBulletDynamicsCommon.h>
#include <BulletCollision/BroadphaseCollision/btDbvt.h>
#include <LinearMath/btAabbUtil2.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <new>
#include <string>
#include <unordered_map>
#include <vector>

#include "sdk/prediction/ConstantVelocityPredictor.h"

namespace cinetrack {
namespace {

// Samples that would need more than this many substeps are rounded down, not up: dt over
// maxSubstep is often an integer that floating point misses by an ulp.
constexpr double kSubstepRatioSlack = 1e-9;
// Below this |det| relative to the columns' lengths, a 3x3 part counts as singular.
constexpr double kSingularTolerance = 1e-12;
// Bullet has no shape type of its own for "a whole instanced scene"; this concave type is
// unused by Bullet itself, so no built-in algorithm or query treats it specially.
constexpr int kLevelShapeType = FAST_CONCAVE_MESH_PROXYTYPE;

btVector3 toBullet(const Vec3& v) {
  return {static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
          static_cast<btScalar>(v.z())};
}

Vec3 toVec3(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

Vec3 horizontal(const Vec3& v) { return {v.x(), 0.0, v.z()}; }

// Right-handed about +Y: a positive angle is counter-clockwise seen from above, so
// forward (-Z) turns towards -X, the target's left.
Vec3 turnAboutUp(const Vec3& v, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * v.x() + s * v.z(), 0.0, -s * v.x() + c * v.z()};
}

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

// The axis-aligned box enclosing box [lo, hi] mapped by x -> linear x + offset.
void mapBounds(const Mat3& linear, const Vec3& offset, const Vec3& lo, const Vec3& hi, Vec3& outLo,
               Vec3& outHi) {
  const Vec3 centre = linear * (0.5 * (lo + hi)) + offset;
  const Vec3 half = linear.cwiseAbs() * (0.5 * (hi - lo));
  outLo = centre - half;
  outHi = centre + half;
}

// --- Meshes ------------------------------------------------------------------------------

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

// --- Capsule against triangle ------------------------------------------------------------
// Bullet answers a capsule touching a triangle with GJK, about 20 support-point queries
// per triangle per substep, and walks every collision object of the world several times
// per substep; with a few hundred instances that was most of a prediction. The capsule
// here meets the level through one algorithm of ours: a tree over the instances' bounds,
// each nearby instance's BVH, and the exact closest points between the capsule's axis and
// each triangle. One contact per triangle, as GJK gives.

// Ericson, Real-Time Collision Detection, 5.1.5: the triangle's point nearest p.
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denominator = 1.0 / (va + vb + vc);
  return a + ab * (vb * denominator) + ac * (vc * denominator);
}

// Ericson 5.1.9: the closest points of segments p0-p1 and q0-q1.
void closestBetweenSegments(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                            Vec3& onP, Vec3& onQ) {
  constexpr double kTiny = 1e-18;
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  if (a <= kTiny && e <= kTiny) {
  } else if (a <= kTiny) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kTiny) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denominator = a * e - b * b;
      s = denominator > 0 ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  onP = p0 + d1 * s;
  onQ = q0 + d2 * t;
}

struct CapsuleContact {
  Vec3 normal;  // on the triangle, pointing at the capsule
  Vec3 point;   // on the triangle
  double depth;  // signed distance between the surfaces, negative when they overlap
};

// The contact between the capsule with axis p0-p1 and a triangle, when their surfaces are
// closer than reach - radius.
bool capsuleTriangleContact(const Vec3& p0, const Vec3& p1, double radius, double reach,
                            const Vec3 (&v)[3], CapsuleContact& contact) {
  const Vec3 faceNormal = (v[1] - v[0]).cross(v[2] - v[0]);
  const double twiceArea = faceNormal.norm();
  if (!(twiceArea > 1e-12)) return false;  // degenerate: its neighbours carry the surface
  const Vec3 n = faceNormal / twiceArea;
  const double h0 = n.dot(p0 - v[0]), h1 = n.dot(p1 - v[0]);
  if ((h0 > reach && h1 > reach) || (h0 < -reach && h1 < -reach)) return false;

  if ((h0 > 0) != (h1 > 0) && h0 != h1) {
    // The axis may pierce the face (only after a step that outran the contacts): if it
    // does, push out along the face normal, on the side needing the shorter push.
    const Vec3 hit = p0 + (p1 - p0) * (h0 / (h0 - h1));
    if ((closestOnTriangle(hit, v[0], v[1], v[2]) - hit).squaredNorm() < 1e-18) {
      const double pushAlong = -std::min(h0, h1), pushAgainst = std::max(h0, h1);
      contact.normal = pushAlong <= pushAgainst ? n : Vec3(-n);
      contact.point = hit;
      contact.depth = -(std::min(pushAlong, pushAgainst) + radius);
      return true;
    }
  }

  // Not crossing, and both ends above the face (a capsule standing on a floor, or along a
  // wall): the nearer end and its foot on the face are the closest pair.
  const auto above = [&](const Vec3& p) {
    for (int edge = 0; edge < 3; ++edge)
      if (n.dot((v[(edge + 1) % 3] - v[edge]).cross(p - v[edge])) < 0) return false;
    return true;
  };
  if (above(p0) && above(p1)) {
    const bool first = std::abs(h0) <= std::abs(h1);
    const double h = first ? h0 : h1;
    const double distance = std::abs(h);
    if (distance > reach) return false;
    if (distance > 1e-9) {
      contact.normal = h > 0 ? n : Vec3(-n);
      contact.point = (first ? p0 : p1) - h * n;
      contact.depth = distance - radius;
      return true;
    }
  }

  // Otherwise the closest pair joins an end to the triangle or the axis to an edge.
  Vec3 onAxis = p0;
  Vec3 onTriangle = closestOnTriangle(p0, v[0], v[1], v[2]);
  double best = (onAxis - onTriangle).squaredNorm();
  const auto consider = [&](const Vec3& a, const Vec3& t) {
    const double d = (a - t).squaredNorm();
    if (d < best) {
      best = d;
      onAxis = a;
      onTriangle = t;
    }
  };
  consider(p1, closestOnTriangle(p1, v[0], v[1], v[2]));
  for (int edge = 0; edge < 3; ++edge) {
    Vec3 a, t;
    closestBetweenSegments(p0, p1, v[edge], v[(edge + 1) % 3], a, t);
    consider(a, t);
  }
  if (best > reach * reach) return false;
  const double distance = std::sqrt(best);
  // Touching the axis itself leaves no direction between the points: use the face's.
  contact.normal = distance > 1e-9 ? Vec3((onAxis - onTriangle) / distance)
                                   : Vec3(h0 + h1 >= 0 ? n : Vec3(-n));
  contact.point = onTriangle;
  contact.depth = distance - radius;
  return true;
}

// --- The level ----------------------------------------------------------------------------

// Every collidable instance, in id order, with a tree over their world bounds. Rebuilt
// from scratch (in id order) whenever an instance changes, so its layout, and with it the
// order contacts are found in, depends only on the snapshot.
struct LevelIndex {
  std::map<InstanceId, InstanceShape> instances;
  btDbvt tree;
  bool treeStale = true;
  Vec3 boundsMin = Vec3::Zero();  // world space, of all instances
  Vec3 boundsMax = Vec3::Zero();

  void rebuildTree() {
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
};

// The level as Bullet sees it for one prediction: a static concave shape in the frame
// centred on the target's start (origin). Contacts come from CapsuleLevelAlgorithm;
// processAllTriangles serves Bullet's own queries (continuous collision's sweeps).
class LevelShape final : public btConcaveShape {
 public:
  LevelShape(const LevelIndex& index, const Vec3& origin) : index_(index), origin_(origin) {
    m_shapeType = kLevelShapeType;
    toFloatBounds(index.boundsMin - origin, index.boundsMax - origin, localMin_, localMax_);
  }

  // Calls visit(v, triangleIndex) with each triangle v (in this frame, double) of the
  // instances whose bounds meet box [lo, hi] (this frame), culled by each mesh's BVH
  // against the box mapped into the mesh's own coordinates.
  template <typename Visit>
  void forEachTriangle(const Vec3& lo, const Vec3& hi, Visit&& visit) const {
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
        mapBounds(instance->inverseLinear, -(instance->inverseLinear * triangles->offset), *lo,
                  *hi, localLo, localHi);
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

  void processAllTriangles(btTriangleCallback* callback, const btVector3& aabbMin,
                           const btVector3& aabbMax) const override {
    forEachTriangle(toVec3(aabbMin), toVec3(aabbMax), [callback](const Vec3(&v)[3], int index) {
      btVector3 triangle[3] = {toBullet(v[0]), toBullet(v[1]), toBullet(v[2])};
      callback->processTriangle(triangle, 0, index);
    });
  }

  void getAabb(const btTransform& t, btVector3& aabbMin, btVector3& aabbMax) const override {
    btTransformAabb(localMin_, localMax_, getMargin(), t, aabbMin, aabbMax);
  }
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
  void processCollision(const btCollisionObjectWrapper* body0, const btCollisionObjectWrapper* body1,
                        const btDispatcherInfo&, btManifoldResult* result) override {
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
    const double reach = radius + manifold_->getContactBreakingThreshold() +
                         result->m_closestPointDistanceThreshold;
    const Vec3 extent = Vec3::Constant(reach);
    level->forEachTriangle(p0.cwiseMin(p1) - extent, p0.cwiseMax(p1) + extent,
                           [&](const Vec3(&v)[3], int) {
                             CapsuleContact contact;
                             if (capsuleTriangleContact(p0, p1, radius, reach, v, contact))
                               result->addContactPoint(toBullet(contact.normal),
                                                       toBullet(contact.point),
                                                       static_cast<btScalar>(contact.depth));
                           });
    result->refreshContactPoints();
  }

  btScalar calculateTimeOfImpact(btCollisionObject*, btCollisionObject*, const btDispatcherInfo&,
                                 btManifoldResult*) override {
    return 1;  // the discrete world's continuous collision sweeps through processAllTriangles
  }

  void getAllContactManifolds(btManifoldArray& manifolds) override { manifolds.push_back(manifold_); }

 private:
  btPersistentManifold* manifold_;
  bool capsuleSecond_;
};

struct CapsuleLevelCreateFunc final : btCollisionAlgorithmCreateFunc {
  explicit CapsuleLevelCreateFunc(bool capsuleSecond) { m_swapped = capsuleSecond; }

  btCollisionAlgorithm* CreateCollisionAlgorithm(btCollisionAlgorithmConstructionInfo& info,
                                                 const btCollisionObjectWrapper* body0,
                                                 const btCollisionObjectWrapper* body1) override {
    void* memory = info.m_dispatcher1->allocateCollisionAlgorithm(sizeof(CapsuleLevelAlgorithm));
    const btCollisionObject* capsule = (m_swapped ? body1 : body0)->getCollisionObject();
    const btCollisionObject* level = (m_swapped ? body0 : body1)->getCollisionObject();
    return new (memory) CapsuleLevelAlgorithm(info, capsule, level, m_swapped);
  }
};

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
            btCollisionAlgorithmCreateFunc* capsuleSecond)
      : level(index, origin),
        dispatcher(configuration),
        world(&dispatcher, &broadphase, solver, configuration) {
    dispatcher.registerCollisionCreateFunc(CAPSULE_SHAPE_PROXYTYPE, kLevelShapeType, capsuleFirst);
    dispatcher.registerCollisionCreateFunc(kLevelShapeType, CAPSULE_SHAPE_PROXYTYPE, capsuleSecond);
  }
};

// Bullet's defaults pool 4096 manifolds and algorithms (some 4 MB, cleared at
// construction); one capsule against one level uses a handful, and overflow falls back to
// the heap.
btDefaultCollisionConstructionInfo smallPools() {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = 16;
  info.m_defaultMaxCollisionAlgorithmPoolSize = 16;
  return info;
}

}  // namespace

struct BulletPredictor::Physics {
  explicit Physics(const BulletPredictorConfig& config)
      : collisionConfiguration(smallPools()),
        capsule(static_cast<btScalar>(config.capsuleRadius),
                static_cast<btScalar>(config.capsuleHeight - 2.0 * config.capsuleRadius)) {}

  Status sync(const SceneSnapshot* scene);
  Status buildInstance(InstanceShape& entry, InstanceId id, MeshId meshId,
                       const MeshDataPtr& mesh, const Mat4& transform);
  Result<MeshShape*> meshShapeFor(MeshId meshId, const MeshDataPtr& mesh);
  void simulate(const BulletPredictorConfig& config, const PredictionInput& input,
                Prediction& out);

  // Kept between predictions: they hold no simulation state (the solver's one seed is
  // reset each time), only pools and shapes.
  btDefaultCollisionConfiguration collisionConfiguration;
  btSequentialImpulseConstraintSolver solver;
  btCapsuleShape capsule;
  CapsuleLevelCreateFunc capsuleFirst{false};
  CapsuleLevelCreateFunc capsuleSecond{true};
  LevelIndex level;
  std::unordered_map<const MeshData*, std::unique_ptr<MeshShape>> meshShapes;
  uint64_t pass = 0;
  uint64_t bvhBuilds = 0;
};

Status validateBulletPredictorConfig(const BulletPredictorConfig& config) {
  const auto bad = [](const char* field, const std::string& why, double value) {
    return invalidArgument(std::string(field) + ": " + why + ", got " + std::to_string(value));
  };
  if (!std::isfinite(config.capsuleRadius) || !(config.capsuleRadius > 0.0))
    return bad("capsule_radius", "must be positive and finite", config.capsuleRadius);
  if (!std::isfinite(config.capsuleHeight) || !(config.capsuleHeight >= 2.0 * config.capsuleRadius))
    return bad("capsule_height", "must be finite and at least twice the radius",
               config.capsuleHeight);
  if (!std::isfinite(config.maxAcceleration) || !(config.maxAcceleration > 0.0))
    return bad("max_acceleration", "must be positive and finite", config.maxAcceleration);
  if (!std::isfinite(config.gravity) || !(config.gravity >= 0.0))
    return bad("gravity", "must be finite and not negative", config.gravity);
  if (!std::isfinite(config.maxSubstep) || !(config.maxSubstep > 0.0) || config.maxSubstep > 1.0)
    return bad("max_substep", "must be in (0, 1] s", config.maxSubstep);
  if (config.maxSubstepsPerPrediction < 1)
    return bad("max_substeps_per_prediction", "must be at least 1",
               config.maxSubstepsPerPrediction);
  return Status::ok();
}

BulletPredictor::BulletPredictor(const BulletPredictorConfig& config)
    : config_(config), configStatus_(validateBulletPredictorConfig(config)) {
  if (configStatus_) physics_ = std::make_unique<Physics>(config_);
}

BulletPredictor::~BulletPredictor() = default;

size_t BulletPredictor::cachedBvhCount() const { return physics_ ? physics_->meshShapes.size() : 0; }

uint64_t BulletPredictor::bvhBuildCount() const { return physics_ ? physics_->bvhBuilds : 0; }

Result<MeshShape*> BulletPredictor::Physics::meshShapeFor(MeshId meshId, const MeshDataPtr& mesh) {
  auto found = meshShapes.find(mesh.get());
  if (found != meshShapes.end()) return found->second.get();
  auto built = buildMeshShape(meshId, mesh);
  if (!built) return built.status();
  ++bvhBuilds;
  MeshShape* shape = built.value().get();
  meshShapes.emplace(mesh.get(), std::move(built.value()));
  return shape;
}

Status BulletPredictor::Physics::buildInstance(InstanceShape& entry, InstanceId id, MeshId meshId,
                                               const MeshDataPtr& mesh, const Mat4& transform) {
  const std::string name = "instance " + std::to_string(id);
  if (!transform.allFinite()) return invalidArgument(name + ": transform is not finite");
  const Mat3 linear = transform.topLeftCorner<3, 3>();
  const double columns = linear.col(0).norm() * linear.col(1).norm() * linear.col(2).norm();
  if (!(std::abs(linear.determinant()) > kSingularTolerance * columns))
    return invalidArgument(name + ": the 3x3 part of the transform is singular");
  auto meshShape = meshShapeFor(meshId, mesh);
  if (!meshShape) return meshShape.status();

  entry.mesh = mesh;
  entry.transform = transform;
  entry.meshShape = meshShape.value();
  entry.linear = linear;
  entry.inverseLinear = linear.inverse();
  entry.translation = transform.topRightCorner<3, 1>();
  mapBounds(linear, entry.translation, entry.meshShape->boundsMin, entry.meshShape->boundsMax,
            entry.boundsMin, entry.boundsMax);
  return Status::ok();
}

Status BulletPredictor::Physics::sync(const SceneSnapshot* scene) {
  ++pass;
  if (scene) {
    for (const auto& [id, record] : scene->instances) {
      if (record.flags & kInstanceNotOccluder) continue;  // the target itself
      const auto meshIt = scene->meshes.find(record.mesh);
      if (meshIt == scene->meshes.end() || !meshIt->second)
        return invalidArgument("instance " + std::to_string(id) + ": mesh " +
                               std::to_string(record.mesh) + " is not in the snapshot");
      auto [it, added] = level.instances.try_emplace(id);
      InstanceShape& entry = it->second;
      if (added || entry.mesh != meshIt->second || entry.transform != record.transform) {
        level.treeStale = true;
        Status built = buildInstance(entry, id, record.mesh, meshIt->second, record.transform);
        if (!built) {
          level.instances.erase(it);
          return built;
        }
      }
      entry.lastUsedPass = pass;
      entry.meshShape->lastUsedPass = pass;
    }
  }
  for (auto it = level.instances.begin(); it != level.instances.end();) {
    if (it->second.lastUsedPass == pass) {
      ++it;
    } else {
      it = level.instances.erase(it);
      level.treeStale = true;
    }
  }
  for (auto it = meshShapes.begin(); it != meshShapes.end();)
    it = it->second->lastUsedPass == pass ? std::next(it) : meshShapes.erase(it);
  if (level.treeStale) level.rebuildTree();
  return Status::ok();
}

void BulletPredictor::Physics::simulate(const BulletPredictorConfig& config,
                                        const PredictionInput& input, Prediction& out) {
  // Everything happens relative to the start position (see the header).
  const Vec3 origin = input.position;
  const bool groundOnly = level.instances.empty() && config.groundWithoutGeometry;

  // Substeps: equal ones dividing dt, no longer than maxSubstep, within the budget.
  const long long steps = input.steps;
  const long long budget = config.maxSubstepsPerPrediction;
  const double wanted = std::max(1.0, std::ceil(input.dt / config.maxSubstep - kSubstepRatioSlack));
  const long long affordable = std::max(1LL, budget / steps);
  const long long substepsPerSample =
      wanted < static_cast<double>(affordable) ? static_cast<long long>(wanted) : affordable;
  const long long simulatedSamples = std::min(steps, budget / substepsPerSample);
  const double substep = input.dt / static_cast<double>(substepsPerSample);

  const btScalar halfHeight = static_cast<btScalar>(0.5 * config.capsuleHeight);
  btRigidBody::btRigidBodyConstructionInfo info(1.0f, nullptr, &capsule, btVector3(0, 0, 0));
  info.m_startWorldTransform = btTransform(btMatrix3x3::getIdentity(), btVector3(0, halfHeight, 0));
  info.m_friction = 0;  // slides along walls instead of sticking to them
  info.m_restitution = 0;
  // Declared before the world: the world's destructor still reaches the body's proxy.
  btRigidBody body(info);
  body.setAngularFactor(0);  // stays upright
  body.setFlags(0);          // and so needs no gyroscopic term
  body.forceActivationState(DISABLE_DEACTIVATION);
  // Continuous collision only for motions longer than the radius per substep (a long
  // fall), where the capsule could otherwise pass through a thin floor.
  body.setCcdMotionThreshold(static_cast<btScalar>(config.capsuleRadius));
  body.setCcdSweptSphereRadius(static_cast<btScalar>(0.9 * config.capsuleRadius));
  const Vec3 startVelocity = groundOnly ? horizontal(input.velocity) : input.velocity;
  body.setLinearVelocity(toBullet(startVelocity));

  solver.reset();
  StepWorld step(level, origin, &collisionConfiguration, &solver, &capsuleFirst, &capsuleSecond);
  btDiscreteDynamicsWorld& world = step.world;
  world.setGravity(btVector3(0, groundOnly ? 0 : -static_cast<btScalar>(config.gravity), 0));
  world.setForceUpdateAllAabbs(false);  // the level never moves
  if (!level.instances.empty()) {
    step.levelObject.setCollisionShape(&step.level);
    step.levelObject.setCollisionFlags(step.levelObject.getCollisionFlags() |
                                       btCollisionObject::CF_STATIC_OBJECT);
    step.levelObject.forceActivationState(ISLAND_SLEEPING);
    world.addCollisionObject(&step.levelObject, btBroadphaseProxy::StaticFilter,
                             btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  }
  world.addRigidBody(&body);

  const Vec3 desired = horizontal(input.desiredVelocity);
  const Vec3 steerStart = desired.norm() > ConstantVelocityPredictor::kRestSpeed
                              ? desired
                              : horizontal(input.velocity);
  const double maxDeltaV = config.maxAcceleration * substep;
  const btScalar bulletSubstep = static_cast<btScalar>(substep);

  const auto base = [&]() {
    const btVector3& centre = body.getWorldTransform().getOrigin();
    return Vec3(origin.x() + static_cast<double>(centre.x()),
                origin.y() + (static_cast<double>(centre.y()) - static_cast<double>(halfHeight)),
                origin.z() + static_cast<double>(centre.z()));
  };

  out.positions[0] = input.position;
  long long substepIndex = 0;
  for (long long k = 1; k <= simulatedSamples; ++k) {
    for (long long s = 0; s < substepsPerSample; ++s, ++substepIndex) {
      // The steered direction at the middle of the substep.
      const double t = (static_cast<double>(substepIndex) + 0.5) * substep;
      const Vec3 steered = turnAboutUp(steerStart, input.yawRate * t);
      const btVector3 velocity = body.getLinearVelocity();
      Vec3 change(steered.x() - velocity.x(), 0.0, steered.z() - velocity.z());
      const double changeNorm = change.norm();
      if (changeNorm > maxDeltaV) change *= maxDeltaV / changeNorm;
      const btScalar vertical = groundOnly ? 0 : velocity.y();
      body.setLinearVelocity(btVector3(velocity.x() + static_cast<btScalar>(change.x()), vertical,
                                       velocity.z() + static_cast<btScalar>(change.z())));
      // maxSubSteps 0: exactly one step of this length, no accumulator whose rounding
      // could make it zero or two.
      world.stepSimulation(bulletSubstep, 0, bulletSubstep);
    }
    out.positions[static_cast<size_t>(k)] = base();
  }

  if (simulatedSamples < steps) {
    // Over budget: the rest of the horizon at the last simulated velocity.
    const Vec3 v = toVec3(body.getLinearVelocity());
    const Vec3 last = out.positions[static_cast<size_t>(simulatedSamples)];
    const Vec3 velocity = groundOnly ? horizontal(v) : v;
    for (long long k = simulatedSamples + 1; k <= steps; ++k)
      out.positions[static_cast<size_t>(k)] =
          last + velocity * (static_cast<double>(k - simulatedSamples) * input.dt);
    out.usedFallback = true;
  }
}

Status BulletPredictor::run(const PredictionInput& input, const SceneSnapshot* scene,
                            Prediction& out) {
  if (!configStatus_) return configStatus_;
  try {
    Status synced = physics_->sync(scene);
    if (!synced) return synced;
    physics_->simulate(config_, input, out);
  } catch (const std::bad_alloc&) {
    return {StatusCode::OutOfMemory, "bullet predictor: out of memory building the world"};
  }
  // A solver blow-up must not reach the planner as NaN positions.
  for (const Vec3& p : out.positions) {
    if (!p.allFinite()) {
      ConstantVelocityPredictor::extrapolate(input, out);
      out.usedFallback = true;
      break;
    }
  }
  return Status::ok();
}

}  // namespace cinetrack
