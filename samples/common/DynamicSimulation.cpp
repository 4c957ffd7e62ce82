// SPDX-License-Identifier: MIT
#include "samples/common/DynamicSimulation.h"

#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <new>
#include <string>

#include "samples/common/FallingBoxSpawner.h"
#include "samples/common/PathMover.h"
#include "samples/common/SampleRandom.h"

namespace ctsamples {
namespace {

constexpr uint64_t kSlideTag = 0x736C696465ull;  // "slide": the streams of sliding objects

btVector3 toBullet(const Vec3& v) {
  return btVector3(static_cast<btScalar>(v.x()), static_cast<btScalar>(v.y()),
                   static_cast<btScalar>(v.z()));
}
Vec3 fromBullet(const btVector3& v) {
  return Vec3(v.x(), v.y(), v.z());
}

btTransform toBullet(const Vec3& position, const Eigen::Matrix3d& rotation) {
  btMatrix3x3 basis;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) basis[r][c] = static_cast<btScalar>(rotation(r, c));
  return btTransform(basis, toBullet(position));
}

}  // namespace

struct DynamicSimulation::World {
  struct FallingBox {
    size_t instance;
    int group;
    int index;
    Vec3 size;
    btRigidBody* body;
    uint64_t throws;
    double thrownAt;
    double lifetime;
  };
  struct Slider {
    size_t instance;
    const SceneObject* object;
    Eigen::Matrix3d rotation;
    btRigidBody* body;
    btDefaultMotionState* motion;
    SampleRandom random;
    double offset;
    double goal;
    double speed;
    double pauseLeft;
  };
  struct Mover {
    size_t instance;
    const SceneObject* object;
    Eigen::Matrix3d rotation;
    btDefaultMotionState* motion;
    PathRoute route;
    double startS;  // route time at time 0
  };

  // Declared in the order Bullet needs them built; ~World takes the bodies out first.
  btDefaultCollisionConfiguration configuration;
  btCollisionDispatcher dispatcher{&configuration};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &configuration};
  std::vector<std::unique_ptr<btTriangleMesh>> triangleMeshes;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motionStates;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  DynamicSection dynamic;  // a copy: the simulation outlives no one, but owns its inputs
  std::vector<SceneObject> objects;
  std::vector<FallingBox> boxes;
  std::vector<Slider> sliders;
  std::vector<Mover> movers;
  // The avatar's kinematic capsule, if any: its motion state, the centre offset from the
  // feet, and where the feet were and will be at the end of the frame being advanced.
  btDefaultMotionState* avatarMotion = nullptr;
  Vec3 avatarCentreOffset = Vec3::Zero();
  Vec3 avatarFrom = Vec3::Zero();
  Vec3 avatarTo = Vec3::Zero();
  double stepSeconds = 1.0 / 120.0;
  uint64_t steps = 0;
  uint64_t throwCount = 0;

  ~World() {
    for (const auto& body : bodies) world.removeRigidBody(body.get());
  }

  double time() const { return static_cast<double>(steps) * stepSeconds; }

  btRigidBody* addBody(btCollisionShape* shape, const btTransform& transform, double mass,
                       bool kinematic, btDefaultMotionState** motionOut = nullptr) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(static_cast<btScalar>(mass), inertia);
    btDefaultMotionState* motion = nullptr;
    if (kinematic) {
      motionStates.push_back(std::make_unique<btDefaultMotionState>(transform));
      motion = motionStates.back().get();
      if (motionOut) *motionOut = motion;
    }
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), motion, shape,
                                                  inertia);
    info.m_startWorldTransform = transform;
    bodies.push_back(std::make_unique<btRigidBody>(info));
    btRigidBody* body = bodies.back().get();
    if (kinematic)
      body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    // Bullet multiplies the two bodies' friction and restitution; the scenery passes the
    // boxes' own values through unchanged.
    if (mass <= 0) {
      body->setFriction(1);
      body->setRestitution(1);
    }
    // Sleeping boxes woken by a kinematic wall are a classic source of surprises; the
    // scenes are small enough to keep everything awake.
    body->setActivationState(DISABLE_DEACTIVATION);
    world.addRigidBody(body);
    return body;
  }

  void addStatic(const SceneGeometry& geometry, size_t i) {
    const GeometryInstance& instance = geometry.instances[i];
    const SceneObject& object = objects[static_cast<size_t>(instance.object)];
    if (object.shape == ShapeKind::Box) {
      shapes.push_back(std::make_unique<btBoxShape>(toBullet(object.size * 0.5)));
      addBody(shapes.back().get(),
              toBullet(object.position, rotationFromDegrees(object.rotationDeg)), 0, false);
      return;
    }
    // Anything else exactly as its triangles, already in world coordinates.
    triangleMeshes.push_back(std::make_unique<btTriangleMesh>());
    for (const auto& t : geometry.worldTriangles(i))
      triangleMeshes.back()->addTriangle(toBullet(t[0]), toBullet(t[1]), toBullet(t[2]));
    shapes.push_back(std::make_unique<btBvhTriangleMeshShape>(triangleMeshes.back().get(), true));
    addBody(shapes.back().get(), btTransform::getIdentity(), 0, false);
  }

  // A kinematic object's collision shape: a box for boxes, else its mesh's convex hull.
  void addKinematicShape(const SceneGeometry& geometry, const GeometryInstance& instance,
                         const SceneObject& object) {
    if (object.shape == ShapeKind::Box) {
      shapes.push_back(std::make_unique<btBoxShape>(toBullet(object.size * 0.5)));
    } else {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Vec3& v : geometry.meshes[instance.mesh].data.vertices)
        hull->addPoint(toBullet(v.cwiseProduct(object.size)), false);
      hull->recalcLocalAabb();
      shapes.push_back(std::move(hull));
    }
  }

  Status addMover(const SceneGeometry& geometry, size_t i) {
    const GeometryInstance& instance = geometry.instances[i];
    const SceneObject& object = objects[static_cast<size_t>(instance.object)];
    Result<PathRoute> route = PathRoute::build(*object.path);
    if (!route) return Status::failure(instance.name + ": " + route.error());
    addKinematicShape(geometry, instance, object);
    const Eigen::Matrix3d rotation = rotationFromDegrees(object.rotationDeg);
    const double startS =
        pathStartSeconds(*object.path, dynamic.seed, static_cast<size_t>(instance.object));
    btDefaultMotionState* motion = nullptr;
    addBody(shapes.back().get(), toBullet(object.position + route->offsetAt(startS), rotation), 0,
            true, &motion);
    movers.push_back(Mover{i, &object, rotation, motion, std::move(route).value(), startS});
    return Status();
  }

  Vec3 moverPosition(const Mover& mover, double t) const {
    return mover.object->position + mover.route.offsetAt(mover.startS + t);
  }

  void addSlider(const SceneGeometry& geometry, size_t i) {
    const GeometryInstance& instance = geometry.instances[i];
    const SceneObject& object = objects[static_cast<size_t>(instance.object)];
    addKinematicShape(geometry, instance, object);
    const Eigen::Matrix3d rotation = rotationFromDegrees(object.rotationDeg);
    btDefaultMotionState* motion = nullptr;
    btRigidBody* body =
        addBody(shapes.back().get(), toBullet(object.position, rotation), 0, true, &motion);
    // Each sliding object draws from its own stream: adding one changes no other's motion.
    const SampleRandom random(dynamic.seed,
                              mixBits(kSlideTag ^ static_cast<uint64_t>(instance.object)));
    Slider slider{i, &object, rotation, body, motion, random, 0.0, 0.0, 0.0, 0.0};
    pickNextLeg(slider);
    sliders.push_back(slider);
  }

  static void pickNextLeg(Slider& slider) {
    const SlideMotion& motion = *slider.object->slide;
    slider.goal = slider.random.uniform(motion.rangeMin, motion.rangeMax);
    slider.speed = slider.random.uniform(motion.speedMin, motion.speedMax);
  }

  // Moves the slider's offset on by dt along its random legs and rests.
  static void advanceSlider(Slider& slider, double dt) {
    const SlideMotion& motion = *slider.object->slide;
    double remaining = dt;
    // Each pass ends a leg or a rest, or uses all the time left; a bound guards against a
    // degenerate range handing out zero-length legs forever.
    for (int pass = 0; pass < 64 && remaining > 0; ++pass) {
      if (slider.pauseLeft > 0) {
        const double used = std::min(slider.pauseLeft, remaining);
        slider.pauseLeft -= used;
        remaining -= used;
        if (slider.pauseLeft <= 0) pickNextLeg(slider);
        continue;
      }
      const double distance = slider.goal - slider.offset;
      const double travel = slider.speed * remaining;
      if (std::abs(distance) <= travel) {
        slider.offset = slider.goal;
        remaining -= std::abs(distance) / slider.speed;
        slider.pauseLeft = slider.random.uniform(0, motion.pauseMaxS);
        if (slider.pauseLeft <= 0) pickNextLeg(slider);
      } else {
        slider.offset += distance > 0 ? travel : -travel;
        remaining = 0;
      }
    }
  }

  Vec3 sliderPosition(const Slider& slider) const {
    return slider.object->position + slider.object->slide->axis * slider.offset;
  }

  void throwBox(FallingBox& box) {
    const BoxThrow t = fallingBoxThrow(dynamic, box.group, box.index, box.throws);
    const btTransform transform = toBullet(t.position, t.orientation.toRotationMatrix());
    box.body->setWorldTransform(transform);
    box.body->setInterpolationWorldTransform(transform);
    box.body->setLinearVelocity(toBullet(t.velocity));
    box.body->setAngularVelocity(toBullet(t.angularVelocity));
    box.body->setInterpolationLinearVelocity(toBullet(t.velocity));
    box.body->setInterpolationAngularVelocity(toBullet(t.angularVelocity));
    box.body->clearForces();
    // A teleport: contacts from where it was are meaningless.
    if (box.body->getBroadphaseHandle())
      world.getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(
          box.body->getBroadphaseHandle(), &dispatcher);
    box.thrownAt = time();
    box.lifetime = t.lifetimeS;
    ++box.throws;
    ++throwCount;
  }

  void addBox(size_t instance, int group, int index) {
    const FallingBoxes& spec = dynamic.boxes[static_cast<size_t>(group)];
    const Vec3 size = fallingBoxSize(dynamic, group, index);
    shapes.push_back(std::make_unique<btBoxShape>(toBullet(size * 0.5)));
    const double mass = spec.density * size.prod();
    btRigidBody* body = addBody(shapes.back().get(), btTransform::getIdentity(), mass, false);
    body->setFriction(static_cast<btScalar>(spec.friction));
    body->setRestitution(static_cast<btScalar>(spec.restitution));
    // Fast small boxes must not tunnel through a wall between two steps.
    body->setCcdMotionThreshold(static_cast<btScalar>(0.5 * size.minCoeff()));
    body->setCcdSweptSphereRadius(static_cast<btScalar>(0.4 * size.minCoeff()));
    boxes.push_back(FallingBox{instance, group, index, size, body, 0, 0, 0});
    throwBox(boxes.back());
  }

  void addAvatar(const DynamicSimulation::AvatarBody& avatar) {
    const double radius = avatar.radius;
    // The cylinder between the two hemisphere centres; none when the target sphere is
    // already down at the feet.
    const double cylinder = std::max(0.0, avatar.centreHeight - radius);
    if (cylinder > 0)
      shapes.push_back(std::make_unique<btCapsuleShape>(static_cast<btScalar>(radius),
                                                        static_cast<btScalar>(cylinder)));
    else
      shapes.push_back(std::make_unique<btSphereShape>(static_cast<btScalar>(radius)));
    avatarCentreOffset = Vec3(0, radius + 0.5 * cylinder, 0);
    avatarFrom = avatarTo = avatar.feet;
    addBody(shapes.back().get(),
            toBullet(avatar.feet + avatarCentreOffset, Eigen::Matrix3d::Identity()), 0, true,
            &avatarMotion);
  }

  void step(double frameProgress) {
    if (avatarMotion) {
      const Vec3 feet = avatarFrom + frameProgress * (avatarTo - avatarFrom);
      avatarMotion->setWorldTransform(
          toBullet(feet + avatarCentreOffset, Eigen::Matrix3d::Identity()));
    }
    for (Slider& slider : sliders) {
      advanceSlider(slider, stepSeconds);
      slider.motion->setWorldTransform(toBullet(sliderPosition(slider), slider.rotation));
    }
    // Where the step ends: a mover's route is a function of time, never integrated.
    const double stepEnd = static_cast<double>(steps + 1) * stepSeconds;
    for (const Mover& mover : movers)
      mover.motion->setWorldTransform(toBullet(moverPosition(mover, stepEnd), mover.rotation));
    // maxSubSteps 0: exactly one step of stepSeconds, no interpolation or accumulator.
    world.stepSimulation(static_cast<btScalar>(stepSeconds), 0);
    ++steps;
    for (FallingBox& box : boxes) {
      const bool expired = time() >= box.thrownAt + box.lifetime;
      const bool fell = box.body->getWorldTransform().getOrigin().y() < dynamic.killHeight;
      if (expired || fell) throwBox(box);
    }
  }

  Eigen::Matrix4d transformOf(const FallingBox& box) const {
    const btTransform& t = box.body->getWorldTransform();
    Eigen::Matrix3d rotation;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) rotation(r, c) = t.getBasis()[r][c];
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation * box.size.asDiagonal();
    m.topRightCorner<3, 1>() = fromBullet(t.getOrigin());
    return m;
  }

  // Along the slide axis while on a leg, none while resting.
  Vec3 velocityOf(const Slider& slider) const {
    if (slider.pauseLeft > 0 || slider.offset == slider.goal) return Vec3::Zero();
    return slider.object->slide->axis *
           (slider.goal > slider.offset ? slider.speed : -slider.speed);
  }

  Eigen::Matrix4d transformOf(const Mover& mover) const {
    return objectTransform(moverPosition(mover, time()), mover.object->rotationDeg,
                           mover.object->size);
  }

  Eigen::Matrix4d transformOf(const Slider& slider) const {
    return objectTransform(sliderPosition(slider), slider.object->rotationDeg, slider.object->size);
  }
};

DynamicSimulation::DynamicSimulation(std::unique_ptr<World> world) : world_(std::move(world)) {}
DynamicSimulation::~DynamicSimulation() = default;

Result<std::unique_ptr<DynamicSimulation>> DynamicSimulation::create(
    const LoadedScene& scene, const std::optional<AvatarBody>& avatar) {
  using Out = Result<std::unique_ptr<DynamicSimulation>>;
  try {
    auto world = std::make_unique<World>();
    world->objects = scene.description.objects;
    if (scene.description.dynamic) world->dynamic = *scene.description.dynamic;
    world->stepSeconds = 1.0 / world->dynamic.stepHz;
    world->world.setGravity(btVector3(0, static_cast<btScalar>(-world->dynamic.gravity), 0));
    const SceneGeometry& geometry = scene.geometry;
    // Built in the geometry's order, so the same scene always makes the same world.
    for (size_t i = 0; i < geometry.instances.size(); ++i) {
      const GeometryInstance& instance = geometry.instances[i];
      switch (instance.role) {
        case InstanceRole::Static:
          world->addStatic(geometry, i);
          break;
        case InstanceRole::Sliding:
          world->addSlider(geometry, i);
          break;
        case InstanceRole::PathMover:
          if (Status added = world->addMover(geometry, i); !added)
            return Out::failure(scene.description.source + ": " + added.message());
          break;
        case InstanceRole::FallingBox:
          if (!scene.description.dynamic || instance.boxGroup < 0 ||
              static_cast<size_t>(instance.boxGroup) >= world->dynamic.boxes.size())
            return Out::failure(scene.description.source + ": falling box '" + instance.name +
                                "' has no group in the dynamic section");
          world->addBox(i, instance.boxGroup, instance.boxIndex);
          break;
      }
    }
    if (avatar) {
      if (!(avatar->radius > 0) || !std::isfinite(avatar->centreHeight) ||
          !avatar->feet.allFinite())
        return Out::failure(scene.description.source +
                            ": the avatar body needs a radius > 0 and finite numbers");
      world->addAvatar(*avatar);
    }
    return std::unique_ptr<DynamicSimulation>(new DynamicSimulation(std::move(world)));
  } catch (const std::bad_alloc&) {
    return Out::failure(scene.description.source +
                        ": out of memory building the dynamic simulation");
  } catch (const std::exception& e) {
    return Out::failure(scene.description.source + ": " + e.what());
  }
}

Status DynamicSimulation::advance(double frameSeconds) {
  const double stepsExact = frameSeconds / world_->stepSeconds;
  const double steps = std::round(stepsExact);
  if (!std::isfinite(stepsExact) || steps < 1 || std::abs(stepsExact - steps) > 1e-6)
    return Status::failure("DynamicSimulation::advance: " + std::to_string(frameSeconds) +
                           " s is not a whole number of physics steps of " +
                           std::to_string(world_->stepSeconds) + " s");
  if (!hasMotion()) {
    world_->steps += static_cast<uint64_t>(steps);
    return Status();
  }
  const uint64_t count = static_cast<uint64_t>(steps);
  for (uint64_t k = 0; k < count; ++k)
    world_->step(static_cast<double>(k + 1) / static_cast<double>(count));
  world_->avatarFrom = world_->avatarTo;
  return Status();
}

Status DynamicSimulation::publish(SceneGeometry& geometry, ct_scene ctScene) const {
  if (!hasMotion()) return Status();
  for (const Pose& pose : poses()) {
    geometry.setTransform(pose.instance, pose.transform);
    const uint32_t id = geometry.instances[pose.instance].ctInstanceId;
    if (const ct_status s = ct_scene_set_transform(ctScene, id, pose.transform.data()); s != CT_OK)
      return Status::failure(
          "ct_scene_set_transform for '" + geometry.instances[pose.instance].name +
          "' failed: " + ct_status_name(s) + " (" + ct_last_error_message() + ")");
    if (const ct_status s = ct_scene_set_instance_velocity(ctScene, id, pose.linearVelocity.data(),
                                                           pose.angularVelocity.data());
        s != CT_OK)
      return Status::failure(
          "ct_scene_set_instance_velocity for '" + geometry.instances[pose.instance].name +
          "' failed: " + ct_status_name(s) + " (" + ct_last_error_message() + ")");
  }
  if (const ct_status s = ct_scene_commit(ctScene); s != CT_OK)
    return Status::failure(std::string("ct_scene_commit failed: ") + ct_status_name(s) + " (" +
                           ct_last_error_message() + ")");
  return Status();
}

double DynamicSimulation::time() const {
  return world_->time();
}
uint64_t DynamicSimulation::physicsSteps() const {
  return world_->steps;
}
double DynamicSimulation::physicsStepSeconds() const {
  return world_->stepSeconds;
}
void DynamicSimulation::moveAvatarTo(const Eigen::Vector3d& feet) {
  world_->avatarTo = feet;
}

bool DynamicSimulation::hasMotion() const {
  return !world_->boxes.empty() || !world_->sliders.empty() || !world_->movers.empty();
}
uint64_t DynamicSimulation::throwCount() const {
  return world_->throwCount;
}

std::vector<DynamicSimulation::Pose> DynamicSimulation::poses() const {
  std::vector<Pose> out;
  out.reserve(world_->sliders.size() + world_->movers.size() + world_->boxes.size());
  for (const World::Mover& mover : world_->movers)
    out.push_back({mover.instance, world_->transformOf(mover),
                   mover.route.velocityAt(mover.startS + world_->time()), Vec3::Zero()});
  for (const World::Slider& slider : world_->sliders)
    out.push_back(
        {slider.instance, world_->transformOf(slider), world_->velocityOf(slider), Vec3::Zero()});
  for (const World::FallingBox& box : world_->boxes)
    out.push_back({box.instance, world_->transformOf(box),
                   fromBullet(box.body->getLinearVelocity()),
                   fromBullet(box.body->getAngularVelocity())});
  std::sort(out.begin(), out.end(),
            [](const Pose& a, const Pose& b) { return a.instance < b.instance; });
  return out;
}

}  // namespace ctsamples
