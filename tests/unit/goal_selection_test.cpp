// SPDX-License-Identifier: MIT
// Goal viewpoint selection (paper 4.2, docs/DESIGN.md#goal-viewpoints) against small fake ray
// snapshots written here: analytic axis-aligned boxes (closed, outward normals, so a
// camera inside one sees back faces) and a scripted snapshot whose classes are set per
// (viewpoint, sample). No ray backend is needed.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/math/FibonacciSphere.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/viewpoints/GoalSelector.h"

namespace cinetrack {
namespace {

Vec3 toVec3(const float* p) {
  return Vec3(p[0], p[1], p[2]);
}

// Counts calls and keeps the last batch, so tests can check what was cast.
class RecordingSnapshot : public RaySnapshot {
 public:
  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override {
    ++calls;
    lastEpsilon = epsilon;
    lastRays.assign(rays, rays + count);
    for (size_t i = 0; i < count; ++i)
      classes[i] = classifyOne(toVec3(rays[i].origin), toVec3(rays[i].target), epsilon);
  }
  virtual RayClass classifyOne(const Vec3& origin, const Vec3& target, float epsilon) const = 0;

  mutable int calls = 0;
  mutable float lastEpsilon = 0.0f;
  mutable std::vector<RayQuery> lastRays;
};

class EmptySnapshot final : public RecordingSnapshot {
 public:
  RayClass classifyOne(const Vec3&, const Vec3&, float) const override { return RayClass::Visible; }
};

struct Box {
  Vec3 min, max;
};

// Closed boxes with outward normals: a ray starting outside first meets a front face
// (Occluded), one starting inside first meets a back face on its way out (Collided).
class BoxSnapshot final : public RecordingSnapshot {
 public:
  explicit BoxSnapshot(std::vector<Box> boxes) : boxes_(std::move(boxes)) {}

  RayClass classifyOne(const Vec3& origin, const Vec3& target, float epsilon) const override {
    const Vec3 delta = target - origin;
    const double length = delta.norm();
    const Vec3 direction = delta / length;
    const double tfar = length - epsilon;
    double nearest = std::numeric_limits<double>::infinity();
    RayClass nearestClass = RayClass::Visible;
    for (const Box& box : boxes_) {
      double enter = -std::numeric_limits<double>::infinity();
      double exit = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (direction[a] == 0.0) {
          if (origin[a] < box.min[a] || origin[a] > box.max[a]) enter = exit + 1.0;
          continue;
        }
        double t0 = (box.min[a] - origin[a]) / direction[a];
        double t1 = (box.max[a] - origin[a]) / direction[a];
        if (t0 > t1) std::swap(t0, t1);
        enter = std::max(enter, t0);
        exit = std::min(exit, t1);
      }
      if (enter > exit || exit <= 0.0) continue;
      const bool inside = enter <= 0.0;
      const double hit = inside ? exit : enter;
      if (hit < tfar && hit < nearest) {
        nearest = hit;
        nearestClass = inside ? RayClass::Collided : RayClass::Occluded;
      }
    }
    return nearestClass;
  }

 private:
  std::vector<Box> boxes_;
};

// Classes set per (camera, sample): the ray's origin and target are matched to the
// nearest expected camera position and sample point. A camera's inside probe (straight
// up, to the world bound: these snapshots never went through a Scene) reads what
// `probe` says for that camera, Visible unless set.
class ScriptedSnapshot final : public RecordingSnapshot {
 public:
  ScriptedSnapshot(std::vector<Vec3> cameras, std::vector<Vec3> targets,
                   std::function<RayClass(size_t camera, size_t sample)> script,
                   std::function<RayClass(size_t camera)> probe = nullptr)
      : cameras_(std::move(cameras)),
        targets_(std::move(targets)),
        script_(std::move(script)),
        probe_(std::move(probe)) {}

  RayClass classifyOne(const Vec3& origin, const Vec3& target, float) const override {
    if (target.y() == kMaxCoordinateMagnitude) {
      const size_t camera = nearest(cameras_, origin);
      return probe_ ? probe_(camera) : RayClass::Visible;
    }
    return script_(nearest(cameras_, origin), nearest(targets_, target));
  }

 private:
  static size_t nearest(const std::vector<Vec3>& points, const Vec3& p) {
    size_t best = 0;
    for (size_t i = 1; i < points.size(); ++i)
      if ((points[i] - p).norm() < (points[best] - p).norm()) best = i;
    EXPECT_LT((points[best] - p).norm(), 1e-5) << "a ray from or to an unexpected point";
    return best;
  }

  std::vector<Vec3> cameras_;
  std::vector<Vec3> targets_;
  std::function<RayClass(size_t, size_t)> script_;
  std::function<RayClass(size_t)> probe_;
};

class GoalSelectionTest : public ::testing::Test {
 protected:
  GoalSelectionTest()
      : frame_(Vec3(0, 1.2, 0), Vec3(0, 0, -1)),
        viewpoints_(GoalConfig::defaultViewpoints()),
        selector_(GoalSelector::fromConfig(PlannerConfig{}).value()) {}

  std::vector<Vec3> cameras() const {
    std::vector<Vec3> out;
    for (const Viewpoint& v : viewpoints_) out.push_back(frame_.cameraPosition(v));
    return out;
  }
  std::vector<Vec3> targets() const {
    std::vector<Vec3> out;
    for (const Vec3& offset : selector_.sampleOffsets()) out.push_back(frame_.centre() + offset);
    return out;
  }

  GoalSelection select(const RaySnapshot& rays) {
    GoalSelection out;
    const Status status = selector_.select(viewpoints_, rays, frame_, out);
    EXPECT_TRUE(status.isOk()) << status.message();
    return out;
  }

  TargetFrame frame_;  // target at the origin facing -Z: behind is +Z, right is +X
  std::vector<Viewpoint> viewpoints_;
  GoalSelector selector_;
};

TEST_F(GoalSelectionTest, EmptySceneTakesTheFirstViewpointInOneBatch) {
  EmptySnapshot rays;
  const auto goal = select(rays);
  EXPECT_EQ(goal.index, 0);
  EXPECT_TRUE(goal.qualified);
  EXPECT_TRUE(goal.position.isApprox(frame_.cameraPosition(viewpoints_[0])));
  ASSERT_EQ(goal.viewpoints.size(), viewpoints_.size());
  for (const ViewpointVisibility& v : goal.viewpoints) {
    EXPECT_EQ(v.occludedFraction, 0.0);
    EXPECT_EQ(v.collidedFraction, 0.0);
    EXPECT_FALSE(v.inside);
    EXPECT_TRUE(v.qualifies);
  }
  EXPECT_EQ(rays.calls, 1);
  EXPECT_EQ(rays.lastRays.size(), viewpoints_.size() * (20 + 1));  // and one probe each
  EXPECT_FLOAT_EQ(rays.lastEpsilon, 1e-4f);
}

TEST_F(GoalSelectionTest, RaysRunFromEachCameraToEverySampleOnTheSphere) {
  EmptySnapshot rays;
  select(rays);
  const auto cams = cameras();
  const auto tgts = targets();
  ASSERT_EQ(tgts.size(), 20u);
  for (size_t v = 0; v < cams.size(); ++v) {
    for (size_t s = 0; s < tgts.size(); ++s) {
      const RayQuery& ray = rays.lastRays[v * tgts.size() + s];
      EXPECT_LT((toVec3(ray.origin) - cams[v]).norm(), 1e-6);
      EXPECT_LT((toVec3(ray.target) - tgts[s]).norm(), 1e-6);
      EXPECT_NEAR((tgts[s] - frame_.centre()).norm(), 0.4, 1e-12);
    }
    // After every sight ray, one inside probe per camera, up to the world bound.
    const RayQuery& probe = rays.lastRays[cams.size() * tgts.size() + v];
    EXPECT_LT((toVec3(probe.origin) - cams[v]).norm(), 1e-6);
    const RayQuery expected = insideProbe(probe.origin, 1e7f);
    EXPECT_EQ(probe.target[0], expected.target[0]);
    EXPECT_EQ(probe.target[1], 1e7f);
    EXPECT_EQ(probe.target[2], expected.target[2]);
  }
}

TEST_F(GoalSelectionTest, WallBehindRightSkipsToBehindLeft) {
  // Viewpoint 0 (4, 20, 30) sits at x = +1.88, z = 3.26; its rays cross z in [1.5, 2]
  // at x >= 0.67. Viewpoint 1 mirrors it at x = -1.88 and never reaches x = 0.3.
  BoxSnapshot rays({{Vec3(0.3, -1, 1.5), Vec3(5, 6, 2.0)}});
  const auto goal = select(rays);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].occludedFraction, 1.0);
  EXPECT_FALSE(goal.viewpoints[0].qualifies);
  EXPECT_DOUBLE_EQ(goal.viewpoints[1].occludedFraction, 0.0);
  EXPECT_EQ(goal.index, 1);
  EXPECT_TRUE(goal.qualified);
  EXPECT_TRUE(goal.position.isApprox(frame_.cameraPosition(viewpoints_[1])));
}

TEST_F(GoalSelectionTest, FirstClearViewpointInPriorityOrderWins) {
  // Walls behind-right and behind-left hide viewpoints 0 and 1; straight behind (4, 15, 0)
  // looks through the 0.6 m gap between them. The side views (3, 4) are clear too but
  // come later.
  BoxSnapshot rays(
      {{Vec3(0.3, -1, 1.5), Vec3(5, 6, 2.0)}, {Vec3(-5, -1, 1.5), Vec3(-0.3, 6, 2.0)}});
  const auto goal = select(rays);
  EXPECT_FALSE(goal.viewpoints[0].qualifies);
  EXPECT_FALSE(goal.viewpoints[1].qualifies);
  EXPECT_TRUE(goal.viewpoints[2].qualifies);
  EXPECT_TRUE(goal.viewpoints[3].qualifies);
  EXPECT_EQ(goal.index, 2);
  EXPECT_TRUE(goal.qualified);
}

TEST_F(GoalSelectionTest, CameraInsideGeometryIsDisqualified) {
  // A closed box around viewpoint 0's camera: every ray leaves through a back face.
  const Vec3 camera = frame_.cameraPosition(viewpoints_[0]);
  BoxSnapshot rays({{camera - Vec3(0.2, 0.2, 0.2), camera + Vec3(0.2, 0.2, 0.2)}});
  const auto goal = select(rays);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].collidedFraction, 1.0);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].occludedFraction, 0.0);
  EXPECT_TRUE(goal.viewpoints[0].inside);
  EXPECT_EQ(goal.index, 1);
}

TEST_F(GoalSelectionTest, ACameraInsideTheBoxTheTargetStandsInIsDisqualified) {
  // A closed box around the target sphere and viewpoint 0's camera (x = +1.88, z =
  // +3.26, y = 1.2 + 4 sin 20 = 2.57) but no other viewpoint's: from viewpoint 0 every
  // sight ray stays inside and reads Visible; only its probe, leaving through the top,
  // says it is inside. The others see the target behind the box's faces.
  const Vec3 camera = frame_.cameraPosition(viewpoints_[0]);
  ASSERT_NEAR(camera.x(), 1.88, 0.01);
  BoxSnapshot rays({{Vec3(-0.5, 0, -0.5), Vec3(2.5, 3, 3.5)}});
  const auto goal = select(rays);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].occludedFraction, 0.0);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].collidedFraction, 0.0);
  EXPECT_TRUE(goal.viewpoints[0].inside);
  EXPECT_FALSE(goal.viewpoints[0].qualifies);
  for (size_t v = 1; v < viewpoints_.size(); ++v) {
    EXPECT_FALSE(goal.viewpoints[v].inside) << v;
    EXPECT_DOUBLE_EQ(goal.viewpoints[v].occludedFraction, 1.0) << v;
  }
  // No viewpoint qualifies; the inside one, clear as its sight rays are, ranks after every
  // outside one, so the tie of the others at N blocked goes to the earliest of them.
  EXPECT_FALSE(goal.qualified);
  EXPECT_EQ(goal.index, 1);
}

TEST_F(GoalSelectionTest, AnInsideViewpointRanksAfterEveryOutsideOne) {
  // Scripted: viewpoint 0 inside (probe Collided) with every sight ray Visible; viewpoint 1
  // outside with 19 of 20 occluded; the rest outside and fully occluded. The least blocked
  // is viewpoint 1; viewpoint 0 ranks after all the outside ones.
  ScriptedSnapshot rays(
      cameras(), targets(),
      [](size_t camera, size_t sample) {
        if (camera == 0) return RayClass::Visible;
        if (camera == 1) return sample < 19 ? RayClass::Occluded : RayClass::Visible;
        return RayClass::Occluded;
      },
      [](size_t camera) { return camera == 0 ? RayClass::Collided : RayClass::Visible; });
  const auto goal = select(rays);
  EXPECT_TRUE(goal.viewpoints[0].inside);
  EXPECT_FALSE(goal.viewpoints[0].qualifies);
  EXPECT_FALSE(goal.qualified);
  EXPECT_EQ(goal.index, 1);

  // A probe that reads Occluded (a roof above the camera, seen from below) is no inside.
  ScriptedSnapshot roofed(
      cameras(), targets(), [](size_t, size_t) { return RayClass::Visible; },
      [](size_t) { return RayClass::Occluded; });
  const auto clear = select(roofed);
  EXPECT_FALSE(clear.viewpoints[0].inside);
  EXPECT_TRUE(clear.qualified);
  EXPECT_EQ(clear.index, 0);
}

TEST_F(GoalSelectionTest, OneCollidedRayDisqualifiesEvenWithNothingOccluded) {
  ScriptedSnapshot rays(cameras(), targets(), [](size_t camera, size_t sample) {
    return camera == 0 && sample == 7 ? RayClass::Collided : RayClass::Visible;
  });
  const auto goal = select(rays);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].collidedFraction, 0.05);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].occludedFraction, 0.0);
  EXPECT_FALSE(goal.viewpoints[0].qualifies);
  EXPECT_EQ(goal.index, 1);
  EXPECT_TRUE(goal.qualified);
}

TEST_F(GoalSelectionTest, OccludedFractionAtTheLimitQualifies) {
  // The two highest Fibonacci samples (y = 0.95 r and 0.85 r) hidden from every camera:
  // 2 of 20 = 0.1 = goal.max_occluded, accepted.
  const double centreY = frame_.centre().y();
  const std::vector<Vec3> samples = targets();
  ScriptedSnapshot rays(cameras(), samples, [&](size_t, size_t sample) {
    return samples[sample].y() > centreY + 0.8 * 0.4 ? RayClass::Occluded : RayClass::Visible;
  });
  const auto goal = select(rays);
  EXPECT_DOUBLE_EQ(goal.viewpoints[0].occludedFraction, 0.1);
  EXPECT_TRUE(goal.viewpoints[0].qualifies);
  EXPECT_EQ(goal.index, 0);
  EXPECT_TRUE(goal.qualified);
}

TEST_F(GoalSelectionTest, OneRayPastTheLimitDoesNotQualifyAndTiesGoToTheEarlier) {
  // Three samples (y = 0.95 r, 0.85 r, 0.75 r) hidden from every camera: 0.15 > 0.1
  // everywhere, all tie, so the first viewpoint is the fallback.
  const double centreY = frame_.centre().y();
  const std::vector<Vec3> samples = targets();
  ScriptedSnapshot rays(cameras(), samples, [&](size_t, size_t sample) {
    return samples[sample].y() > centreY + 0.7 * 0.4 ? RayClass::Occluded : RayClass::Visible;
  });
  const auto goal = select(rays);
  for (const ViewpointVisibility& v : goal.viewpoints) {
    EXPECT_DOUBLE_EQ(v.occludedFraction, 0.15);
    EXPECT_FALSE(v.qualifies);
  }
  EXPECT_EQ(goal.index, 0);
  EXPECT_FALSE(goal.qualified);
}

TEST_F(GoalSelectionTest, AllBlockedFallsBackToTheLowestOccludedPlusCollided) {
  // Per viewpoint: {occluded, collided} rays of 20. Lowest sum 3 at viewpoints 3 and 4;
  // 3 comes first. Its one collided ray counts towards the sum like an occluded one.
  const std::array<std::array<size_t, 2>, 8> blocked{
      {{20, 0}, {5, 1}, {4, 0}, {2, 1}, {3, 0}, {10, 0}, {0, 20}, {10, 0}}};
  ScriptedSnapshot rays(cameras(), targets(), [&](size_t camera, size_t sample) {
    const auto& b = blocked[camera];
    if (sample < b[0]) return RayClass::Occluded;
    if (sample < b[0] + b[1]) return RayClass::Collided;
    return RayClass::Visible;
  });
  const auto goal = select(rays);
  EXPECT_FALSE(goal.qualified);
  EXPECT_EQ(goal.index, 3);
  EXPECT_TRUE(goal.position.isApprox(frame_.cameraPosition(viewpoints_[3])));
  for (size_t v = 0; v < blocked.size(); ++v) {
    EXPECT_DOUBLE_EQ(goal.viewpoints[v].occludedFraction, static_cast<double>(blocked[v][0]) / 20.0)
        << v;
    EXPECT_DOUBLE_EQ(goal.viewpoints[v].collidedFraction, static_cast<double>(blocked[v][1]) / 20.0)
        << v;
    EXPECT_FALSE(goal.viewpoints[v].qualifies) << v;
  }
}

TEST_F(GoalSelectionTest, ResultBufferFollowsTheViewpointCount) {
  EmptySnapshot rays;
  GoalSelection out;
  ASSERT_TRUE(selector_.select(viewpoints_, rays, frame_, out).isOk());
  EXPECT_EQ(out.viewpoints.size(), 8u);
  const std::vector<Viewpoint> two{{5, 30, 180}, {4, 20, 30}};
  ASSERT_TRUE(selector_.select(two, rays, frame_, out).isOk());
  EXPECT_EQ(out.viewpoints.size(), 2u);
  EXPECT_EQ(out.index, 0);
  // (5, 30, 180): straight in front (-Z), 5 cos 30 = 4.330127019 out, 2.5 up.
  EXPECT_TRUE(out.position.isApprox(Vec3(0, 3.7, -4.330127019), 1e-9));
}

TEST(GoalSelector, RefusesBadSetupAndEmptyViewpoints) {
  EXPECT_EQ(GoalSelector::create({}, 1e-4f, 0.1).status().code(), StatusCode::InvalidArgument);
  EXPECT_EQ(GoalSelector::create({Vec3(NAN, 0, 0)}, 1e-4f, 0.1).status().code(),
            StatusCode::InvalidArgument);
  EXPECT_EQ(GoalSelector::create({Vec3(0, 1, 0)}, -1.0f, 0.1).status().code(),
            StatusCode::InvalidArgument);
  const auto badFraction = GoalSelector::create({Vec3(0, 1, 0)}, 1e-4f, 1.5);
  EXPECT_EQ(badFraction.status().code(), StatusCode::InvalidArgument);
  EXPECT_NE(badFraction.status().message().find("goal.max_occluded"), std::string::npos);

  PlannerConfig noSamples;
  noSamples.target.samples = 0;
  EXPECT_NE(GoalSelector::fromConfig(noSamples).status().message().find("target.samples"),
            std::string::npos);

  auto selector = GoalSelector::fromConfig(PlannerConfig{}).value();
  EmptySnapshot rays;
  GoalSelection out;
  const Status status = selector.select({}, rays, TargetFrame(), out);
  EXPECT_EQ(status.code(), StatusCode::InvalidArgument);
  EXPECT_NE(status.message().find("viewpoints"), std::string::npos);
  EXPECT_EQ(rays.calls, 0);
}

TEST(GoalSelector, FromConfigScalesTheFibonacciSamples) {
  PlannerConfig config;
  config.target.samples = 12;
  config.target.radiusM = 0.25;
  const auto selector = GoalSelector::fromConfig(config).value();
  const auto unit = fibonacciSphere(12);
  ASSERT_EQ(selector.sampleOffsets().size(), 12u);
  for (size_t i = 0; i < unit.size(); ++i)
    EXPECT_TRUE(selector.sampleOffsets()[i].isApprox(unit[i] * 0.25));
}

}  // namespace
}  // namespace cinetrack
