// SPDX-License-Identifier: MIT
// Scene validates every edit once, for every backend: each bad input is refused with the
// right StatusCode and a message naming the argument, and leaves the scene exactly as it
// was (same counts, same pending-edit state, and the next commit traces the same).

#include "sdk/scene/Scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <ostream>
#include <string>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "tests/support/BruteForceRayBackend.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {
namespace {

constexpr float kEpsilon = 1e-4f;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct BackendKind {
  std::string name;
  std::function<std::unique_ptr<RayBackend>()> make;
};
// Test names and failure messages show the backend, not the parameter's bytes.
void PrintTo(const BackendKind& kind, std::ostream* os) {
  *os << kind.name;
}

Mat4 translation(const Vec3& t) {
  Mat4 m = Mat4::Identity();
  m.topRightCorner<3, 1>() = t;
  return m;
}

// Probe rays through and inside both instances of the fixture, and past them.
std::vector<RayQuery> probeRays() {
  std::vector<RayQuery> rays;
  for (double x : {0.3, 4.3, 8.3})
    for (double z : {-5.0, 0.1})
      rays.push_back({{float(x), 0.2f, float(z)}, {float(x), 0.2f, 5.0f}});
  return rays;
}

struct SceneState {
  size_t meshes;
  size_t instances;
  bool uncommitted;
  bool operator==(const SceneState& o) const {
    return meshes == o.meshes && instances == o.instances && uncommitted == o.uncommitted;
  }
};

class SceneValidation : public ::testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override {
    auto backend = GetParam().make();
    ASSERT_NE(backend, nullptr);
    scene_ = std::make_unique<Scene>(std::move(backend));
    box_ = makeBox(Vec3(1, 1, 1));
    auto mesh = scene_->addMesh(box_.positions.data(), box_.vertexCount(), box_.indices.data(),
                                box_.triangleCount());
    ASSERT_TRUE(mesh.isOk()) << mesh.status().message();
    mesh_ = mesh.value();
    auto fixed = scene_->addInstance(mesh_, Mat4::Identity(), 0);
    auto moving = scene_->addInstance(mesh_, translation(Vec3(4, 0, 0)), kInstanceDynamic);
    ASSERT_TRUE(fixed.isOk() && moving.isOk());
    fixed_ = fixed.value();
    moving_ = moving.value();
    ASSERT_TRUE(scene_->commit().isOk());
    baseline_ = trace();
    before_ = state();
  }

  SceneState state() const {
    return {scene_->meshCount(), scene_->instanceCount(), scene_->hasUncommittedEdits()};
  }
  std::vector<RayClass> trace() const {
    const auto rays = probeRays();
    std::vector<RayClass> classes(rays.size());
    scene_->snapshot()->rays->classify(rays.data(), rays.size(), kEpsilon, classes.data());
    return classes;
  }

  // The refused edit changed nothing: counts and pending state as before, a commit now
  // publishes nothing new, and the scene traces exactly like the one before it.
  void expectUnchanged() {
    EXPECT_TRUE(state() == before_) << "counts or pending-edit state changed";
    const uint64_t version = scene_->snapshot()->version;
    ASSERT_TRUE(scene_->commit().isOk());
    EXPECT_EQ(scene_->snapshot()->version, version) << "the refused edit left an edit pending";
    EXPECT_EQ(trace(), baseline_);
    const auto& instances = scene_->snapshot()->instances;
    ASSERT_EQ(instances.size(), 2u);
    EXPECT_TRUE(instances.at(fixed_).transform == Mat4::Identity());
    EXPECT_TRUE(instances.at(moving_).transform == translation(Vec3(4, 0, 0)));
  }

  static void expectRefused(const Status& s, StatusCode code, const std::string& argument) {
    EXPECT_EQ(s.code(), code) << s.message();
    // The C ABI names the vertex array xyz, the C++ signature positions: either will do.
    const bool named = s.message().find(argument) != std::string::npos ||
                       (argument == "positions" && s.message().find("xyz") != std::string::npos);
    EXPECT_TRUE(named) << "message \"" << s.message() << "\" does not name " << argument;
  }
  template <typename T>
  static void expectRefused(const Result<T>& r, StatusCode code, const std::string& argument) {
    ASSERT_FALSE(r.isOk());
    expectRefused(r.status(), code, argument);
  }

  Result<MeshId> addBoxWith(const float* positions, uint64_t vertexCount, const uint32_t* indices,
                            uint64_t triangleCount) {
    return scene_->addMesh(positions, vertexCount, indices, triangleCount);
  }

  std::unique_ptr<Scene> scene_;
  MeshData box_;
  MeshId mesh_ = kInvalidId;
  InstanceId fixed_ = kInvalidId, moving_ = kInvalidId;
  std::vector<RayClass> baseline_;
  SceneState before_{};
};

TEST_P(SceneValidation, FixtureTracesAsExpected) {
  // Through the box, inside it, and past everything, for both instances.
  const std::vector<RayClass> expected{RayClass::Occluded, RayClass::Collided, RayClass::Occluded,
                                       RayClass::Collided, RayClass::Visible,  RayClass::Visible};
  EXPECT_EQ(baseline_, expected);
}

TEST_P(SceneValidation, AddMeshRefusesNullPointers) {
  expectRefused(addBoxWith(nullptr, box_.vertexCount(), box_.indices.data(), box_.triangleCount()),
                StatusCode::InvalidArgument, "positions");
  expectRefused(
      addBoxWith(box_.positions.data(), box_.vertexCount(), nullptr, box_.triangleCount()),
      StatusCode::InvalidArgument, "indices");
  expectUnchanged();
}

TEST_P(SceneValidation, AddMeshRefusesEmptyMeshes) {
  expectRefused(addBoxWith(box_.positions.data(), 0, box_.indices.data(), box_.triangleCount()),
                StatusCode::InvalidArgument, "vertex_count");
  expectRefused(addBoxWith(box_.positions.data(), box_.vertexCount(), box_.indices.data(), 0),
                StatusCode::InvalidArgument, "triangle_count");
  expectUnchanged();
}

TEST_P(SceneValidation, AddMeshRefusesCountsAboveTheMaximum) {
  // Refused before the (too short) arrays are read.
  expectRefused(addBoxWith(box_.positions.data(), kMaxMeshVertices + 1, box_.indices.data(),
                           box_.triangleCount()),
                StatusCode::InvalidArgument, "vertex_count");
  expectRefused(addBoxWith(box_.positions.data(), box_.vertexCount(), box_.indices.data(),
                           kMaxMeshTriangles + 1),
                StatusCode::InvalidArgument, "triangle_count");
  expectUnchanged();
}

TEST_P(SceneValidation, AddMeshRefusesNonFinitePositions) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    MeshData broken = box_;
    broken.positions[7] = bad;
    expectRefused(addBoxWith(broken.positions.data(), broken.vertexCount(), broken.indices.data(),
                             broken.triangleCount()),
                  StatusCode::InvalidArgument, "positions");
  }
  expectUnchanged();
}

TEST_P(SceneValidation, AddMeshRefusesIndicesPastTheVertexCount) {
  MeshData broken = box_;
  broken.indices[13] = static_cast<uint32_t>(broken.vertexCount());
  const auto refused = addBoxWith(broken.positions.data(), broken.vertexCount(),
                                  broken.indices.data(), broken.triangleCount());
  expectRefused(refused, StatusCode::InvalidArgument, "indices");
  EXPECT_NE(refused.status().message().find("13"), std::string::npos)
      << "names the offending index";
  broken.indices[13] = std::numeric_limits<uint32_t>::max();
  expectRefused(addBoxWith(broken.positions.data(), broken.vertexCount(), broken.indices.data(),
                           broken.triangleCount()),
                StatusCode::InvalidArgument, "indices");
  expectUnchanged();
}

TEST_P(SceneValidation, RefusedAddsConsumeNoIds) {
  expectRefused(addBoxWith(nullptr, 8, box_.indices.data(), 12), StatusCode::InvalidArgument,
                "positions");
  auto mesh = addBoxWith(box_.positions.data(), box_.vertexCount(), box_.indices.data(),
                         box_.triangleCount());
  ASSERT_TRUE(mesh.isOk());
  EXPECT_EQ(mesh.value(), mesh_ + 1);
  expectRefused(scene_->addInstance(mesh.value(), Mat4::Zero(), 0), StatusCode::InvalidArgument,
                "transform");
  auto instance = scene_->addInstance(mesh.value(), translation(Vec3(20, 0, 0)), 0);
  ASSERT_TRUE(instance.isOk());
  EXPECT_EQ(instance.value(), moving_ + 1);
}

TEST_P(SceneValidation, RemoveMeshRefusesUnknownIds) {
  expectRefused(scene_->removeMesh(mesh_ + 100), StatusCode::NotFound, "mesh_id");
  expectRefused(scene_->removeMesh(kInvalidId), StatusCode::NotFound, "mesh_id");
  expectUnchanged();
}

TEST_P(SceneValidation, RemoveMeshRefusesMeshesStillInstanced) {
  const Status s = scene_->removeMesh(mesh_);
  expectRefused(s, StatusCode::InvalidState, "mesh_id");
  EXPECT_NE(s.message().find("2 instance"), std::string::npos) << s.message();
  expectUnchanged();
}

TEST_P(SceneValidation, AddInstanceRefusesUnknownMeshes) {
  expectRefused(scene_->addInstance(mesh_ + 100, Mat4::Identity(), 0), StatusCode::NotFound,
                "mesh_id");
  expectRefused(scene_->addInstance(kInvalidId, Mat4::Identity(), 0), StatusCode::NotFound,
                "mesh_id");
  expectUnchanged();
}

TEST_P(SceneValidation, AddInstanceRefusesUnknownFlags) {
  expectRefused(scene_->addInstance(mesh_, Mat4::Identity(), 1u << 7), StatusCode::InvalidArgument,
                "flags");
  expectRefused(scene_->addInstance(mesh_, Mat4::Identity(), kInstanceDynamic | (1u << 31)),
                StatusCode::InvalidArgument, "flags");
  expectUnchanged();
}

std::vector<Mat4> badTransforms() {
  std::vector<Mat4> bad;
  for (double value : {kNaN, kInf, -kInf}) {
    Mat4 m = Mat4::Identity();
    m(1, 2) = value;  // in the linear part
    bad.push_back(m);
    m = Mat4::Identity();
    m(2, 3) = value;  // in the translation
    bad.push_back(m);
  }
  bad.push_back(Mat4::Zero());
  Mat4 flat = Mat4::Identity();  // rank 2: squashes everything into a plane
  flat(1, 1) = 0.0;
  bad.push_back(flat);
  Mat4 dependent = Mat4::Identity();  // two equal columns
  dependent.col(1) = dependent.col(0);
  bad.push_back(dependent);
  Mat4 projective = Mat4::Identity();
  projective(3, 2) = 0.5;
  bad.push_back(projective);
  Mat4 scaledW = Mat4::Identity();
  scaledW(3, 3) = 2.0;
  bad.push_back(scaledW);
  // Near-singular scales: an axis shorter than kMinAxisScale, uniform or on one axis.
  for (double scale : {1e-20, 1e-30, 0.99e-6}) {
    Mat4 tiny = Mat4::Identity();
    tiny.topLeftCorner<3, 3>() *= scale;
    bad.push_back(tiny);
    Mat4 oneAxis = Mat4::Identity();
    oneAxis(2, 2) = scale;
    bad.push_back(oneAxis);
  }
  return bad;
}

TEST_P(SceneValidation, AddInstanceRefusesBadTransforms) {
  for (const Mat4& m : badTransforms())
    for (uint32_t flags : {0u, uint32_t{kInstanceDynamic}})
      expectRefused(scene_->addInstance(mesh_, m, flags), StatusCode::InvalidArgument,
                    "transform");
  expectUnchanged();
}

// The same rule for static and dynamic instances, at its edges: an axis of exactly
// kMinAxisScale, and a large scale on one axis only.
TEST_P(SceneValidation, AddInstanceAcceptsScalesAtTheBound) {
  for (uint32_t flags : {0u, uint32_t{kInstanceDynamic}}) {
    Mat4 small = Mat4::Identity();
    small.topLeftCorner<3, 3>() *= kMinAxisScale;
    EXPECT_TRUE(scene_->addInstance(mesh_, small, flags).isOk());
    Mat4 stretched = Mat4::Identity();
    stretched(0, 0) = 1e6;
    EXPECT_TRUE(scene_->addInstance(mesh_, stretched, flags).isOk());
  }
}

TEST_P(SceneValidation, SetTransformRefusesUnknownInstances) {
  expectRefused(scene_->setTransform(moving_ + 100, Mat4::Identity()), StatusCode::NotFound,
                "instance_id");
  expectRefused(scene_->setTransform(kInvalidId, Mat4::Identity()), StatusCode::NotFound,
                "instance_id");
  expectUnchanged();
}

TEST_P(SceneValidation, SetTransformRefusesBadTransformsAndKeepsThePose) {
  for (const Mat4& m : badTransforms()) {
    expectRefused(scene_->setTransform(moving_, m), StatusCode::InvalidArgument, "transform");
    expectRefused(scene_->setTransform(fixed_, m), StatusCode::InvalidArgument, "transform");
  }
  expectUnchanged();
}

TEST_P(SceneValidation, RemoveInstanceRefusesUnknownIds) {
  expectRefused(scene_->removeInstance(moving_ + 100), StatusCode::NotFound, "instance_id");
  expectRefused(scene_->removeInstance(kInvalidId), StatusCode::NotFound, "instance_id");
  expectUnchanged();
}

TEST_P(SceneValidation, RemovingTwiceRefusesTheSecondTime) {
  auto extra = scene_->addInstance(mesh_, translation(Vec3(30, 0, 0)), kInstanceDynamic);
  ASSERT_TRUE(extra.isOk());
  ASSERT_TRUE(scene_->removeInstance(extra.value()).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  before_ = state();
  expectRefused(scene_->removeInstance(extra.value()), StatusCode::NotFound, "instance_id");
  expectUnchanged();
}

TEST_P(SceneValidation, EditsAreInvisibleUntilCommit) {
  ASSERT_TRUE(scene_->setTransform(moving_, translation(Vec3(8, 0, 0))).isOk());
  EXPECT_TRUE(scene_->hasUncommittedEdits());
  EXPECT_EQ(trace(), baseline_);
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_FALSE(scene_->hasUncommittedEdits());
  const std::vector<RayClass> moved = trace();
  EXPECT_EQ(moved[2], RayClass::Visible);
  EXPECT_EQ(moved[4], RayClass::Occluded);
}

// A commit publishes a new snapshot only for real edits: committing again, or after
// setting the transform an instance already has, keeps the very snapshot and its version
// (the tracker reads a new version as "something the plan never saw").
TEST_P(SceneValidation, ACommitWithoutEditsKeepsTheSnapshot) {
  const SceneSnapshotPtr committed = scene_->snapshot();
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_EQ(scene_->snapshot(), committed);
  ASSERT_TRUE(scene_->setTransform(moving_, translation(Vec3(4, 0, 0))).isOk());
  EXPECT_FALSE(scene_->hasUncommittedEdits()) << "the same transform counted as an edit";
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_EQ(scene_->snapshot(), committed);

  ASSERT_TRUE(scene_->setTransform(moving_, translation(Vec3(4, 0, 1e-3))).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_NE(scene_->snapshot(), committed);
  EXPECT_EQ(scene_->snapshot()->version, committed->version + 1);
}

TEST_P(SceneValidation, SetVelocityRefusesBadInputAndKeepsTheScene) {
  const Vec3 none = Vec3::Zero();
  expectRefused(scene_->setVelocity(77, Vec3(1, 0, 0), none), StatusCode::NotFound, "instance_id");
  expectRefused(scene_->setVelocity(fixed_, Vec3(1, 0, 0), none), StatusCode::InvalidState,
                "instance_id");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  expectRefused(scene_->setVelocity(moving_, Vec3(nan, 0, 0), none), StatusCode::InvalidArgument,
                "linear_velocity");
  expectRefused(scene_->setVelocity(moving_, Vec3(0, 0, 2e4), none), StatusCode::InvalidArgument,
                "linear_velocity");
  expectRefused(scene_->setVelocity(moving_, none, Vec3(0, INFINITY, 0)),
                StatusCode::InvalidArgument, "angular_velocity");
  expectUnchanged();
  auto slices = scene_->motionSlices(*scene_->snapshot(), 0.0);
  ASSERT_TRUE(slices.isOk());
  EXPECT_TRUE(slices.value().empty());
}

// The box over x = 3..5 moving along +x at 4 m/s: slice s is the scene s * 0.125 s
// later, the box over 3 + 0.5 s .. 5 + 0.5 s. The probe ray at x = 4.3 (index 2) sees
// it up to slice 2, the one at x = 8.3 (index 4) in slices 7 to 10; the committed scene
// is the one without motion.
TEST_P(SceneValidation, AMovingInstanceIsTracedWhereItWillBe) {
  ASSERT_TRUE(scene_->setVelocity(moving_, Vec3(4, 0, 0), Vec3::Zero()).isOk());
  EXPECT_TRUE(scene_->hasUncommittedEdits());
  ASSERT_TRUE(scene_->commit().isOk());
  const SceneSnapshotPtr snapshot = scene_->snapshot();
  EXPECT_EQ(trace(), baseline_);
  auto built = scene_->motionSlices(*snapshot, 0.0);
  ASSERT_TRUE(built.isOk()) << built.status().message();
  const std::vector<RaySnapshotPtr> slices = built.value();
  ASSERT_EQ(slices.size(), static_cast<size_t>(kMotionSlices));
  EXPECT_EQ(scene_->motionSlices(*snapshot, 0.0).value(), slices) << "built again for one commit";
  const auto rays = probeRays();
  auto traceSlice = [&](int slice) {
    std::vector<RayClass> classes(rays.size());
    slices[slice - 1]->classify(rays.data(), rays.size(), kEpsilon, classes.data());
    return classes;
  };
  EXPECT_EQ(traceSlice(2)[2], RayClass::Occluded);  // x = 4..6
  EXPECT_EQ(traceSlice(3)[2], RayClass::Visible);   // x = 4.5..6.5
  EXPECT_EQ(traceSlice(6)[4], RayClass::Visible);   // x = 6..8
  EXPECT_EQ(traceSlice(8)[4], RayClass::Occluded);  // x = 7..9
  EXPECT_EQ(traceSlice(12)[4], RayClass::Visible);  // x = 9..11
  EXPECT_EQ(traceSlice(8)[0], baseline_[0]);        // the fixed box stays
  // Slices start from each commit's transforms: moved on, they start from there. While
  // an edit is pending, or for a snapshot that is not the current one, there are none.
  ASSERT_TRUE(scene_->setTransform(moving_, translation(Vec3(6, 0, 0))).isOk());
  EXPECT_TRUE(scene_->motionSlices(*snapshot, 0.0).value().empty()) << "edits pending";
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_TRUE(scene_->motionSlices(*snapshot, 0.0).value().empty()) << "an old snapshot";
  const std::vector<RaySnapshotPtr> moved = scene_->motionSlices(*scene_->snapshot(), 0.0).value();
  ASSERT_EQ(moved.size(), static_cast<size_t>(kMotionSlices));
  std::vector<RayClass> classes(rays.size());
  moved[1]->classify(rays.data(), rays.size(), kEpsilon, classes.data());
  EXPECT_EQ(classes[4], RayClass::Visible);  // 0.25 s later: x = 6..8
  moved[3]->classify(rays.data(), rays.size(), kEpsilon, classes.data());
  EXPECT_EQ(classes[4], RayClass::Occluded);  // 0.5 s later: x = 7..9
  EXPECT_EQ(trace(), (std::vector<RayClass>{baseline_[0], baseline_[1], RayClass::Visible,
                                            RayClass::Visible, RayClass::Visible, baseline_[5]}))
      << "building slices changed the committed scene";
  // No velocity, no slices.
  ASSERT_TRUE(scene_->setVelocity(moving_, Vec3::Zero(), Vec3::Zero()).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_TRUE(scene_->motionSlices(*scene_->snapshot(), 0.0).value().empty());
}

// The moving box over x = 3..5 (y and z -1..1) at 4 m/s along +x is over 3.5..5.5 in
// slice 1; a margin of 0.5 m grows it to 3.0..6.0 (y and z -1.5..1.5) there and nowhere
// else: not in the committed scene, not the fixed box. Rays along +z at y = 0.2 unless
// said otherwise.
TEST_P(SceneValidation, AMarginGrowsMovingInstancesInTheSlicesOnly) {
  ASSERT_TRUE(scene_->setVelocity(moving_, Vec3(4, 0, 0), Vec3::Zero()).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  auto along = [](double x, double y, double z0) {
    return RayQuery{{float(x), float(y), float(z0)}, {float(x), float(y), 5.0f}};
  };
  const std::vector<RayQuery> rays = {
      along(5.8, 0.2, -5.0),  // 0: past the predicted box, inside its margin
      along(6.2, 0.2, -5.0),  // 1: past the margin too
      along(4.5, 1.3, -5.0),  // 2: above the box, inside the margin
      along(5.8, 0.2, 1.3),   // 3: starts inside the margin: a camera inside a grown box
      along(1.3, 0.2, -5.0),  // 4: beside the fixed box, which has no velocity
  };
  auto traceSlice = [&](const RaySnapshotPtr& slice) {
    std::vector<RayClass> classes(rays.size());
    slice->classify(rays.data(), rays.size(), kEpsilon, classes.data());
    return classes;
  };
  const RayClass kVisible = RayClass::Visible;
  const RayClass kOccluded = RayClass::Occluded;
  const RayClass kCollided = RayClass::Collided;

  const SceneSnapshotPtr snapshot = scene_->snapshot();
  auto grown = scene_->motionSlices(*snapshot, 0.5);
  ASSERT_TRUE(grown.isOk()) << grown.status().message();
  ASSERT_EQ(grown.value().size(), static_cast<size_t>(kMotionSlices));
  EXPECT_EQ(traceSlice(grown.value()[0]),
            (std::vector<RayClass>{kOccluded, kVisible, kOccluded, kCollided, kVisible}));
  EXPECT_EQ(scene_->motionSlices(*snapshot, 0.5).value(), grown.value())
      << "built again for the same margin";
  EXPECT_EQ(traceSlice(snapshot->rays),
            (std::vector<RayClass>{kVisible, kVisible, kVisible, kVisible, kVisible}))
      << "the committed scene was grown";

  // Another margin builds its own slices, and each margin's are kept for the commit
  // (two trackers with different margins sharing the scene do not rebuild every plan).
  auto exact = scene_->motionSlices(*snapshot, 0.0);
  ASSERT_TRUE(exact.isOk());
  EXPECT_NE(exact.value(), grown.value());
  EXPECT_EQ(scene_->motionSlices(*snapshot, 0.5).value(), grown.value())
      << "built again after another margin";
  EXPECT_EQ(traceSlice(exact.value()[0]),
            (std::vector<RayClass>{kVisible, kVisible, kVisible, kVisible, kVisible}));

  // The margin is in metres whatever the instance's scale: stretched twice along x, the
  // box is over 2.5..6.5 in slice 1 and grows to 2.0..7.0, not to 1.5..7.5.
  Mat4 stretched = translation(Vec3(4, 0, 0));
  stretched(0, 0) = 2.0;
  ASSERT_TRUE(scene_->setTransform(moving_, stretched).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  const std::vector<RaySnapshotPtr> slices = scene_->motionSlices(*scene_->snapshot(), 0.5).value();
  ASSERT_EQ(slices.size(), static_cast<size_t>(kMotionSlices));
  const std::vector<RayQuery> beside = {along(6.8, 0.2, -5.0), along(7.2, 0.2, -5.0),
                                        along(1.8, 0.2, -5.0)};
  std::vector<RayClass> classes(beside.size());
  slices[0]->classify(beside.data(), beside.size(), kEpsilon, classes.data());
  EXPECT_EQ(classes, (std::vector<RayClass>{kOccluded, kVisible, kVisible}));
}

// The inside probe's end (RaySnapshot::surfaceTopY): the highest Y of every occluding
// instance's bounds, in the committed scene and in each motion slice.
TEST_P(SceneValidation, EverySnapshotKnowsTheTopOfItsSurfaces) {
  EXPECT_EQ(scene_->snapshot()->rays->surfaceTopY(), 1.0);  // both unit boxes reach y = 1
  Scene empty(GetParam().make());
  EXPECT_EQ(empty.snapshot()->rays->surfaceTopY(), -kInf);

  // An instance no ray hits raises nothing; a quarter of a right angle about +z lifts the
  // box's corner (1, 1) to y = sqrt(2), here 2 m up.
  ASSERT_TRUE(scene_->addInstance(mesh_, translation(Vec3(0, 10, 0)), kInstanceNotOccluder).isOk());
  Mat4 turned = translation(Vec3(0, 2, 0));
  turned.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()).toRotationMatrix();
  ASSERT_TRUE(scene_->setTransform(fixed_, turned).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  const double turnedTop = 2 + std::sqrt(2.0);
  EXPECT_NEAR(scene_->snapshot()->rays->surfaceTopY(), turnedTop, 1e-12);

  // Rising at 2 m/s and grown by 0.5 m, the moving box's top is 1 + 0.25 s + 0.5 in slice
  // s; the slices below the turned box keep its top. The committed scene does not move.
  ASSERT_TRUE(scene_->setVelocity(moving_, Vec3(0, 2, 0), Vec3::Zero()).isOk());
  ASSERT_TRUE(scene_->commit().isOk());
  EXPECT_NEAR(scene_->snapshot()->rays->surfaceTopY(), turnedTop, 1e-12);
  auto slices = scene_->motionSlices(*scene_->snapshot(), 0.5);
  ASSERT_TRUE(slices.isOk()) << slices.status().message();
  ASSERT_EQ(slices.value().size(), static_cast<size_t>(kMotionSlices));
  for (int slice = 1; slice <= kMotionSlices; ++slice)
    EXPECT_NEAR(slices.value()[slice - 1]->surfaceTopY(), std::max(turnedTop, 1.5 + 0.25 * slice),
                1e-12)
        << "slice " << slice;
  EXPECT_NEAR(scene_->snapshot()->rays->surfaceTopY(), turnedTop, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    Backends, SceneValidation,
    ::testing::Values(BackendKind{"BruteForce",
                                  [] {
                                    return std::unique_ptr<RayBackend>(new BruteForceRayBackend);
                                  }},
                      BackendKind{"Embree", [] { return createEmbreeRayBackend(1); }}),
    [](const auto& info) { return info.param.name; });

// Hand-computed: a quarter turn about +y in one second at pi/2 rad/s turns the mesh's x
// axis onto -z and keeps its origin, which the linear velocity moves.
TEST(InstanceRecord, TransformAfterCarriesItOnAtConstantVelocity) {
  InstanceRecord record;
  record.transform = translation(Vec3(4, 0, 0));
  record.transform(0, 0) = 2.0;  // a scale along x, kept by the turn
  record.linearVelocity = Vec3(0, 1, 0);
  record.angularVelocity = Vec3(0, M_PI / 2, 0);
  EXPECT_TRUE(record.moves());
  const Mat4 after = record.transformAfter(1.0);
  const Vec3 xAxis = after.block<3, 1>(0, 0);
  EXPECT_LT((xAxis - Vec3(0, 0, -2)).norm(), 1e-12);
  EXPECT_LT((after.block<3, 1>(0, 1) - Vec3(0, 1, 0)).norm(), 1e-12);
  EXPECT_LT((after.block<3, 1>(0, 3) - Vec3(4, 1, 0)).norm(), 1e-12);
  EXPECT_TRUE(record.transformAfter(0.0) == record.transform);
  EXPECT_FALSE(InstanceRecord{}.moves());
}

// A refusal that only the backend can know of (Embree running out of memory) leaves the
// scene unchanged too.
TEST(SceneBackendFailure, OutOfMemoryInTheBackendLeavesTheSceneUnchanged) {
  auto created = EmbreeRayBackend::create(1);
  ASSERT_TRUE(created.isOk());
  EmbreeRayBackend* embree = created.value().get();
  Scene scene(std::move(created).value());
  const MeshData box = makeBox(Vec3(1, 1, 1));
  auto first = scene.addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                             box.triangleCount());
  ASSERT_TRUE(first.isOk());
  embree->setMemoryLimitForTesting(1);
  auto refused = scene.addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                               box.triangleCount());
  ASSERT_FALSE(refused.isOk());
  EXPECT_EQ(refused.status().code(), StatusCode::OutOfMemory);
  EXPECT_EQ(scene.meshCount(), 1u);
  embree->setMemoryLimitForTesting(0);
  auto second = scene.addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                              box.triangleCount());
  ASSERT_TRUE(second.isOk());
  EXPECT_EQ(second.value(), first.value() + 1);
}

}  // namespace
}  // namespace cinetrack::test
