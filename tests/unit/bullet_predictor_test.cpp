// SPDX-License-Identifier: MIT
// The Bullet predictor (docs/DESIGN.md#prediction) against the geometry it moves through: walls it
// slides along or stops at, ramps it climbs, ledges it falls off, and the determinism a
// prediction owes its inputs. Scenes are SceneSnapshots built by hand; boxes come from
// the test support's closed, outward-wound meshes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "sdk/prediction/BulletPredictor.h"
#include "tests/support/Shapes.h"

namespace cinetrack {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;
constexpr double kRadius = 0.3;  // the default capsule
// Contacts settle with a few millimetres of penetration or gap.
constexpr double kContactTol = 0.02;

struct SceneBuilder {
  SceneSnapshot snapshot;
  MeshId nextMesh = 1;
  InstanceId nextInstance = 1;

  MeshId addMesh(MeshData mesh) {
    const MeshId id = nextMesh++;
    snapshot.meshes[id] = test::share(std::move(mesh));
    return id;
  }
  InstanceId addInstance(MeshId mesh, const Mat4& transform, uint32_t flags = 0) {
    const InstanceId id = nextInstance++;
    snapshot.instances[id] = InstanceRecord{mesh, transform, flags};
    ++snapshot.version;
    return id;
  }
  // An axis-aligned box from its own mesh, placed by translation only.
  InstanceId addBox(const Vec3& centre, const Vec3& halfExtents, uint32_t flags = 0) {
    return addInstance(addMesh(test::makeBox(halfExtents)), translation(centre), flags);
  }
  // A floor whose top face is y = height, 100 m square around (x, z).
  InstanceId addFloor(double height = 0.0, double x = 0.0, double z = 0.0) {
    return addBox(Vec3(x, height - 0.5, z), Vec3(50, 0.5, 50));
  }

  static Mat4 translation(const Vec3& t) {
    Mat4 m = Mat4::Identity();
    m.topRightCorner<3, 1>() = t;
    return m;
  }
};

PredictionInput walking(const Vec3& position, const Vec3& desired, double horizon = 5.0) {
  PredictionInput in;
  in.t0 = 12.0;
  in.position = position;
  in.desiredVelocity = desired;
  in.dt = 0.05;
  in.steps = static_cast<int>(std::lround(horizon / in.dt));
  return in;
}

Result<Prediction> predict(const PredictionInput& in, const SceneSnapshot* scene,
                           const BulletPredictorConfig& config = {}) {
  BulletPredictor predictor(config);
  return predictor.predict(in, scene);
}

bool bitwiseEqual(const Prediction& a, const Prediction& b) {
  if (a.positions.size() != b.positions.size()) return false;
  return std::memcmp(a.positions.data(), b.positions.data(),
                     a.positions.size() * sizeof(Vec3)) == 0;
}

// Accelerating from rest at a to speed v covers v^2 / (2a) less than moving at v all
// along; Bullet's semi-implicit Euler, moving each substep h at its end velocity, gains
// back v h / 2 of it.
double accelerationLag(double speed, double acceleration = 20.0, double substep = 1.0 / 120.0) {
  return speed * speed / (2.0 * acceleration) - 0.5 * speed * substep;
}

TEST(BulletPredictor, WalksAStraightLineAtTheDesiredSpeedOnAFloor) {
  SceneBuilder scene;
  scene.addFloor();
  const Vec3 desired(1.2, 0, -1.6);  // 2 m/s along (0.6, 0, -0.8)
  const auto result = predict(walking(Vec3(1, 0, 2), desired), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  ASSERT_EQ(b.positions.size(), 101u);
  EXPECT_EQ(b.t0, 12.0);
  EXPECT_EQ(b.dt, 0.05);
  EXPECT_FALSE(b.usedFallback);
  EXPECT_EQ(b.positions[0], Vec3(1, 0, 2));
  const Vec3 direction = desired.normalized();
  const Vec3 side(-direction.z(), 0, direction.x());
  for (size_t k = 0; k < b.positions.size(); ++k) {
    const Vec3 offset = b.positions[k] - Vec3(1, 0, 2);
    EXPECT_NEAR(offset.dot(side), 0.0, 1e-3) << "off the straight line at k = " << k;
    EXPECT_NEAR(b.positions[k].y(), 0.0, kContactTol) << "left the floor at k = " << k;
  }
  // Full speed after 0.1 s; from then on 2 m/s, lagging behind a uniform motion.
  for (size_t k = 4; k < b.positions.size(); ++k) {
    const double t = 0.05 * static_cast<double>(k);
    EXPECT_NEAR((b.positions[k] - Vec3(1, 0, 2)).dot(direction), 2.0 * t - accelerationLag(2.0),
                1e-3)
        << "t = " << t;
  }
}

TEST(BulletPredictor, SlidesAlongAWallHitAtAnAngle) {
  SceneBuilder scene;
  scene.addFloor();
  // A wall whose face is the plane x = 2: a unit cube scaled and moved.
  const MeshId cube = scene.addMesh(test::makeBox(Vec3(0.5, 0.5, 0.5)));
  Mat4 wall = Mat4::Identity();
  wall.diagonal().head<3>() = Vec3(0.5, 3.0, 40.0);
  wall.topRightCorner<3, 1>() = Vec3(2.25, 1.5, 0);
  scene.addInstance(cube, wall);

  // 2 m/s into the wall, 1 m/s along it.
  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, -1)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  for (const Vec3& p : b.positions) EXPECT_LE(p.x(), 2.0 - kRadius + kContactTol) << p.transpose();
  const Vec3& last = b.positions.back();
  EXPECT_NEAR(last.x(), 2.0 - kRadius, kContactTol) << "ends against the wall";
  // Frictionless: the along-wall component is untouched by the contact, so it travels
  // 1 m/s for 5 s less its share of the acceleration lag.
  const double lag = accelerationLag(std::sqrt(5.0)) / std::sqrt(5.0);
  EXPECT_NEAR(last.z(), -(5.0 - lag), 0.05);
  EXPECT_NEAR(last.y(), 0.0, kContactTol);
}

TEST(BulletPredictor, StopsAtADeadEnd) {
  SceneBuilder scene;
  scene.addFloor();
  // Walls on three sides of a corridor along +X, ending at x = 2. The end wall is sheared
  // along its own face (z += 0.3 y), which leaves the face at x = 2 but makes the 3x3
  // part non-rigid, which Bullet's own transforms could not express.
  const MeshId slab = scene.addMesh(test::makeBox(Vec3(0.25, 1.5, 3)));
  Mat4 endWall = SceneBuilder::translation(Vec3(2.25, 1.5, 0));
  endWall(2, 1) = 0.3;
  scene.addInstance(slab, endWall);
  scene.addBox(Vec3(0, 1.5, -1.25), Vec3(3, 1.5, 0.25));
  scene.addBox(Vec3(0, 1.5, 1.25), Vec3(3, 1.5, 0.25));

  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, 0)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  for (const Vec3& p : b.positions) {
    EXPECT_GE(2.0 - p.x(), kRadius - kContactTol) << "into the end wall at " << p.transpose();
    EXPECT_NEAR(p.z(), 0.0, 1e-3);
  }
  // At the wall from about t = 0.9 s on, and still there at the end.
  for (size_t k = 30; k < b.positions.size(); ++k)
    EXPECT_NEAR(b.positions[k].x(), 2.0 - kRadius, kContactTol) << "k = " << k;
}

TEST(BulletPredictor, ClimbsARampAlongItsSlope) {
  SceneBuilder scene;
  scene.addFloor();
  // A box rotated 20 degrees about Z, placed so that its top face is the plane
  // y = x tan 20 (through the origin, rising towards +X, under the floor for x < 0).
  const double slope = 20.0 * kPi / 180.0;
  const MeshId slab = scene.addMesh(test::makeBox(Vec3(6, 0.5, 3)));
  Mat4 ramp = Mat4::Identity();
  ramp.topLeftCorner<3, 3>() = Eigen::AngleAxisd(slope, Vec3::UnitZ()).toRotationMatrix();
  const Vec3 topNormal(-std::sin(slope), std::cos(slope), 0);
  ramp.topRightCorner<3, 1>() = -0.5 * topNormal;
  scene.addInstance(slab, ramp);

  const auto result = predict(walking(Vec3(-2, 0, 0), Vec3(2, 0, 0)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  // The bottom sphere touches the slope, so the capsule's base stands r (1/cos - 1) above
  // it, vertically.
  const double baseClearance = kRadius * (1.0 / std::cos(slope) - 1.0);
  int onRamp = 0;
  double previousHeight = -1.0;
  for (const Vec3& p : b.positions) {
    if (p.x() < 0.5 || p.x() > 5.0) continue;
    ++onRamp;
    EXPECT_NEAR(p.y(), p.x() * std::tan(slope) + baseClearance, 0.03) << p.transpose();
    EXPECT_GT(p.y(), previousHeight);
    previousHeight = p.y();
    EXPECT_NEAR(p.z(), 0.0, 1e-3);
  }
  EXPECT_GE(onRamp, 20) << "never walked up the ramp";
  EXPECT_GT(previousHeight, 1.5);
}

TEST(BulletPredictor, GoesRoundAPillarItHitsOffCentre) {
  SceneBuilder scene;
  scene.addFloor();
  // A square pillar, 0.5 m wide, its edge 0.05 m to the side of the capsule's path: the
  // capsule meets the pillar's vertical edge and is turned aside around it.
  const Vec3 centre(2.0, 1.5, 0.3), half(0.25, 1.5, 0.25);
  scene.addBox(centre, half);
  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, 0), 3.0), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  for (const Vec3& p : result.value().positions) {
    // Horizontal distance from the capsule's axis to the pillar's footprint.
    const double dx = std::max(std::abs(p.x() - centre.x()) - half.x(), 0.0);
    const double dz = std::max(std::abs(p.z() - centre.z()) - half.z(), 0.0);
    EXPECT_GE(std::hypot(dx, dz), kRadius - kContactTol) << "inside the pillar at " << p.transpose();
    EXPECT_NEAR(p.y(), 0.0, kContactTol);
  }
  const Vec3& last = result.value().positions.back();
  EXPECT_GT(last.x(), centre.x() + half.x() + 1.0) << "stuck at the pillar";
  EXPECT_LT(last.z(), centre.z() - half.z() - kRadius + kContactTol) << "not pushed aside";
}

TEST(BulletPredictor, AFastFallDoesNotTunnelThroughAThinFloor) {
  // 300 m/s down (a glitching host velocity, or a very long fall): 2.5 m per substep, more
  // than the whole capsule, onto a floor 2 cm thick. Only continuous collision sees it.
  SceneBuilder scene;
  scene.addBox(Vec3(0, -0.01, 0), Vec3(20, 0.01, 20));
  PredictionInput in = walking(Vec3(0, 21.3, 0), Vec3::Zero(), 1.0);
  in.velocity = Vec3(0, -300, 0);
  const auto result = predict(in, &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  EXPECT_GT(result.value().positions.back().y(), -0.05);
  EXPECT_LT(result.value().positions.back().y(), 0.5);
}

TEST(BulletPredictor, WalksOffALedgeAndFalls) {
  SceneBuilder scene;
  scene.addBox(Vec3(-9, -0.5, 0), Vec3(10, 0.5, 10));  // floor ends at x = 1
  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, 0), 3.0), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  EXPECT_NEAR(b.positions[10].y(), 0.0, kContactTol) << "still on the floor at 0.5 s";
  // Past the edge (x = 1 plus the radius) by about 0.8 s, then at least 1.5 s of free
  // fall: more than g 1.5^2 / 2 = 11 m down.
  EXPECT_LT(b.positions.back().y(), -11.0);
  EXPECT_GT(b.positions.back().x(), 5.0);
}

TEST(BulletPredictor, FallsLikeGravityWithNoFloorUnderIt) {
  // Geometry exists (a box far away), so a missing floor is a pit, not unshared geometry.
  SceneBuilder scene;
  scene.addBox(Vec3(100, 0, 0), Vec3(1, 1, 1));
  PredictionInput in = walking(Vec3(0, 10, 0), Vec3::Zero(), 3.0);
  const auto result = predict(in, &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  const double substep = 1.0 / 120.0;
  for (size_t k = 0; k < b.positions.size(); ++k) {
    const double t = in.dt * static_cast<double>(k);
    // Semi-implicit Euler falls g h t / 2 further than the exact parabola.
    const double exact = 10.0 - 0.5 * kGravity * t * t;
    EXPECT_NEAR(b.positions[k].y(), exact - 0.5 * kGravity * substep * t, 1e-3 + 1e-4 * t * t)
        << "t = " << t;
    EXPECT_EQ(b.positions[k].x(), 0.0);
    EXPECT_EQ(b.positions[k].z(), 0.0);
  }
}

TEST(BulletPredictor, WithoutGeometryMovesInItsPlaneInsteadOfFalling) {
  // No geometry at all is geometry the host has not shared: falling 120 m in 5 s would
  // send the camera into a void under a target that in fact walks on a floor.
  PredictionInput in = walking(Vec3(3, 1, 4), Vec3(1, 0, 0));
  in.velocity = Vec3(0, 2, 0);  // even mid-jump: there is nothing to land on
  const auto result = predict(in, nullptr);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  for (const Vec3& p : b.positions) {
    EXPECT_EQ(p.y(), 1.0);
    EXPECT_EQ(p.z(), 4.0);
  }
  EXPECT_NEAR(b.positions.back().x(), 3.0 + 5.0 - accelerationLag(1.0), 1e-3);

  // Only the target's own (not-occluder) mesh is no geometry either.
  SceneBuilder onlyTarget;
  onlyTarget.addBox(Vec3(3, 2, 4), Vec3(0.3, 1, 0.3), kInstanceNotOccluder);
  const auto same = predict(in, &onlyTarget.snapshot);
  ASSERT_TRUE(same.isOk());
  EXPECT_TRUE(bitwiseEqual(same.value(), b));

  // The option off: it falls.
  BulletPredictorConfig falling;
  falling.groundWithoutGeometry = false;
  const auto fell = predict(in, nullptr, falling);
  ASSERT_TRUE(fell.isOk());
  EXPECT_LT(fell.value().positions.back().y(), -100.0);
}

TEST(BulletPredictor, YawRateTurnsLeftAlongACircle) {
  PredictionInput in = walking(Vec3::Zero(), Vec3(0, 0, -2));
  in.velocity = Vec3(0, 0, -2);  // already at speed: no acceleration phase
  in.yawRate = kPi / 5.0;        // half a turn over the 5 s horizon
  const auto result = predict(in, nullptr);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  // Facing -Z and turning counter-clockwise seen from above: the circle's centre is on
  // the left, at (-R, 0, 0), R = v / omega.
  const double radius = 2.0 / in.yawRate;
  for (size_t k = 0; k < b.positions.size(); ++k) {
    const double angle = in.yawRate * in.dt * static_cast<double>(k);
    const Vec3 expected(-radius + radius * std::cos(angle), 0, -radius * std::sin(angle));
    EXPECT_NEAR((b.positions[k] - expected).norm(), 0.0, 0.01) << "k = " << k;
  }
  EXPECT_NEAR(b.positions.back().x(), -2.0 * radius, 0.01);
}

TEST(BulletPredictor, MirroredClosedBoxStillBlocks) {
  SceneBuilder scene;
  scene.addFloor();
  // Mirrored in X (and scaled): the winding flips, the box is still solid.
  const MeshId cube = scene.addMesh(test::makeBox(Vec3(0.5, 0.5, 0.5)));
  Mat4 mirrored = Mat4::Identity();
  mirrored.diagonal().head<3>() = Vec3(-0.5, 3.0, 6.0);
  mirrored.topRightCorner<3, 1>() = Vec3(2.25, 1.5, 0);
  scene.addInstance(cube, mirrored);

  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, 0)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  for (const Vec3& p : result.value().positions)
    EXPECT_LE(p.x(), 2.0 - kRadius + kContactTol) << p.transpose();
  EXPECT_NEAR(result.value().positions.back().x(), 2.0 - kRadius, kContactTol);
}

TEST(BulletPredictor, IgnoresNotOccluderInstances) {
  SceneBuilder scene;
  scene.addFloor();
  scene.addBox(Vec3(2.25, 1.5, 0), Vec3(0.25, 1.5, 3), kInstanceNotOccluder);
  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, 0)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  EXPECT_NEAR(result.value().positions.back().x(), 10.0 - accelerationLag(2.0), 1e-3)
      << "walked through the flagged wall";
}

TEST(BulletPredictor, DynamicInstancesAreFrozenObstacles) {
  SceneBuilder scene;
  scene.addFloor();
  scene.addBox(Vec3(2.25, 1.5, 0), Vec3(0.25, 1.5, 3), kInstanceDynamic);
  const auto result = predict(walking(Vec3(0, 0, 0), Vec3(2, 0, 0)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  EXPECT_NEAR(result.value().positions.back().x(), 2.0 - kRadius, kContactTol);
}

// A cluttered scene and an input that touches a lot of it: turning, sliding, falling.
SceneBuilder clutter() {
  SceneBuilder scene;
  scene.addFloor();
  const MeshId cube = scene.addMesh(test::makeBox(Vec3(0.5, 0.5, 0.5)));
  for (int i = 0; i < 40; ++i) {
    Mat4 m = Mat4::Identity();
    m.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.3 * i, Vec3::UnitY()).toRotationMatrix() *
                              Vec3(1.0 + 0.1 * (i % 5), 1.0 + 0.2 * (i % 3), 0.5).asDiagonal();
    m.topRightCorner<3, 1>() = Vec3(-6.0 + 1.7 * (i % 8), 0.4, -6.0 + 2.3 * (i / 8));
    scene.addInstance(cube, m);
  }
  return scene;
}

PredictionInput busyInput() {
  PredictionInput in = walking(Vec3(0.1, 0, 0.2), Vec3(-1.5, 0, -2.5));
  in.velocity = Vec3(0.5, 0, -1);
  in.yawRate = 0.7;
  return in;
}

TEST(BulletPredictor, IdenticalInputsGiveBitIdenticalPredictions) {
  SceneBuilder scene = clutter();
  BulletPredictor predictor;
  const auto first = predictor.predict(busyInput(), &scene.snapshot);
  ASSERT_TRUE(first.isOk()) << first.status().message();

  // Something else in between: another place, another scene.
  PredictionInput other = walking(Vec3(3, 0.5, -2), Vec3(0, 0, 3));
  other.yawRate = -1.0;
  ASSERT_TRUE(predictor.predict(other, &scene.snapshot).isOk());
  SceneBuilder moved = clutter();
  moved.snapshot.instances[5].transform(0, 3) += 0.5;
  ASSERT_TRUE(predictor.predict(busyInput(), &moved.snapshot).isOk());

  const auto again = predictor.predict(busyInput(), &scene.snapshot);
  ASSERT_TRUE(again.isOk());
  EXPECT_TRUE(bitwiseEqual(first.value(), again.value()));

  // And a fresh predictor, whose caches were never warm, agrees bit for bit.
  const auto fresh = predict(busyInput(), &scene.snapshot);
  ASSERT_TRUE(fresh.isOk());
  EXPECT_TRUE(bitwiseEqual(first.value(), fresh.value()));

  // The same scene in another hash-map order (instances inserted in reverse).
  SceneSnapshot reordered;
  reordered.meshes = scene.snapshot.meshes;
  for (InstanceId id = scene.nextInstance - 1; id >= 1; --id)
    reordered.instances[id] = scene.snapshot.instances.at(id);
  const auto reorderedResult = predict(busyInput(), &reordered);
  ASSERT_TRUE(reorderedResult.isOk());
  EXPECT_TRUE(bitwiseEqual(first.value(), reorderedResult.value()));
}

TEST(BulletPredictor, BuildsOneBvhPerMeshAndKeepsItWhileInstancesMove) {
  SceneBuilder scene = clutter();  // a floor and 40 rotated, scaled instances of one cube
  BulletPredictor predictor;
  ASSERT_TRUE(predictor.predict(busyInput(), &scene.snapshot).isOk());
  EXPECT_EQ(predictor.bvhBuildCount(), 2u) << "one floor, one cube shared by all";
  EXPECT_EQ(predictor.cachedBvhCount(), 2u);

  ASSERT_TRUE(predictor.predict(busyInput(), &scene.snapshot).isOk());
  EXPECT_EQ(predictor.bvhBuildCount(), 2u) << "unchanged snapshot rebuilt something";

  // Moving, shearing or mirroring an instance changes how its triangles are placed, not
  // the mesh's BVH.
  scene.snapshot.instances[3].transform(1, 3) += 1.0;
  scene.snapshot.instances[4].transform(0, 1) = 0.4;
  scene.snapshot.instances[5].transform.col(0) *= -1.0;
  ASSERT_TRUE(predictor.predict(busyInput(), &scene.snapshot).isOk());
  EXPECT_EQ(predictor.bvhBuildCount(), 2u);

  // A mesh no instance uses any more gives its BVH back.
  scene.snapshot.instances.erase(1);  // the floor
  ASSERT_TRUE(predictor.predict(busyInput(), &scene.snapshot).isOk());
  EXPECT_EQ(predictor.cachedBvhCount(), 1u);

  // No geometry: nothing kept.
  ASSERT_TRUE(predictor.predict(busyInput(), nullptr).isOk());
  EXPECT_EQ(predictor.cachedBvhCount(), 0u);
}

TEST(BulletPredictor, StaysPreciseFarFromTheWorldOrigin) {
  // 100 km out, float world coordinates would be 8 mm apart; the simulation runs around
  // the target's start, so contacts keep their precision.
  SceneBuilder scene;
  scene.addFloor(0.0, 1e5, -1e5);
  scene.addBox(Vec3(1e5 + 2.25, 1.5, -1e5), Vec3(0.25, 1.5, 3));
  const auto result = predict(walking(Vec3(1e5, 0, -1e5), Vec3(2, 0, 0)), &scene.snapshot);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  for (const Vec3& p : result.value().positions) {
    EXPECT_NEAR(p.y(), 0.0, kContactTol);
    EXPECT_LE(p.x(), 1e5 + 2.0 - kRadius + kContactTol);
  }
  EXPECT_NEAR(result.value().positions.back().x(), 1e5 + 2.0 - kRadius, kContactTol);
}

TEST(BulletPredictor, SamplesOnThePlanGridWhateverItsDt) {
  // dt 0.033 is no multiple of 1/120 s (four substeps of 8.25 ms), 0.2 s is 24 of them:
  // either way sample k is the state at exactly k dt.
  for (double dt : {0.033, 0.2}) {
    PredictionInput in = walking(Vec3(1, 2, 3), Vec3(1.5, 0, -0.5));
    in.velocity = in.desiredVelocity;
    in.dt = dt;
    in.steps = 30;
    const auto result = predict(in, nullptr);
    ASSERT_TRUE(result.isOk()) << result.status().message();
    for (size_t k = 0; k < result.value().positions.size(); ++k)
      EXPECT_NEAR((result.value().positions[k] -
                   (in.position + in.velocity * (dt * static_cast<double>(k))))
                      .norm(),
                  0.0, 1e-4)  // Bullet integrates in float: 0.1 mm over some 700 substeps
          << "dt = " << dt << ", k = " << k;
  }
}

TEST(BulletPredictor, LongHorizonsStayWithinTheSubstepBudget) {
  BulletPredictorConfig config;
  config.maxSubstepsPerPrediction = 40;
  PredictionInput in = walking(Vec3::Zero(), Vec3(1, 0, 0));  // 100 samples of 0.05 s
  in.velocity = Vec3(1, 0, 0);
  const auto result = predict(in, nullptr, config);
  ASSERT_TRUE(result.isOk()) << result.status().message();
  const Prediction& b = result.value();
  EXPECT_TRUE(b.usedFallback) << "60 of the 100 samples were extrapolated";
  for (size_t k = 0; k < b.positions.size(); ++k)
    EXPECT_NEAR(b.positions[k].x(), 0.05 * static_cast<double>(k), 1e-5) << "k = " << k;

  const auto withinBudget = predict(in, nullptr);
  ASSERT_TRUE(withinBudget.isOk());
  EXPECT_FALSE(withinBudget.value().usedFallback);
}

TEST(BulletPredictor, RejectsNonFiniteInputAndBadConfig) {
  BulletPredictor predictor;
  PredictionInput in = walking(Vec3::Zero(), Vec3(1, 0, 0));
  in.position.y() = std::nan("");
  Prediction out;
  out.positions = {Vec3(7, 7, 7)};
  EXPECT_EQ(predictor.predictInto(in, nullptr, out).code(), StatusCode::InvalidArgument);
  EXPECT_EQ(out.positions.size(), 1u) << "out changed on a validation error";

  in = walking(Vec3::Zero(), Vec3(1, 0, 0));
  in.yawRate = INFINITY;
  EXPECT_EQ(predictor.predict(in, nullptr).status().code(), StatusCode::InvalidArgument);

  BulletPredictorConfig bad;
  bad.capsuleHeight = 0.5;  // below twice the radius
  BulletPredictor badPredictor(bad);
  EXPECT_EQ(badPredictor.configStatus().code(), StatusCode::InvalidArgument);
  const auto refused = badPredictor.predict(walking(Vec3::Zero(), Vec3::Zero()), nullptr);
  EXPECT_EQ(refused.status().code(), StatusCode::InvalidArgument);
  EXPECT_NE(refused.status().message().find("capsule_height"), std::string::npos);
  bad = {};
  bad.maxSubstep = 0.0;
  EXPECT_FALSE(validateBulletPredictorConfig(bad));
  EXPECT_TRUE(validateBulletPredictorConfig({}));
}

TEST(BulletPredictor, RejectsAHandBuiltSnapshotWithABrokenMesh) {
  SceneBuilder scene;
  MeshData broken = test::makeBox(Vec3(1, 1, 1));
  broken.indices[4] = 99;  // the box has 8 vertices
  scene.addInstance(scene.addMesh(std::move(broken)), Mat4::Identity());
  const auto result = predict(walking(Vec3::Zero(), Vec3(1, 0, 0)), &scene.snapshot);
  EXPECT_EQ(result.status().code(), StatusCode::InvalidArgument);

  SceneBuilder dangling;
  dangling.addInstance(42, Mat4::Identity());
  EXPECT_EQ(predict(walking(Vec3::Zero(), Vec3(1, 0, 0)), &dangling.snapshot).status().code(),
            StatusCode::InvalidArgument);

  SceneBuilder flattened;
  Mat4 singular = Mat4::Identity();
  singular(1, 1) = 0.0;
  flattened.addInstance(flattened.addMesh(test::makeBox(Vec3(1, 1, 1))), singular);
  EXPECT_EQ(predict(walking(Vec3::Zero(), Vec3(1, 0, 0)), &flattened.snapshot).status().code(),
            StatusCode::InvalidArgument);
}

}  // namespace
}  // namespace cinetrack
