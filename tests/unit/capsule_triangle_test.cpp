// SPDX-License-Identifier: MIT
// The capsule-triangle contact of the physics predictor's level (sdk/prediction/
// CapsuleTriangle.h) on cases whose answer is known in closed form: a capsule standing on
// a floor, one beside an edge, one whose axis pierces the face, and the pairs that give no
// contact.

#include <gtest/gtest.h>

#include "sdk/prediction/CapsuleTriangle.h"

namespace cinetrack {
namespace {

constexpr double kTol = 1e-12;
constexpr double kRadius = 0.3;
constexpr double kReach = 0.4;  // the radius and a contact margin

// A floor triangle in y = 0 around the origin, wound counter-clockwise seen from above.
const Vec3 kFloor[3] = {Vec3(-2, 0, 2), Vec3(2, 0, 2), Vec3(0, 0, -2)};

TEST(CapsuleTriangle, StandingOnTheFloorTouchesBelowTheLowerEnd) {
  CapsuleContact contact;
  ASSERT_TRUE(
      capsuleTriangleContact(Vec3(0, 0.35, 0), Vec3(0, 1.5, 0), kRadius, kReach, kFloor, contact));
  EXPECT_NEAR(contact.normal.y(), 1.0, kTol);
  EXPECT_NEAR((contact.point - Vec3(0, 0, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR(contact.depth, 0.05, kTol);
}

TEST(CapsuleTriangle, BelowTheFloorTheNormalPointsDown) {
  CapsuleContact contact;
  ASSERT_TRUE(capsuleTriangleContact(Vec3(0, -0.25, 0), Vec3(0, -1.5, 0), kRadius, kReach, kFloor,
                                     contact));
  EXPECT_NEAR(contact.normal.y(), -1.0, kTol);
  EXPECT_NEAR(contact.depth, -0.05, kTol);
}

TEST(CapsuleTriangle, OutOfReachGivesNoContact) {
  CapsuleContact contact;
  EXPECT_FALSE(
      capsuleTriangleContact(Vec3(0, 0.5, 0), Vec3(0, 1.5, 0), kRadius, kReach, kFloor, contact));
  // Beside the triangle, farther than reach from its nearest edge.
  EXPECT_FALSE(
      capsuleTriangleContact(Vec3(0, 0, 2.5), Vec3(0, 1, 2.5), kRadius, kReach, kFloor, contact));
}

TEST(CapsuleTriangle, DegenerateTriangleGivesNoContact) {
  const Vec3 line[3] = {Vec3(-1, 0, 0), Vec3(0, 0, 0), Vec3(1, 0, 0)};
  CapsuleContact contact;
  EXPECT_FALSE(
      capsuleTriangleContact(Vec3(0, 0.1, 0), Vec3(0, 1.5, 0), kRadius, kReach, line, contact));
}

TEST(CapsuleTriangle, UprightBesideAnEdgeTouchesTheEdgeHorizontally) {
  // The edge from (-2, 0, 2) to (2, 0, 2); the capsule's axis 0.35 beyond it, crossing y = 0.
  CapsuleContact contact;
  ASSERT_TRUE(capsuleTriangleContact(Vec3(0, -1, 2.35), Vec3(0, 1, 2.35), kRadius, kReach, kFloor,
                                     contact));
  EXPECT_NEAR((contact.normal - Vec3(0, 0, 1)).norm(), 0.0, kTol);
  EXPECT_NEAR((contact.point - Vec3(0, 0, 2)).norm(), 0.0, kTol);
  EXPECT_NEAR(contact.depth, 0.05, kTol);
}

TEST(CapsuleTriangle, PiercingAxisIsPushedOutTheShorterWay) {
  // Mostly above the floor: pushed up by the part below, plus the radius.
  CapsuleContact contact;
  ASSERT_TRUE(
      capsuleTriangleContact(Vec3(0, -0.1, 0), Vec3(0, 1.5, 0), kRadius, kReach, kFloor, contact));
  EXPECT_NEAR(contact.normal.y(), 1.0, kTol);
  EXPECT_NEAR((contact.point - Vec3(0, 0, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR(contact.depth, -(0.1 + kRadius), kTol);
  // Mostly below: pushed down.
  ASSERT_TRUE(
      capsuleTriangleContact(Vec3(0, 0.1, 0), Vec3(0, -1.5, 0), kRadius, kReach, kFloor, contact));
  EXPECT_NEAR(contact.normal.y(), -1.0, kTol);
  EXPECT_NEAR(contact.depth, -(0.1 + kRadius), kTol);
}

TEST(CapsuleTriangle, ClosestPointsOfTriangleAndSegments) {
  EXPECT_NEAR(
      (closestOnTriangle(Vec3(0, 3, 0), kFloor[0], kFloor[1], kFloor[2]) - Vec3(0, 0, 0)).norm(),
      0.0, kTol);
  EXPECT_NEAR(
      (closestOnTriangle(Vec3(-5, 1, 5), kFloor[0], kFloor[1], kFloor[2]) - kFloor[0]).norm(), 0.0,
      kTol);
  Vec3 onP, onQ;
  closestBetweenSegments(Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(1, 1, -1), Vec3(1, 1, 1), onP, onQ);
  EXPECT_NEAR((onP - Vec3(1, 0, 0)).norm(), 0.0, kTol);
  EXPECT_NEAR((onQ - Vec3(1, 1, 0)).norm(), 0.0, kTol);
  // A point-like segment against a segment: its nearest point on the other.
  closestBetweenSegments(Vec3(3, 1, 0), Vec3(3, 1, 0), Vec3(0, 0, 0), Vec3(2, 0, 0), onP, onQ);
  EXPECT_NEAR((onQ - Vec3(2, 0, 0)).norm(), 0.0, kTol);
}

}  // namespace
}  // namespace cinetrack
