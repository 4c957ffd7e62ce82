// SPDX-License-Identifier: MIT
#include "sdk/prediction/BulletPredictor.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <string>
#include <unordered_map>

#include "sdk/prediction/BulletLevel.h"
#include "sdk/prediction/ConstantVelocityPredictor.h"

namespace cinetrack {

using bullet::CapsuleLevelCreateFunc;
using bullet::InstanceShape;
using bullet::LevelIndex;
using bullet::MeshShape;
using bullet::StepWorld;
using bullet::toBullet;
using bullet::toVec3;

namespace {

// Samples that would need more than this many substeps are rounded down, not up: dt over
// maxSubstep is often an integer that floating point misses by an ulp.
constexpr double kSubstepRatioSlack = 1e-9;
// Below this |det| relative to the columns' lengths, a 3x3 part counts as singular.
constexpr double kSingularTolerance = 1e-12;

Vec3 horizontal(const Vec3& v) {
  return {v.x(), 0.0, v.z()};
}

// Right-handed about +Y: a positive angle is counter-clockwise seen from above, so
// forward (-Z) turns towards -X, the target's left.
Vec3 turnAboutUp(const Vec3& v, double angle) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * v.x() + s * v.z(), 0.0, -s * v.x() + c * v.z()};
}

// How a prediction's horizon is cut into physics substeps: equal ones dividing dt, no
// longer than maxSubstep, as many as the substep budget affords.
struct SubstepPlan {
  long long substepsPerSample = 1;
  long long simulatedSamples = 0;  // the samples within the budget; the rest are extrapolated
  double substep = 0.0;            // s
};

SubstepPlan planSubsteps(const BulletPredictorConfig& config, const PredictionInput& input) {
  const long long steps = input.steps;
  const long long budget = config.maxSubstepsPerPrediction;
  const double wanted = std::max(1.0, std::ceil(input.dt / config.maxSubstep - kSubstepRatioSlack));
  const long long affordable = std::max(1LL, budget / steps);
  SubstepPlan plan;
  plan.substepsPerSample =
      wanted < static_cast<double>(affordable) ? static_cast<long long>(wanted) : affordable;
  plan.simulatedSamples = std::min(steps, budget / plan.substepsPerSample);
  plan.substep = input.dt / static_cast<double>(plan.substepsPerSample);
  return plan;
}

// The capsule body: unit mass, standing with its bottom at the frame's origin, and
// frictionless, so that it slides along walls instead of sticking to them.
btRigidBody::btRigidBodyConstructionInfo capsuleBodyInfo(btCapsuleShape& capsule,
                                                         btScalar halfHeight) {
  btRigidBody::btRigidBodyConstructionInfo info(1.0f, nullptr, &capsule, btVector3(0, 0, 0));
  info.m_startWorldTransform = btTransform(btMatrix3x3::getIdentity(), btVector3(0, halfHeight, 0));
  info.m_friction = 0;
  info.m_restitution = 0;
  return info;
}

void setUpCapsuleBody(btRigidBody& body, const BulletPredictorConfig& config,
                      const Vec3& startVelocity) {
  body.setAngularFactor(0);  // stays upright
  body.setFlags(0);          // and so needs no gyroscopic term
  body.forceActivationState(DISABLE_DEACTIVATION);
  // Continuous collision only for motions longer than the radius per substep (a long
  // fall), where the capsule could otherwise pass through a thin floor.
  body.setCcdMotionThreshold(static_cast<btScalar>(config.capsuleRadius));
  body.setCcdSweptSphereRadius(static_cast<btScalar>(0.9 * config.capsuleRadius));
  body.setLinearVelocity(toBullet(startVelocity));
}

// The steering of BulletPredictor::run's contract, applied before each substep.
struct Steering {
  Vec3 start;              // the steered velocity at t0, horizontal
  double yawRate = 0.0;    // rad/s about +Y
  double maxDeltaV = 0.0;  // the most the horizontal velocity changes in one substep, m/s
  double substep = 0.0;    // s
  bool groundOnly = false;

  Steering(const BulletPredictorConfig& config, const PredictionInput& input, double substepLength,
           bool withoutGravity)
      : yawRate(input.yawRate),
        maxDeltaV(config.maxAcceleration * substepLength),
        substep(substepLength),
        groundOnly(withoutGravity) {
    const Vec3 desired = horizontal(input.desiredVelocity);
    start = desired.norm() > ConstantVelocityPredictor::kRestSpeed ? desired
                                                                   : horizontal(input.velocity);
  }

  void apply(btRigidBody& body, long long substepIndex) const {
    // The steered direction at the middle of the substep.
    const double t = (static_cast<double>(substepIndex) + 0.5) * substep;
    const Vec3 steered = turnAboutUp(start, yawRate * t);
    const btVector3 velocity = body.getLinearVelocity();
    Vec3 change(steered.x() - velocity.x(), 0.0, steered.z() - velocity.z());
    const double changeNorm = change.norm();
    if (changeNorm > maxDeltaV) change *= maxDeltaV / changeNorm;
    const btScalar vertical = groundOnly ? 0 : velocity.y();
    body.setLinearVelocity(btVector3(velocity.x() + static_cast<btScalar>(change.x()), vertical,
                                     velocity.z() + static_cast<btScalar>(change.z())));
  }
};

// The target position (the capsule's bottom) in world space.
Vec3 footPosition(const btRigidBody& body, const Vec3& origin, btScalar halfHeight) {
  const btVector3& centre = body.getWorldTransform().getOrigin();
  return Vec3(origin.x() + static_cast<double>(centre.x()),
              origin.y() + (static_cast<double>(centre.y()) - static_cast<double>(halfHeight)),
              origin.z() + static_cast<double>(centre.z()));
}

// Over budget: the samples after the simulated ones at the last simulated velocity.
void extrapolateBeyondBudget(const btRigidBody& body, bool groundOnly, long long simulatedSamples,
                             const PredictionInput& input, Prediction& out) {
  const Vec3 v = toVec3(body.getLinearVelocity());
  const Vec3 last = out.positions[static_cast<size_t>(simulatedSamples)];
  const Vec3 velocity = groundOnly ? horizontal(v) : v;
  for (long long k = simulatedSamples + 1; k <= input.steps; ++k)
    out.positions[static_cast<size_t>(k)] =
        last + velocity * (static_cast<double>(k - simulatedSamples) * input.dt);
  out.usedFallback = true;
}

}  // namespace

struct BulletPredictor::Physics {
  explicit Physics(const BulletPredictorConfig& config)
      : collisionConfiguration(bullet::smallPools()),
        capsule(static_cast<btScalar>(config.capsuleRadius),
                static_cast<btScalar>(config.capsuleHeight - 2.0 * config.capsuleRadius)) {}

  Status sync(const SceneSnapshot* scene);
  Status buildInstance(InstanceShape& entry, InstanceId id, MeshId meshId, const MeshDataPtr& mesh,
                       const Mat4& transform);
  Result<MeshShape*> meshShapeFor(MeshId meshId, const MeshDataPtr& mesh);
  void simulate(const BulletPredictorConfig& config, const PredictionInput& input, Prediction& out);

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

size_t BulletPredictor::cachedBvhCount() const {
  return physics_ ? physics_->meshShapes.size() : 0;
}

uint64_t BulletPredictor::bvhBuildCount() const {
  return physics_ ? physics_->bvhBuilds : 0;
}

Result<MeshShape*> BulletPredictor::Physics::meshShapeFor(MeshId meshId, const MeshDataPtr& mesh) {
  auto found = meshShapes.find(mesh.get());
  if (found != meshShapes.end()) return found->second.get();
  auto built = bullet::buildMeshShape(meshId, mesh);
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
  bullet::mapBounds(linear, entry.translation, entry.meshShape->boundsMin,
                    entry.meshShape->boundsMax, entry.boundsMin, entry.boundsMax);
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
  const SubstepPlan plan = planSubsteps(config, input);

  const btScalar halfHeight = static_cast<btScalar>(0.5 * config.capsuleHeight);
  // Declared before the world: the world's destructor still reaches the body's proxy.
  btRigidBody body(capsuleBodyInfo(capsule, halfHeight));
  setUpCapsuleBody(body, config, groundOnly ? horizontal(input.velocity) : input.velocity);

  solver.reset();
  StepWorld step(level, origin, &collisionConfiguration, &solver, &capsuleFirst, &capsuleSecond);
  btDiscreteDynamicsWorld& world = step.world;
  world.setGravity(btVector3(0, groundOnly ? 0 : -static_cast<btScalar>(config.gravity), 0));
  world.setForceUpdateAllAabbs(false);  // the level never moves
  if (!level.instances.empty()) step.addLevelObject();
  world.addRigidBody(&body);

  const Steering steering(config, input, plan.substep, groundOnly);
  const btScalar bulletSubstep = static_cast<btScalar>(plan.substep);
  out.positions[0] = input.position;
  long long substepIndex = 0;
  for (long long k = 1; k <= plan.simulatedSamples; ++k) {
    for (long long s = 0; s < plan.substepsPerSample; ++s, ++substepIndex) {
      steering.apply(body, substepIndex);
      // maxSubSteps 0: exactly one step of this length, no accumulator whose rounding
      // could make it zero or two.
      world.stepSimulation(bulletSubstep, 0, bulletSubstep);
    }
    out.positions[static_cast<size_t>(k)] = footPosition(body, origin, halfHeight);
  }
  if (plan.simulatedSamples < input.steps)
    extrapolateBeyondBudget(body, groundOnly, plan.simulatedSamples, input, out);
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
