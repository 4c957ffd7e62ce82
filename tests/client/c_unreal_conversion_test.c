/* SPDX-License-Identifier: MIT */
/* Checks cinetrack_unreal.h: the mapping is one mirror that keeps up up and sends Unreal's
 * forward to the OpenGL camera's -Z, every conversion round-trips, transforms, quaternions
 * and points agree with each other, and a closed Unreal mesh converted with reversed
 * triangles still reads as outside from outside through the real library. Plain C99. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"
#include "cinetrack/cinetrack_unreal.h"

static int near3(const double a[3], const double b[3], double tol) {
  return fabs(a[0] - b[0]) <= tol && fabs(a[1] - b[1]) <= tol && fabs(a[2] - b[2]) <= tol;
}

static int nearN(const double* a, const double* b, int n, double tol) {
  int i;
  for (i = 0; i < n; ++i)
    if (!(fabs(a[i] - b[i]) <= tol)) return 0;
  return 1;
}

/* Column-major 3x3 rotation of a unit quaternion (x, y, z, w), p' = R p. */
static void quatToMatrix(const double q[4], double r[9]) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  r[0] = 1 - 2 * (y * y + z * z);
  r[1] = 2 * (x * y + z * w);
  r[2] = 2 * (x * z - y * w);
  r[3] = 2 * (x * y - z * w);
  r[4] = 1 - 2 * (x * x + z * z);
  r[5] = 2 * (y * z + x * w);
  r[6] = 2 * (x * z + y * w);
  r[7] = 2 * (y * z - x * w);
  r[8] = 1 - 2 * (x * x + y * y);
}

static void rotate(const double q[4], const double v[3], double out[3]) {
  double r[9];
  quatToMatrix(q, r);
  out[0] = r[0] * v[0] + r[3] * v[1] + r[6] * v[2];
  out[1] = r[1] * v[0] + r[4] * v[1] + r[7] * v[2];
  out[2] = r[2] * v[0] + r[5] * v[1] + r[8] * v[2];
}

static void axisAngle(double ax, double ay, double az, double angle, double q[4]) {
  const double n = sqrt(ax * ax + ay * ay + az * az), s = sin(0.5 * angle);
  q[0] = ax / n * s;
  q[1] = ay / n * s;
  q[2] = az / n * s;
  q[3] = cos(0.5 * angle);
}

/* Column-major affine transform: rotation q, uniform-free scale (sx, sy, sz), translation t. */
static void makeTransform(const double q[4], const double scale[3], const double t[3], double m[16]) {
  double r[9];
  int c, k;
  quatToMatrix(q, r);
  memset(m, 0, 16 * sizeof(double));
  for (c = 0; c < 3; ++c)
    for (k = 0; k < 3; ++k) m[c * 4 + k] = r[c * 3 + k] * scale[c];
  m[12] = t[0];
  m[13] = t[1];
  m[14] = t[2];
  m[15] = 1;
}

static void applyTransform(const double m[16], const double p[3], double out[3]) {
  int k;
  for (k = 0; k < 3; ++k) out[k] = m[k] * p[0] + m[4 + k] * p[1] + m[8 + k] * p[2] + m[12 + k];
}

static void checkAxes(void) {
  const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
  const double minusZ[3] = {0, 0, -1}, plusX[3] = {1, 0, 0}, plusY[3] = {0, 1, 0};
  double a[3], b[3], c[3], det;
  ct_unreal_direction_to_cinetrack(ex, a); /* forward */
  ct_unreal_direction_to_cinetrack(ey, b); /* right */
  ct_unreal_direction_to_cinetrack(ez, c); /* up */
  EXPECT(near3(a, minusZ, 0));
  EXPECT(near3(b, plusX, 0));
  EXPECT(near3(c, plusY, 0));
  /* det of the matrix with columns a, b, c: exactly one mirror. */
  det = a[0] * (b[1] * c[2] - b[2] * c[1]) - b[0] * (a[1] * c[2] - a[2] * c[1]) +
        c[0] * (a[1] * b[2] - a[2] * b[1]);
  EXPECT(det == -1.0);
  {
    const double ue[3] = {100, 200, 300}, want[3] = {2, 3, -1};
    ct_unreal_point_to_cinetrack(ue, a);
    EXPECT(near3(a, want, 1e-12)); /* 1 m forward, 2 m right, 3 m up */
  }
}

static void checkRoundTrips(void) {
  const double p[3] = {123.5, -987.25, 42.0};
  double a[3], b[3], q[4], qc[4], qb[4];
  float f[6] = {1.5f, -2.0f, 300.0f, -40.0f, 0.25f, 7.0f}, g[6], h[6];
  uint32_t tri[6] = {0, 1, 2, 3, 4, 5}, tri2[6];
  const uint32_t reversed[6] = {0, 2, 1, 3, 5, 4};
  int i;

  ct_unreal_point_to_cinetrack(p, a);
  ct_cinetrack_point_to_unreal(a, b);
  EXPECT(near3(p, b, 1e-9));
  ct_cinetrack_point_to_unreal(p, a);
  ct_unreal_point_to_cinetrack(a, b);
  EXPECT(near3(p, b, 1e-9));
  ct_unreal_vector_to_cinetrack(p, a);
  ct_cinetrack_vector_to_unreal(a, b);
  EXPECT(near3(p, b, 1e-9));
  ct_unreal_direction_to_cinetrack(p, a);
  ct_cinetrack_direction_to_unreal(a, b);
  EXPECT(near3(p, b, 0));
  /* in place */
  memcpy(a, p, sizeof a);
  ct_unreal_point_to_cinetrack(a, a);
  ct_cinetrack_point_to_unreal(a, a);
  EXPECT(near3(p, a, 1e-9));

  ct_unreal_points_to_cinetrack_f(f, 2, g);
  ct_cinetrack_points_to_unreal_f(g, 2, h);
  for (i = 0; i < 6; ++i) EXPECT(fabsf(f[i] - h[i]) <= 1e-4f * (1.0f + fabsf(f[i])));
  EXPECT(g[0] == (float)(-2.0 / 100) && g[1] == (float)(300.0 / 100) && g[2] == (float)(-1.5 / 100));

  axisAngle(0.3, -0.5, 0.8, 1.1, q);
  ct_unreal_quat_to_cinetrack(q, qc);
  ct_cinetrack_quat_to_unreal(qc, qb);
  EXPECT(nearN(q, qb, 4, 0));
  ct_cinetrack_quat_to_unreal(q, qc);
  ct_unreal_quat_to_cinetrack(qc, qb);
  EXPECT(nearN(q, qb, 4, 0));

  {
    double m[16], mc[16], mb[16];
    const double scale[3] = {2.0, 0.5, 3.0}, t[3] = {1000.0, -250.0, 75.0};
    makeTransform(q, scale, t, m);
    ct_unreal_transform_to_cinetrack(m, mc);
    ct_cinetrack_transform_to_unreal(mc, mb);
    EXPECT(nearN(m, mb, 16, 1e-9));
    ct_cinetrack_transform_to_unreal(m, mc);
    ct_unreal_transform_to_cinetrack(mc, mb);
    EXPECT(nearN(m, mb, 16, 1e-9));
    /* in place */
    memcpy(mb, m, sizeof m);
    ct_unreal_transform_to_cinetrack(mb, mb);
    ct_unreal_transform_to_cinetrack(m, mc);
    EXPECT(nearN(mb, mc, 16, 0));
  }

  memcpy(tri2, tri, sizeof tri);
  ct_unreal_reverse_triangles(tri2, 2);
  EXPECT(memcmp(tri2, reversed, sizeof tri2) == 0);
  ct_unreal_reverse_triangles(tri2, 2);
  EXPECT(memcmp(tri2, tri, sizeof tri2) == 0);
  ct_unreal_copy_triangles_reversed(tri, 2, tri2);
  EXPECT(memcmp(tri2, reversed, sizeof tri2) == 0);
}

/* A point moved by the Unreal transform, then converted, lands where the converted
 * transform moves the converted point; the converted quaternion rotates like the converted
 * transform's linear part. */
static void checkConsistency(void) {
  double q[4], qc[4], m[16], mc[16], mq[16], mqc[16];
  const double scale[3] = {1.5, 1.5, 1.5}, noScale[3] = {1, 1, 1}, t[3] = {-300.0, 820.0, 15.0};
  const double zero[3] = {0, 0, 0};
  const double p[3] = {40.0, -75.0, 210.0};
  double moved[3], movedCt[3], pc[3], viaCt[3];
  int i;

  axisAngle(-0.2, 0.9, 0.4, 2.3, q);
  makeTransform(q, scale, t, m);
  ct_unreal_transform_to_cinetrack(m, mc);
  applyTransform(m, p, moved);
  ct_unreal_point_to_cinetrack(moved, movedCt);
  ct_unreal_point_to_cinetrack(p, pc);
  applyTransform(mc, pc, viaCt);
  EXPECT(near3(movedCt, viaCt, 1e-9));
  EXPECT(mc[3] == 0 && mc[7] == 0 && mc[11] == 0 && mc[15] == 1);

  ct_unreal_quat_to_cinetrack(q, qc);
  makeTransform(q, noScale, zero, mq);
  ct_unreal_transform_to_cinetrack(mq, mqc);
  {
    double r[9];
    quatToMatrix(qc, r);
    for (i = 0; i < 3; ++i) EXPECT(nearN(r + 3 * i, mqc + 4 * i, 3, 1e-12));
  }

  /* Unreal's positive yaw (about +Z) turns forward toward right; in cinetrack that is a
   * negative rotation about +Y, which is what the yaw-rate conversion says. */
  {
    double yaw[4], yawCt[4], expect[4];
    const double angle = 0.4;
    axisAngle(0, 0, 1, angle, yaw);
    ct_unreal_quat_to_cinetrack(yaw, yawCt);
    axisAngle(0, 1, 0, ct_unreal_yaw_rate_to_cinetrack(angle * 180.0 / 3.14159265358979323846), expect);
    EXPECT(nearN(yawCt, expect, 4, 1e-12));
  }
}

/* An Unreal camera looks along its +X with +Z up; a cinetrack one along -Z with +Y up. */
static void checkCamera(void) {
  const double look[3] = {0, 0, -1}, up[3] = {0, 1, 0};
  const double ueForward[3] = {1, 0, 0}, ueUp[3] = {0, 0, 1};
  const double position[3] = {1.0, 1.6, 4.0}, target[3] = {-2.0, 1.0, -3.0};
  double dir[3], len, qc[4], qu[4], f[3], u[3], want[3], fu[3], locUe[3], atUe[3];
  int k;
  ct_camera_pose pose;

  /* A cinetrack camera at position looking at target: yaw about +Y then pitch about +X. */
  for (k = 0; k < 3; ++k) dir[k] = target[k] - position[k];
  len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  for (k = 0; k < 3; ++k) dir[k] /= len;
  {
    const double yaw = atan2(-dir[0], -dir[2]), pitch = asin(dir[1]);
    double qy[4], qp[4];
    axisAngle(0, 1, 0, yaw, qy);
    axisAngle(1, 0, 0, pitch, qp);
    /* qc = qy * qp */
    qc[0] = qy[3] * qp[0] + qy[0] * qp[3] + qy[1] * qp[2] - qy[2] * qp[1];
    qc[1] = qy[3] * qp[1] - qy[0] * qp[2] + qy[1] * qp[3] + qy[2] * qp[0];
    qc[2] = qy[3] * qp[2] + qy[0] * qp[1] - qy[1] * qp[0] + qy[2] * qp[3];
    qc[3] = qy[3] * qp[3] - qy[0] * qp[0] - qy[1] * qp[1] - qy[2] * qp[2];
  }
  rotate(qc, look, f);
  EXPECT(near3(f, dir, 1e-12)); /* the test's own camera is right */

  memset(&pose, 0, sizeof pose);
  pose.struct_size = sizeof pose;
  memcpy(pose.position, position, sizeof position);
  memcpy(pose.orientation, qc, sizeof qc);
  memcpy(pose.look_at, target, sizeof target);
  ct_unreal_camera_pose(&pose, locUe, qu, atUe);

  /* The Unreal camera's forward points from its location to the look-at point. */
  rotate(qu, ueForward, fu);
  for (k = 0; k < 3; ++k) want[k] = atUe[k] - locUe[k];
  len = sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
  for (k = 0; k < 3; ++k) want[k] /= len;
  EXPECT(near3(fu, want, 1e-12));
  /* and its up is cinetrack's camera up, converted */
  rotate(qc, up, u);
  ct_cinetrack_direction_to_unreal(u, want);
  rotate(qu, ueUp, fu);
  EXPECT(near3(fu, want, 1e-12));
}

/* kUnitCube of c_test_support.h: triangles whose normal by the usual cross product
 * (b - a) x (c - a) points outward. Unreal's own meshes are front-faced
 * clockwise in its left-handed frame, which is this same outward-by-formula order in
 * Unreal coordinates; a mirror turns that inward, hence the reversal. */

/* Six times the signed volume: > 0 when every normal by formula points outward. */
static double signedVolume(const float* v, const uint32_t* t, int triangles) {
  double s = 0;
  int i;
  for (i = 0; i < triangles; ++i) {
    const float* a = v + 3 * t[3 * i];
    const float* b = v + 3 * t[3 * i + 1];
    const float* c = v + 3 * t[3 * i + 2];
    s += a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) - a[1] * ((double)b[0] * c[2] - (double)b[2] * c[0]) +
         a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0]);
  }
  return s;
}

static int classify(ct_scene scene, const double ueFrom[3], const double ueTo[3], uint8_t* cls) {
  double a[3], b[3];
  float o[3], t[3];
  int k;
  ct_unreal_point_to_cinetrack(ueFrom, a);
  ct_unreal_point_to_cinetrack(ueTo, b);
  for (k = 0; k < 3; ++k) {
    o[k] = (float)a[k];
    t[k] = (float)b[k];
  }
  return ct_scene_classify_rays(scene, o, t, 1, cls) == CT_OK;
}

static int checkBoxThroughLibrary(void) {
  ct_context_desc desc;
  ct_context context;
  ct_scene scene;
  float ueVertices[8 * 3], ctVertices[8 * 3];
  uint32_t indices[12 * 3];
  uint32_t placedMesh, unitMesh, wrongMesh, instance;
  double ueTransform[16], ctTransform[16], q[4];
  const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  int i;
  uint8_t cls = 255;

  /* A 200 cm cube whose centre stands at 500 cm forward, 100 cm up, in Unreal coordinates. */
  for (i = 0; i < 8; ++i) {
    ueVertices[3 * i + 0] = 500.0f + 200.0f * kUnitCube[3 * i + 0];
    ueVertices[3 * i + 1] = 0.0f + 200.0f * kUnitCube[3 * i + 1];
    ueVertices[3 * i + 2] = 100.0f + 200.0f * kUnitCube[3 * i + 2];
  }
  EXPECT(signedVolume(ueVertices, kUnitCubeTriangles, 12) > 0);
  ct_unreal_points_to_cinetrack_f(ueVertices, 8, ctVertices);
  EXPECT(signedVolume(ctVertices, kUnitCubeTriangles, 12) < 0); /* the mirror turned it inside out */
  ct_unreal_copy_triangles_reversed(kUnitCubeTriangles, 12, indices);
  EXPECT(signedVolume(ctVertices, indices, 12) > 0); /* and the reversal turned it back */

  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  CHECK(ct_context_create(&desc, &context));
  CHECK(ct_scene_create(context, &scene));
  CHECK(ct_scene_add_mesh(scene, ctVertices, 8, indices, 12, &placedMesh));
  CHECK(ct_scene_add_instance(scene, placedMesh, identity, 0, &instance));
  CHECK(ct_scene_commit(scene));
  {
    const double outside[3] = {0, 0, 100}, beyond[3] = {1000, 0, 100}, inside[3] = {500, 0, 100};
    const double above[3] = {0, 0, 400}, aboveBeyond[3] = {1000, 0, 400};
    EXPECT(classify(scene, outside, beyond, &cls) && cls == CT_RAY_OCCLUDED);
    EXPECT(classify(scene, inside, beyond, &cls) && cls == CT_RAY_COLLIDED);
    EXPECT(classify(scene, above, aboveBeyond, &cls) && cls == CT_RAY_VISIBLE);
  }
  CHECK(ct_scene_remove_instance(scene, instance));

  /* The same cube as an Unreal unit mesh (100 cm) placed by an Unreal transform: scale 2,
   * yaw 30 degrees, at (500, 0, 100) cm. */
  for (i = 0; i < 8 * 3; ++i) ueVertices[i] = 100.0f * kUnitCube[i];
  ct_unreal_points_to_cinetrack_f(ueVertices, 8, ctVertices);
  ct_unreal_copy_triangles_reversed(kUnitCubeTriangles, 12, indices);
  CHECK(ct_scene_add_mesh(scene, ctVertices, 8, indices, 12, &unitMesh));
  {
    const double scale[3] = {2, 2, 2}, t[3] = {500, 0, 100};
    axisAngle(0, 0, 1, 30.0 * 3.14159265358979323846 / 180.0, q);
    makeTransform(q, scale, t, ueTransform);
  }
  ct_unreal_transform_to_cinetrack(ueTransform, ctTransform);
  CHECK(ct_scene_add_instance(scene, unitMesh, ctTransform, CT_INSTANCE_DYNAMIC, &instance));
  CHECK(ct_scene_commit(scene));
  {
    const double outside[3] = {0, 0, 100}, beyond[3] = {1000, 0, 100}, inside[3] = {520, 10, 120};
    const double farLeft[3] = {0, -400, 100}, farLeftBeyond[3] = {1000, -400, 100};
    EXPECT(classify(scene, outside, beyond, &cls) && cls == CT_RAY_OCCLUDED);
    EXPECT(classify(scene, inside, beyond, &cls) && cls == CT_RAY_COLLIDED);
    EXPECT(classify(scene, farLeft, farLeftBeyond, &cls) && cls == CT_RAY_VISIBLE);
  }
  CHECK(ct_scene_remove_instance(scene, instance));

  /* Negative control: the converted mesh without the reversal reads inside out. */
  for (i = 0; i < 8; ++i) {
    ueVertices[3 * i + 0] = 500.0f + 200.0f * kUnitCube[3 * i + 0];
    ueVertices[3 * i + 1] = 200.0f * kUnitCube[3 * i + 1];
    ueVertices[3 * i + 2] = 100.0f + 200.0f * kUnitCube[3 * i + 2];
  }
  ct_unreal_points_to_cinetrack_f(ueVertices, 8, ctVertices);
  CHECK(ct_scene_add_mesh(scene, ctVertices, 8, kUnitCubeTriangles, 12, &wrongMesh));
  CHECK(ct_scene_add_instance(scene, wrongMesh, identity, 0, &instance));
  CHECK(ct_scene_commit(scene));
  {
    const double outside[3] = {0, 0, 100}, beyond[3] = {1000, 0, 100};
    EXPECT(classify(scene, outside, beyond, &cls) && cls == CT_RAY_COLLIDED);
  }

  ct_scene_destroy(scene);
  ct_context_destroy(context);
  return 0;
}

static void checkTargetState(void) {
  const double position[3] = {100, 200, 50}, velocity[3] = {150, 0, 0};
  const double wantPosition[3] = {2.0, 0.5, -1.0}, wantVelocity[3] = {0, 0, -1.5};
  ct_target_state s;
  ct_unreal_target_state(position, velocity, NULL, 90.0, 3, &s);
  EXPECT(s.struct_size == sizeof s);
  EXPECT(s.behavior == 3);
  EXPECT(near3(s.position, wantPosition, 1e-12));
  EXPECT(near3(s.velocity, wantVelocity, 1e-12));
  EXPECT(s.desired_velocity[0] == 0 && s.desired_velocity[1] == 0 && s.desired_velocity[2] == 0);
  EXPECT(fabs(s.yaw_rate + 3.14159265358979323846 / 2) < 1e-12);
}

int main(void) {
  checkAxes();
  checkRoundTrips();
  checkConsistency();
  checkCamera();
  checkTargetState();
  if (checkBoxThroughLibrary() != 0) return 1;
  if (ct_test_failures()) {
    fprintf(stderr, "%d check(s) failed\n", ct_test_failures());
    return 1;
  }
  printf("unreal conversions: all checks passed\n");
  return 0;
}
