/* SPDX-License-Identifier: MIT */
/* What the C hosts of the ABI share: a status check that ends the host, a check that
 * counts and goes on, the unit cube every one of them builds its scene from, and the
 * world they open. Plain C99, header only: each host is one translation unit. */
#ifndef CINETRACK_TESTS_C_TEST_SUPPORT_H
#define CINETRACK_TESTS_C_TEST_SUPPORT_H

#include <stdio.h>
#include <string.h>

#include "cinetrack/cinetrack.h"

/* For calls without which the host cannot go on: prints the status and the library's
 * message, then returns 1 from the calling function. */
#define CHECK(call)                                                             \
  do {                                                                          \
    ct_status s_ = (call);                                                      \
    if (s_ != CT_OK) {                                                          \
      fprintf(stderr, "%s:%d: %s failed: %s (%s)\n", __FILE__, __LINE__, #call, \
              ct_status_name(s_), ct_last_error_message());                     \
      return 1;                                                                 \
    }                                                                           \
  } while (0)

/* For checks after which the host goes on: prints the failed condition and counts it;
 * the host's main returns non-zero when ct_test_failures() is. */
static inline int* ct_test_failure_count(void) {
  static int count = 0;
  return &count;
}
static inline int ct_test_failures(void) {
  return *ct_test_failure_count();
}
#define EXPECT(cond)                                                           \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      ++*ct_test_failure_count();                                              \
    }                                                                          \
  } while (0)

/* A unit cube centred on the origin, counter-clockwise seen from outside. */
static const float kUnitCube[8 * 3] = {-0.5f, -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, 0.5f, 0.5f,
                                       -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f,
                                       -0.5f, 0.5f,  0.5f,  0.5f,  0.5f,  -0.5f, 0.5f, 0.5f};
static const uint32_t kUnitCubeTriangles[12 * 3] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7,
                                                    0, 1, 5, 0, 5, 4, 3, 7, 6, 3, 6, 2,
                                                    0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
static const double kIdentityTransform[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

/* Column-major scale-then-translate: the unit cube stretched over [x0,x1]x[y0,y1]x[z0,z1]. */
static inline void ct_test_box_transform(double t[16], double x0, double y0, double z0, double x1,
                                         double y1, double z1) {
  memset(t, 0, 16 * sizeof(double));
  t[0] = x1 - x0;
  t[5] = y1 - y0;
  t[10] = z1 - z0;
  t[12] = 0.5 * (x0 + x1);
  t[13] = 0.5 * (y0 + y1);
  t[14] = 0.5 * (z0 + z1);
  t[15] = 1;
}

/* A static instance of mesh stretched over [x0,x1]x[y0,y1]x[z0,z1] (the unit cube's box). */
static inline ct_status ct_test_add_box(ct_scene scene, uint32_t mesh, double x0, double y0,
                                        double z0, double x1, double y1, double z1) {
  double t[16];
  uint32_t id;
  ct_test_box_transform(t, x0, y0, z0, x1, y1, z1);
  return ct_scene_add_instance(scene, mesh, t, 0, &id);
}

/* What every scene host opens first: an Embree context of the default thread budget, an
 * empty scene on it, and the unit cube as the scene's mesh *cube. The first failing
 * call's status is returned, its message left for ct_last_error_message (CHECK prints it);
 * what it opened before is left to the process's end, as the hosts end on a failure. */
static inline ct_status ct_test_open_world(ct_context* context, ct_scene* scene, uint32_t* cube) {
  ct_context_desc desc;
  ct_status status;
  *context = NULL;
  *scene = NULL;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  status = ct_context_create(&desc, context);
  if (status != CT_OK) return status;
  status = ct_scene_create(*context, scene);
  if (status != CT_OK) return status;
  return ct_scene_add_mesh(*scene, kUnitCube, 8, kUnitCubeTriangles, 12, cube);
}

/* The frame loop's inputs and outputs as a host starts them: target (at the origin, at
 * rest) and pose zeroed with their struct_size set, and stats too when given. */
static inline void ct_test_start_frames(ct_target_state* target, ct_camera_pose* pose,
                                        ct_tracker_stats* stats) {
  memset(target, 0, sizeof *target);
  target->struct_size = sizeof *target;
  memset(pose, 0, sizeof *pose);
  pose->struct_size = sizeof *pose;
  if (stats) {
    memset(stats, 0, sizeof *stats);
    stats->struct_size = sizeof *stats;
  }
}

#endif
