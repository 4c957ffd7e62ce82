// SPDX-License-Identifier: MIT
// The target frame and viewpoint placement (docs/DESIGN.md#goal-viewpoints and docs/DESIGN.md#coordinates): behind is
// -heading, right is heading x up, elevation above the horizontal plane. Expected
// positions are worked out by hand from d, phi and theta.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/prediction/PathHeading.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {
namespace {

constexpr double kTol = 1e-9;

void expectNear(const Vec3& actual, const Vec3& expected, double tol = kTol) {
  EXPECT_NEAR(actual.x(), expected.x(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.y(), expected.y(), tol) << "actual " << actual.transpose();
  EXPECT_NEAR(actual.z(), expected.z(), tol) << "actual " << actual.transpose();
}

TEST(TargetFrame, FacingMinusZHasRightPlusXAndBehindPlusZ) {
  // (0,0,-1) x (0,1,0) = (0*0 - (-1)*1, (-1)*0 - 0*0, 0*1 - 0*0) = (1, 0, 0).
  const TargetFrame frame(Vec3::Zero(), Vec3(0, 0, -1));
  expectNear(frame.right(), Vec3(1, 0, 0));
  expectNear(frame.behind(), Vec3(0, 0, 1));
}

TEST(TargetFrame, FacingPlusXHasRightPlusZ) {
  // (1,0,0) x (0,1,0) = (0*0 - 0*1, 0*0 - 1*0, 1*1 - 0*0) = (0, 0, 1).
  const TargetFrame frame(Vec3::Zero(), Vec3(1, 0, 0));
  expectNear(frame.right(), Vec3(0, 0, 1));
  expectNear(frame.behind(), Vec3(-1, 0, 0));
}

TEST(TargetFrame, HeadingIsFlattenedAndNormalised) {
  const TargetFrame frame(Vec3::Zero(), Vec3(0, 5, -2));
  expectNear(frame.heading(), Vec3(0, 0, -1));
  const TargetFrame diagonal(Vec3::Zero(), Vec3(3, 1, 4));
  expectNear(diagonal.heading(), Vec3(0.6, 0, 0.8));
}

TEST(TargetFrame, VerticalOrZeroHeadingFallsBackToMinusZ) {
  expectNear(TargetFrame(Vec3::Zero(), Vec3(0, 1, 0)).heading(), kDefaultHeading);
  expectNear(TargetFrame(Vec3::Zero(), Vec3::Zero()).heading(), kDefaultHeading);
  expectNear(TargetFrame(Vec3::Zero(), Vec3(NAN, 0, 1)).heading(), kDefaultHeading);
}

TEST(TargetFrame, ThreeQuarterBackRightViewpoint) {
  // (4, 20, 30), target at the origin facing -Z, sphere centre (0, 1.2, 0):
  // horizontal 4 cos 20 = 3.758770483, up 4 sin 20 = 1.368080573;
  // behind (+Z) 3.758770483 cos 30 = 3.255190725, right (+X) 3.758770483 sin 30 = 1.879385242.
  const TargetFrame frame(Vec3(0, 1.2, 0), Vec3(0, 0, -1));
  expectNear(frame.cameraPosition({4, 20, 30}), Vec3(1.879385242, 2.568080573, 3.255190725), 1e-8);
  expectNear(frame.cameraPosition({4, 20, -30}), Vec3(-1.879385242, 2.568080573, 3.255190725),
             1e-8);
}

TEST(TargetFrame, StraightBehindSideAndHighViewpoints) {
  const TargetFrame frame(Vec3(0, 1.2, 0), Vec3(0, 0, -1));
  // (4, 15, 0): 4 cos 15 = 3.863703305 behind, 4 sin 15 = 1.035276180 up.
  expectNear(frame.cameraPosition({4, 15, 0}), Vec3(0, 2.235276180, 3.863703305), 1e-8);
  // (4, 10, 90): 4 cos 10 = 3.939231012 to the right, 4 sin 10 = 0.694592711 up.
  expectNear(frame.cameraPosition({4, 10, 90}), Vec3(3.939231012, 1.894592711, 0), 1e-8);
  expectNear(frame.cameraPosition({4, 10, -90}), Vec3(-3.939231012, 1.894592711, 0), 1e-8);
  // (6, 60, 0): 6 cos 60 = 3 behind, 6 sin 60 = 5.196152423 up.
  expectNear(frame.cameraPosition({6, 60, 0}), Vec3(0, 6.396152423, 3), 1e-8);
  // (4, 15, 150): front-right; 3.863703305 * cos 150 = -3.346065215 (in front, -Z),
  // 3.863703305 * sin 150 = 1.931851653 right.
  expectNear(frame.cameraPosition({4, 15, 150}), Vec3(1.931851653, 2.235276180, -3.346065215),
             1e-8);
}

TEST(TargetFrame, ViewpointFollowsAnotherHeading) {
  // Facing +X: behind is -X, right is +Z. (4, 20, 30) around centre (10, 1.2, -5).
  const TargetFrame frame(Vec3(10, 1.2, -5), Vec3(2, 0, 0));
  expectNear(frame.cameraPosition({4, 20, 30}),
             Vec3(10 - 3.255190725, 1.2 + 1.368080573, -5 + 1.879385242), 1e-8);
}

TEST(TargetFrame, EveryViewpointIsAtItsDistance) {
  const TargetFrame frame(Vec3(3, 4, 5), Vec3(0.3, 0, -0.7));
  for (const Viewpoint& v : GoalConfig::defaultViewpoints())
    EXPECT_NEAR((frame.cameraPosition(v) - frame.centre()).norm(), v.distance, 1e-12);
}

TEST(TargetFrame, AtPathEndUsesLastStepAndOffset) {
  const std::vector<Vec3> path{{0, 0, 0}, {0, 0, -1}, {1, 0, -1}};
  const TargetFrame frame = TargetFrame::atPathEnd(path, Vec3(0, 1.2, 0), Vec3(0, 0, -1));
  expectNear(frame.centre(), Vec3(1, 1.2, -1));
  expectNear(frame.heading(), Vec3(1, 0, 0));
}

TEST(PathHeading, LastStepDecidesAndIsHorizontal) {
  const std::vector<Vec3> path{{0, 0, 0}, {1, 0, 0}, {1, 0.5, 1}};
  expectNear(pathEndHeading(path, Vec3(1, 0, 0)), Vec3(0, 0, 1));
}

TEST(PathHeading, PathEndingAtRestUsesTheDirectionItArrivedIn) {
  // Moves along -X, then stands still for the rest of the horizon.
  const std::vector<Vec3> path{{0, 0, 0}, {-1, 0, 0}, {-2, 0, 0}, {-2, 0, 0}, {-2, 0, 0}};
  expectNear(pathEndHeading(path, Vec3(0, 0, -1)), Vec3(-1, 0, 0));
}

TEST(PathHeading, TinyJitterAtTheEndIsIgnored) {
  // The last steps move by 1e-7 m, below the 1e-6 m threshold: the approach along +Z
  // measured to the end point decides.
  const std::vector<Vec3> path{{0, 0, 0}, {0, 0, 1}, {1e-7, 0, 1}, {0, 0, 1}};
  expectNear(pathEndHeading(path, Vec3(1, 0, 0)), Vec3(0, 0, 1), 1e-6);
}

TEST(PathHeading, NoHorizontalMotionUsesTheFallback) {
  const std::vector<Vec3> still{{2, 0, 2}, {2, 0, 2}, {2, 0, 2}};
  expectNear(pathEndHeading(still, Vec3(0, 0, 3)), Vec3(0, 0, 1));
  const std::vector<Vec3> falling{{0, 3, 0}, {0, 2, 0}, {0, 1, 0}};
  expectNear(pathEndHeading(falling, Vec3(-1, 0, 0)), Vec3(-1, 0, 0));
  const std::vector<Vec3> single{{0, 0, 0}};
  expectNear(pathEndHeading(single, Vec3(1, 0, 1)), Vec3(M_SQRT1_2, 0, M_SQRT1_2));
  expectNear(pathEndHeading({}, Vec3(0, 1, 0)), kDefaultHeading);
}

TEST(PathHeading, HorizontalDirectionRespectsTheThreshold) {
  EXPECT_FALSE(horizontalDirection(Vec3(5e-7, 3, 0)).has_value());
  ASSERT_TRUE(horizontalDirection(Vec3(2e-6, 3, 0)).has_value());
  expectNear(*horizontalDirection(Vec3(2e-6, 3, 0)), Vec3(1, 0, 0));
  EXPECT_FALSE(horizontalDirection(Vec3(INFINITY, 0, 0)).has_value());
}

}  // namespace
}  // namespace cinetrack
