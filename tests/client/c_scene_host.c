/* SPDX-License-Identifier: MIT */
/* A C99 host of the scene part of the ABI, compiled with -Wall -Wextra -pedantic
 * -Werror: proves the header is C, and drives the real shared library as an engine
 * would, bad input included. Exits non-zero on the first failed check. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"

/* A call that must fail with the given status and a message naming the argument. */
#define EXPECT_ERROR(call, status, word)                                        \
  do {                                                                          \
    ct_status s_ = (call);                                                      \
    EXPECT(s_ == (status));                                                     \
    EXPECT(strstr(ct_last_error_message(), (word)) != NULL);                    \
    if (s_ != (status) || !strstr(ct_last_error_message(), (word)))            \
      fprintf(stderr, "  got %s: '%s'\n", ct_status_name(s_), ct_last_error_message()); \
  } while (0)

/* The unit cube doubled: a box over [-1, 1] in every axis, filled in by main(). */
static float kBox[8 * 3];

/* Three rays towards the origin region: from outside through the box, from inside the
 * box, and one that stops before reaching it. */
static void classifyThree(ct_scene scene, uint8_t classes[3]) {
  const float origins[9] = {-5, 0, 0, 0.2f, 0.1f, 0, -5, 3, 0};
  const float targets[9] = {5, 0, 0, 5, 0.1f, 0, -3, 3, 0};
  EXPECT(ct_scene_classify_rays(scene, origins, targets, 3, classes) == CT_OK);
}

int main(void) {
  for (int i = 0; i < 8 * 3; ++i) kBox[i] = 2.0f * kUnitCube[i];
  EXPECT(ct_version() == CT_VERSION);
  EXPECT(strcmp(ct_status_name(CT_ERROR_NOT_FOUND), "CT_ERROR_NOT_FOUND") == 0);

  ct_context context = NULL;
  EXPECT_ERROR(ct_context_create(NULL, NULL), CT_ERROR_INVALID_ARGUMENT, "out_context");
  ct_context_desc desc;
  memset(&desc, 0, sizeof desc);
  EXPECT_ERROR(ct_context_create(&desc, &context), CT_ERROR_INVALID_ARGUMENT, "struct_size");
  EXPECT(context == NULL);
  desc.struct_size = sizeof desc;
  desc.backend = 77;
  EXPECT_ERROR(ct_context_create(&desc, &context), CT_ERROR_INVALID_ARGUMENT, "backend");
  desc.backend = CT_BACKEND_EMBREE;
  EXPECT(ct_context_create(&desc, &context) == CT_OK);
  ct_backend_kind kind = CT_BACKEND_AUTO;
  EXPECT(ct_context_backend(context, &kind) == CT_OK && kind == CT_BACKEND_EMBREE);

  ct_scene scene = NULL;
  EXPECT(ct_scene_create(context, &scene) == CT_OK);
  uint32_t mesh = 0, instance = 0;
  EXPECT_ERROR(ct_scene_add_mesh(NULL, kBox, 8, kUnitCubeTriangles, 12, &mesh), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_add_mesh(scene, NULL, 8, kUnitCubeTriangles, 12, &mesh), CT_ERROR_INVALID_ARGUMENT, "xyz");
  EXPECT_ERROR(ct_scene_add_mesh(scene, kBox, 0, kUnitCubeTriangles, 12, &mesh), CT_ERROR_INVALID_ARGUMENT, "vertex_count");
  EXPECT_ERROR(ct_scene_add_mesh(scene, kBox, 7, kUnitCubeTriangles, 12, &mesh), CT_ERROR_INVALID_ARGUMENT, "indices");
  EXPECT_ERROR(ct_scene_add_mesh(scene, kBox, 8, kUnitCubeTriangles, CT_MAX_MESH_TRIANGLES + 1u, &mesh),
               CT_ERROR_INVALID_ARGUMENT, "triangle_count");
  float bad[8 * 3];
  memcpy(bad, kBox, sizeof bad);
  bad[4] = (float)NAN;
  EXPECT_ERROR(ct_scene_add_mesh(scene, bad, 8, kUnitCubeTriangles, 12, &mesh), CT_ERROR_INVALID_ARGUMENT, "xyz");
  EXPECT(mesh == 0);
  EXPECT(ct_scene_add_mesh(scene, kBox, 8, kUnitCubeTriangles, 12, &mesh) == CT_OK && mesh != 0);

  EXPECT_ERROR(ct_scene_add_instance(scene, mesh + 100, kIdentityTransform, 0, &instance), CT_ERROR_NOT_FOUND, "mesh_id");
  EXPECT_ERROR(ct_scene_add_instance(scene, mesh, NULL, 0, &instance), CT_ERROR_INVALID_ARGUMENT, "transform16");
  EXPECT_ERROR(ct_scene_add_instance(scene, mesh, kIdentityTransform, 0x80, &instance), CT_ERROR_INVALID_ARGUMENT, "flags");
  double singular[16];
  memcpy(singular, kIdentityTransform, sizeof singular);
  singular[0] = 0;
  EXPECT_ERROR(ct_scene_add_instance(scene, mesh, singular, 0, &instance), CT_ERROR_INVALID_ARGUMENT, "transform");
  EXPECT(instance == 0);
  EXPECT(ct_scene_add_instance(scene, mesh, kIdentityTransform, CT_INSTANCE_DYNAMIC, &instance) == CT_OK);
  EXPECT(ct_scene_commit(scene) == CT_OK);

  uint8_t classes[3] = {9, 9, 9};
  classifyThree(scene, classes);
  EXPECT(classes[0] == CT_RAY_OCCLUDED);
  EXPECT(classes[1] == CT_RAY_COLLIDED);
  EXPECT(classes[2] == CT_RAY_VISIBLE);

  /* Refused edits leave the scene as it was. */
  double nanTransform[16];
  memcpy(nanTransform, kIdentityTransform, sizeof nanTransform);
  nanTransform[13] = (double)INFINITY;
  EXPECT_ERROR(ct_scene_set_transform(scene, instance, nanTransform), CT_ERROR_INVALID_ARGUMENT, "transform");
  EXPECT_ERROR(ct_scene_set_transform(scene, instance + 5, kIdentityTransform), CT_ERROR_NOT_FOUND, "instance_id");
  EXPECT_ERROR(ct_scene_remove_mesh(scene, mesh), CT_ERROR_INVALID_STATE, "mesh_id");
  EXPECT(ct_scene_commit(scene) == CT_OK);
  classifyThree(scene, classes);
  EXPECT(classes[0] == CT_RAY_OCCLUDED && classes[1] == CT_RAY_COLLIDED && classes[2] == CT_RAY_VISIBLE);

  const float origin[3] = {0, 0, 0};
  EXPECT_ERROR(ct_scene_classify_rays(scene, origin, origin, 0, classes), CT_ERROR_INVALID_ARGUMENT, "count");
  EXPECT_ERROR(ct_scene_classify_rays(scene, NULL, origin, 1, classes), CT_ERROR_INVALID_ARGUMENT, "origins");

  /* Moving the box away makes every ray visible after the commit, not before. */
  double moved[16];
  memcpy(moved, kIdentityTransform, sizeof moved);
  moved[13] = 50.0;
  EXPECT(ct_scene_set_transform(scene, instance, moved) == CT_OK);
  classifyThree(scene, classes);
  EXPECT(classes[0] == CT_RAY_OCCLUDED);
  EXPECT(ct_scene_commit(scene) == CT_OK);
  classifyThree(scene, classes);
  EXPECT(classes[0] == CT_RAY_VISIBLE && classes[1] == CT_RAY_VISIBLE);

  EXPECT(ct_scene_remove_instance(scene, instance) == CT_OK);
  EXPECT(ct_scene_remove_mesh(scene, mesh) == CT_OK);
  EXPECT_ERROR(ct_scene_remove_instance(scene, instance), CT_ERROR_NOT_FOUND, "instance_id");

  ct_scene_destroy(scene);
  ct_scene_destroy(NULL);
  ct_context_destroy(context);
  ct_context_destroy(NULL);

  if (ct_test_failures()) {
    fprintf(stderr, "%d check(s) failed\n", ct_test_failures());
    return 1;
  }
  printf("c_scene_host: all checks passed\n");
  return 0;
}
