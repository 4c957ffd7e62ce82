// SPDX-License-Identifier: MIT
#pragma once
// The exact contact between a capsule and one triangle, in double, for the physics
// predictor's level (BulletLevel.h). Bullet would answer each capsule-triangle pair with
// GJK, about 20 support-point queries per triangle per substep; the closest points between
// the capsule's axis and the triangle give the same single contact directly.

#include "sdk/math/Types.h"

namespace cinetrack {

// Ericson, Real-Time Collision Detection, 5.1.5: the point of triangle abc nearest p.
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Ericson 5.1.9: the closest points of segments p0-p1 (onP) and q0-q1 (onQ).
void closestBetweenSegments(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1,
                            Vec3& onP, Vec3& onQ);

struct CapsuleContact {
  Vec3 normal;   // on the triangle, pointing at the capsule
  Vec3 point;    // on the triangle
  double depth;  // signed distance between the surfaces, negative when they overlap
};

// The contact between the capsule of the given radius with axis p0-p1 and triangle v,
// when their surfaces are closer than reach - radius; false otherwise and for a
// degenerate triangle (its neighbours carry the surface). An axis piercing the face is
// pushed out along the face normal, on the side needing the shorter push.
bool capsuleTriangleContact(const Vec3& p0, const Vec3& p1, double radius, double reach,
                            const Vec3 (&v)[3], CapsuleContact& contact);

}  // namespace cinetrack
