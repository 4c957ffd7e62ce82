/* SPDX-License-Identifier: MIT */
/*
 * cinetrack_unreal.h: converting between Unreal Engine's coordinates and cinetrack's.
 * Header-only, C99 (static inline functions), usable from C++; no Unreal header needed.
 *
 * The two frames
 *   Unreal     left-handed, +Z up, +X forward, +Y right, centimetres.
 *   cinetrack  right-handed, +Y up, metres; a camera looks along its local -Z with +Y up
 *              and +X to its right (the OpenGL camera).
 *
 * The mapping (a point, in cinetrack metres, from an Unreal point u in centimetres)
 *
 *     X = u.y / 100        Unreal right    -> cinetrack +X
 *     Y = u.z / 100        Unreal up       -> cinetrack +Y
 *     Z = -u.x / 100       Unreal forward  -> cinetrack -Z (where an OpenGL camera looks)
 *
 * i.e. c = A u / 100 with
 *
 *         | 0  1  0 |                                 | 0  0 -1 |
 *     A = | 0  0  1 |,   det A = -1,   A^-1 = A^T =   | 1  0  0 |
 *         |-1  0  0 |                                 | 0  1  0 |
 *
 * Why this A and no other: up must go to up (e_z -> e_Y) and forward to the camera's view
 * direction (e_x -> -e_Z); that leaves Unreal's right e_y -> +-e_X, and det A = -a for
 * e_y -> a e_X, so the mirror (det -1, which a left-handed -> right-handed change must
 * be) forces e_y -> +e_X. A plain axis cycle such as (x, y, z) -> (y, z, x) has det +1:
 * it is a rotation, not a change of handedness, and would turn every mesh inside out
 * (see docs/DESIGN.md#coordinates: both engine conversions are mirrors). A bonus of this choice: an
 * Unreal camera frame (forward X, right Y, up Z) maps exactly onto cinetrack's camera
 * frame (forward -Z, right X, up Y), so a camera's orientation converts like any other.
 *
 * What each kind of quantity does
 *   points, displacements, velocities   c = A u / 100 (and back u = 100 A^T c)
 *   directions (unit vectors)           c = A u
 *   4x4 transforms                      T_c = C T_u C^-1 with C = [A/100 0; 0 1]:
 *                                       the linear part becomes A L A^T (scale stays a
 *                                       ratio), the translation A t / 100.
 *   quaternions (x, y, z, w)            A is a mirror, so write A = -P with P = -A a
 *                                       proper rotation; A R A^T = P R P^T, a rotation
 *                                       conjugated by P: the vector part turns by P, w stays.
 *                                       (x, y, z, w)_UE -> (-y, -z, x, w)_ct and
 *                                       (x, y, z, w)_ct -> (z, -x, -y, w)_UE.
 *   yaw rates                           Unreal's positive yaw turns right (X toward Y),
 *                                       cinetrack's turns left: ct = -radians(ue).
 *   triangles                           a mirror flips every triangle's winding, so reverse
 *                                       each triangle's index order (swap its 2nd and 3rd
 *                                       index) in both directions; otherwise every outside
 *                                       hit reads as a back face (a collision).
 *
 * Matrix layout: cinetrack's transform16 is column-major for column vectors (p' = T p,
 * translation in elements 12, 13, 14). Unreal's FMatrix M[4][4] is stored row-major for
 * row vectors (p' = p M, translation in M[3][0..2]). The two transposes cancel: the 16
 * values of FMatrix in memory order (M[0][0], M[0][1], ..., M[3][3]) ARE the column-major
 * column-vector matrix. So the *_transform_* helpers take and give 16 doubles in that
 * memory order: copy &Matrix.M[0][0] of a UE5 FMatrix (doubles) straight in, or an
 * FTransform's ToMatrixWithScale(). Translation in centimetres on the Unreal side.
 *
 * Unreal's FQuat holds (X, Y, Z, W) and rotates vectors by the usual algebra on the
 * coordinate triples, so the quaternion helpers take (x, y, z, w) in that order.
 *
 * All functions are pure; out may alias in (each reads all of its input first).
 */
#ifndef CINETRACK_CINETRACK_UNREAL_H
#define CINETRACK_CINETRACK_UNREAL_H

#include <stdint.h>
#include <string.h>

#include "cinetrack/cinetrack.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CT_UNREAL_CM_PER_M 100.0

/* static inline in C99 and C++; MSVC's C compiler spells it __inline. */
#if defined(_MSC_VER) && !defined(__cplusplus)
#  define CT_UNREAL_INLINE static __inline
#else
#  define CT_UNREAL_INLINE static inline
#endif

/* ---- Points, vectors, directions --------------------------------------------------- */

/* An Unreal point or displacement (cm, or cm/s for a velocity) to cinetrack (m, m/s). */
CT_UNREAL_INLINE void ct_unreal_point_to_cinetrack(const double ue[3], double out[3]) {
  const double x = ue[0], y = ue[1], z = ue[2];
  out[0] = y / CT_UNREAL_CM_PER_M;
  out[1] = z / CT_UNREAL_CM_PER_M;
  out[2] = -x / CT_UNREAL_CM_PER_M;
}

/* A cinetrack point or displacement (m, m/s) to Unreal (cm, cm/s). */
CT_UNREAL_INLINE void ct_cinetrack_point_to_unreal(const double ct[3], double out[3]) {
  const double x = ct[0], y = ct[1], z = ct[2];
  out[0] = -z * CT_UNREAL_CM_PER_M;
  out[1] = x * CT_UNREAL_CM_PER_M;
  out[2] = y * CT_UNREAL_CM_PER_M;
}

/* Velocities and displacements convert as points do (the mapping is linear). */
CT_UNREAL_INLINE void ct_unreal_vector_to_cinetrack(const double ue[3], double out[3]) {
  ct_unreal_point_to_cinetrack(ue, out);
}
CT_UNREAL_INLINE void ct_cinetrack_vector_to_unreal(const double ct[3], double out[3]) {
  ct_cinetrack_point_to_unreal(ct, out);
}

/* Unit directions (normals, forward vectors): the axes only, no unit change. */
CT_UNREAL_INLINE void ct_unreal_direction_to_cinetrack(const double ue[3], double out[3]) {
  const double x = ue[0], y = ue[1], z = ue[2];
  out[0] = y;
  out[1] = z;
  out[2] = -x;
}
CT_UNREAL_INLINE void ct_cinetrack_direction_to_unreal(const double ct[3], double out[3]) {
  const double x = ct[0], y = ct[1], z = ct[2];
  out[0] = -z;
  out[1] = x;
  out[2] = y;
}

/* Mesh vertices: count xyz float triples, Unreal cm -> cinetrack m, ready for
 * ct_scene_add_mesh (reverse the triangles too: ct_unreal_reverse_triangles). */
CT_UNREAL_INLINE void ct_unreal_points_to_cinetrack_f(const float* ue_xyz, uint32_t count, float* out_xyz) {
  uint32_t i;
  for (i = 0; i < count; ++i) {
    const float x = ue_xyz[3 * i + 0], y = ue_xyz[3 * i + 1], z = ue_xyz[3 * i + 2];
    out_xyz[3 * i + 0] = (float)(y / CT_UNREAL_CM_PER_M);
    out_xyz[3 * i + 1] = (float)(z / CT_UNREAL_CM_PER_M);
    out_xyz[3 * i + 2] = (float)(-x / CT_UNREAL_CM_PER_M);
  }
}
CT_UNREAL_INLINE void ct_cinetrack_points_to_unreal_f(const float* ct_xyz, uint32_t count, float* out_xyz) {
  uint32_t i;
  for (i = 0; i < count; ++i) {
    const float x = ct_xyz[3 * i + 0], y = ct_xyz[3 * i + 1], z = ct_xyz[3 * i + 2];
    out_xyz[3 * i + 0] = (float)(-z * CT_UNREAL_CM_PER_M);
    out_xyz[3 * i + 1] = (float)(x * CT_UNREAL_CM_PER_M);
    out_xyz[3 * i + 2] = (float)(y * CT_UNREAL_CM_PER_M);
  }
}

/* ---- Triangles --------------------------------------------------------------------- */

/* Reverses each triangle's index order in place (swaps its 2nd and 3rd index). The same
 * call serves both directions: do it to every index buffer that crosses the mirror. */
CT_UNREAL_INLINE void ct_unreal_reverse_triangles(uint32_t* indices, uint32_t triangle_count) {
  uint32_t i;
  for (i = 0; i < triangle_count; ++i) {
    const uint32_t b = indices[3 * i + 1];
    indices[3 * i + 1] = indices[3 * i + 2];
    indices[3 * i + 2] = b;
  }
}

/* As ct_unreal_reverse_triangles, into another buffer (out may equal in). */
CT_UNREAL_INLINE void ct_unreal_copy_triangles_reversed(const uint32_t* in, uint32_t triangle_count,
                                                     uint32_t* out) {
  uint32_t i;
  for (i = 0; i < triangle_count; ++i) {
    const uint32_t a = in[3 * i + 0], b = in[3 * i + 1], c = in[3 * i + 2];
    out[3 * i + 0] = a;
    out[3 * i + 1] = c;
    out[3 * i + 2] = b;
  }
}

/* ---- Transforms -------------------------------------------------------------------- */

/* out = a * b, 4x4 column-major (out may alias a or b). */
CT_UNREAL_INLINE void ct_unreal_detail_mul4(const double a[16], const double b[16], double out[16]) {
  double r[16];
  int row, col, k;
  for (col = 0; col < 4; ++col)
    for (row = 0; row < 4; ++row) {
      double s = 0.0;
      for (k = 0; k < 4; ++k) s += a[k * 4 + row] * b[col * 4 + k];
      r[col * 4 + row] = s;
    }
  memcpy(out, r, sizeof r);
}

/* C = [A/100 0; 0 1] and its inverse [100 A^T 0; 0 1], column-major. */
CT_UNREAL_INLINE void ct_unreal_detail_to_ct(double c[16]) {
  memset(c, 0, 16 * sizeof(double));
  /* column j = image of Unreal axis j: x -> -Z, y -> +X, z -> +Y */
  c[0 * 4 + 2] = -1.0 / CT_UNREAL_CM_PER_M;
  c[1 * 4 + 0] = 1.0 / CT_UNREAL_CM_PER_M;
  c[2 * 4 + 1] = 1.0 / CT_UNREAL_CM_PER_M;
  c[15] = 1.0;
}
CT_UNREAL_INLINE void ct_unreal_detail_to_ue(double c[16]) {
  memset(c, 0, 16 * sizeof(double));
  /* column j = image of cinetrack axis j: X -> +y, Y -> +z, Z -> -x */
  c[0 * 4 + 1] = CT_UNREAL_CM_PER_M;
  c[1 * 4 + 2] = CT_UNREAL_CM_PER_M;
  c[2 * 4 + 0] = -CT_UNREAL_CM_PER_M;
  c[15] = 1.0;
}

/* An Unreal transform (16 doubles in FMatrix memory order, cm; see the top of this file)
 * to cinetrack's transform16 (column-major, m), for ct_scene_add_instance and
 * ct_scene_set_transform. The mesh it places must have been converted with
 * ct_unreal_points_to_cinetrack_f. A mirror transform stays a mirror: fine for the library. */
CT_UNREAL_INLINE void ct_unreal_transform_to_cinetrack(const double ue16[16], double out16[16]) {
  double to_ct[16], to_ue[16];
  ct_unreal_detail_to_ct(to_ct);
  ct_unreal_detail_to_ue(to_ue);
  ct_unreal_detail_mul4(to_ct, ue16, out16);  /* C T */
  ct_unreal_detail_mul4(out16, to_ue, out16); /* C T C^-1 */
}

/* A cinetrack transform16 (m) to Unreal's FMatrix memory order (cm). */
CT_UNREAL_INLINE void ct_cinetrack_transform_to_unreal(const double ct16[16], double out16[16]) {
  double to_ct[16], to_ue[16];
  ct_unreal_detail_to_ct(to_ct);
  ct_unreal_detail_to_ue(to_ue);
  ct_unreal_detail_mul4(to_ue, ct16, out16);
  ct_unreal_detail_mul4(out16, to_ct, out16);
}

/* ---- Rotations --------------------------------------------------------------------- */

/* An Unreal FQuat (x, y, z, w) to a cinetrack quaternion (x, y, z, w): (-y, -z, x, w). */
CT_UNREAL_INLINE void ct_unreal_quat_to_cinetrack(const double ue[4], double out[4]) {
  const double x = ue[0], y = ue[1], z = ue[2], w = ue[3];
  out[0] = -y;
  out[1] = -z;
  out[2] = x;
  out[3] = w;
}

/* A cinetrack quaternion (x, y, z, w) to an Unreal FQuat (x, y, z, w): (z, -x, -y, w). */
CT_UNREAL_INLINE void ct_cinetrack_quat_to_unreal(const double ct[4], double out[4]) {
  const double x = ct[0], y = ct[1], z = ct[2], w = ct[3];
  out[0] = z;
  out[1] = -x;
  out[2] = -y;
  out[3] = w;
}

/* The rotation to give an Unreal camera (which looks along its +X with +Z up) so that it
 * looks where a cinetrack camera pose looks (along its -Z with +Y up). Because the mapping
 * sends Unreal's camera axes onto cinetrack's, this is the plain quaternion conversion. */
CT_UNREAL_INLINE void ct_cinetrack_camera_rotation_to_unreal(const double ct[4], double out[4]) {
  ct_cinetrack_quat_to_unreal(ct, out);
}

/* A yaw rate in Unreal's degrees per second (positive turns right) to ct_target_state's
 * yaw_rate (rad/s, positive turns left). */
CT_UNREAL_INLINE double ct_unreal_yaw_rate_to_cinetrack(double ue_degrees_per_second) {
  return -ue_degrees_per_second * (3.14159265358979323846 / 180.0);
}

/* ---- Whole structs ----------------------------------------------------------------- */

/* Fills a ct_target_state from Unreal values (cm, cm/s, degrees/s; any pointer may be NULL
 * for zero). Sets struct_size. */
CT_UNREAL_INLINE void ct_unreal_target_state(const double position_cm[3], const double velocity_cm_s[3],
                                          const double desired_velocity_cm_s[3], double yaw_rate_deg_s,
                                          int32_t behavior, ct_target_state* out) {
  memset(out, 0, sizeof *out);
  out->struct_size = (uint32_t)sizeof *out;
  out->behavior = behavior;
  if (position_cm) ct_unreal_point_to_cinetrack(position_cm, out->position);
  if (velocity_cm_s) ct_unreal_vector_to_cinetrack(velocity_cm_s, out->velocity);
  if (desired_velocity_cm_s) ct_unreal_vector_to_cinetrack(desired_velocity_cm_s, out->desired_velocity);
  out->yaw_rate = ct_unreal_yaw_rate_to_cinetrack(yaw_rate_deg_s);
}

/* A camera pose in Unreal terms: location and look-at point (cm) and the FQuat (x, y, z, w)
 * for the camera component. Any out pointer may be NULL. */
CT_UNREAL_INLINE void ct_unreal_camera_pose(const ct_camera_pose* pose, double location_cm[3],
                                         double rotation_xyzw[4], double look_at_cm[3]) {
  if (location_cm) ct_cinetrack_point_to_unreal(pose->position, location_cm);
  if (rotation_xyzw) ct_cinetrack_camera_rotation_to_unreal(pose->orientation, rotation_xyzw);
  if (look_at_cm) ct_cinetrack_point_to_unreal(pose->look_at, look_at_cm);
}

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CINETRACK_CINETRACK_UNREAL_H */
