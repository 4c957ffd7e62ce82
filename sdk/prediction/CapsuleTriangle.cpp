// SPDX-License-Identifier: MIT
#include "sdk/prediction/CapsuleTriangle.h"

#include <algorithm>
#include <cmath>

namespace cinetrack {
namespace {

// Whether p lies over the triangle: inside all three edges seen along the normal n.
bool overTriangle(const Vec3& n, const Vec3 (&v)[3], const Vec3& p) {
  for (int edge = 0; edge < 3; ++edge)
    if (n.dot((v[(edge + 1) % 3] - v[edge]).cross(p - v[edge])) < 0) return false;
  return true;
}

// The axis p0-p1 runs from height h0 to h1 (opposite signs) over the face with normal n:
// when the point where it crosses the plane lies on the triangle, the contact pushing the
// capsule out on the side that needs the shorter push.
bool piercingContact(const Vec3& p0, const Vec3& p1, double h0, double h1, const Vec3& n,
                     double radius, const Vec3 (&v)[3], CapsuleContact& contact) {
  const Vec3 hit = p0 + (p1 - p0) * (h0 / (h0 - h1));
  if (!((closestOnTriangle(hit, v[0], v[1], v[2]) - hit).squaredNorm() < 1e-18)) return false;
  const double pushAlong = -std::min(h0, h1), pushAgainst = std::max(h0, h1);
  contact.normal = pushAlong <= pushAgainst ? n : Vec3(-n);
  contact.point = hit;
  contact.depth = -(std::min(pushAlong, pushAgainst) + radius);
  return true;
}

// The closest pair joining an end of the axis to the triangle or the axis to an edge.
// Where the pair touches the axis itself no direction joins the points: faceNormal, the
// face's normal on the axis's side, stands in.
bool closestPairContact(const Vec3& p0, const Vec3& p1, const Vec3& faceNormal, double radius,
                        double reach, const Vec3 (&v)[3], CapsuleContact& contact) {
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
  contact.normal = distance > 1e-9 ? Vec3((onAxis - onTriangle) / distance) : faceNormal;
  contact.point = onTriangle;
  contact.depth = distance - radius;
  return true;
}

}  // namespace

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

bool capsuleTriangleContact(const Vec3& p0, const Vec3& p1, double radius, double reach,
                            const Vec3 (&v)[3], CapsuleContact& contact) {
  const Vec3 faceNormal = (v[1] - v[0]).cross(v[2] - v[0]);
  const double twiceArea = faceNormal.norm();
  if (!(twiceArea > 1e-12)) return false;
  const Vec3 n = faceNormal / twiceArea;
  const double h0 = n.dot(p0 - v[0]), h1 = n.dot(p1 - v[0]);
  if ((h0 > reach && h1 > reach) || (h0 < -reach && h1 < -reach)) return false;

  // The axis crosses the face's plane only after a step that outran the contacts.
  if ((h0 > 0) != (h1 > 0) && h0 != h1 && piercingContact(p0, p1, h0, h1, n, radius, v, contact))
    return true;

  // Not piercing, and both ends over the face (a capsule standing on a floor, or along a
  // wall): the nearer end and its foot on the face are the closest pair.
  if (overTriangle(n, v, p0) && overTriangle(n, v, p1)) {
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

  return closestPairContact(p0, p1, h0 + h1 >= 0 ? n : Vec3(-n), radius, reach, v, contact);
}

}  // namespace cinetrack
