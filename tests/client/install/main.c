/* SPDX-License-Identifier: MIT */
/* The smallest useful host: creates a context and a scene with one box, classifies a ray
 * through it and one past it, and prints the library's version. Built twice by the
 * install test: through find_package(cinetrack) and through pkg-config. */
#include <stdio.h>

#include <cinetrack/cinetrack.h>

#define CHECK(call)                                                                      \
  do {                                                                                   \
    ct_status s_ = (call);                                                               \
    if (s_ != CT_OK) {                                                                   \
      fprintf(stderr, "%s failed: %s (%s)\n", #call, ct_status_name(s_), ct_last_error_message()); \
      return 1;                                                                          \
    }                                                                                    \
  } while (0)

/* A unit cube, counter-clockwise seen from outside. */
static const float kBox[8 * 3] = {-0.5f, -0.5f, -0.5f, 0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f,
                                  -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f, 0.5f,
                                  0.5f,  0.5f,  0.5f,  -0.5f, 0.5f,  0.5f};
static const uint32_t kBoxTriangles[12 * 3] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                               3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
static const double kIdentity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

int main(void) {
  const uint32_t version = ct_version();
  ct_context_desc desc = {0};
  ct_context context = NULL;
  ct_scene scene = NULL;
  ct_backend_kind backend = CT_BACKEND_AUTO;
  uint32_t mesh = 0, instance = 0;
  /* Ray 0 runs through the box, ray 1 beside it. */
  const float origins[6] = {-3, 0, 0, -3, 2, 0};
  const float targets[6] = {3, 0, 0, 3, 2, 0};
  uint8_t classes[2] = {255, 255};
  int ok;

  printf("cinetrack %u.%u.%u (header %u.%u.%u)\n", (unsigned)(version >> 22),
         (unsigned)((version >> 12) & 0x3FF), (unsigned)(version & 0xFFF), CT_VERSION_MAJOR,
         CT_VERSION_MINOR, CT_VERSION_PATCH);
  if (version != CT_VERSION) {
    fprintf(stderr, "header and library versions differ\n");
    return 1;
  }

  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_AUTO;
  CHECK(ct_context_create(&desc, &context));
  CHECK(ct_context_backend(context, &backend));
  CHECK(ct_scene_create(context, &scene));
  CHECK(ct_scene_add_mesh(scene, kBox, 8, kBoxTriangles, 12, &mesh));
  CHECK(ct_scene_add_instance(scene, mesh, kIdentity, 0, &instance));
  CHECK(ct_scene_commit(scene));
  CHECK(ct_scene_classify_rays(scene, origins, targets, 2, classes));
  printf("backend %d, classes %u %u\n", (int)backend, classes[0], classes[1]);
  ok = classes[0] == CT_RAY_OCCLUDED && classes[1] == CT_RAY_VISIBLE;

  ct_scene_destroy(scene);
  ct_context_destroy(context);
  if (!ok) {
    fprintf(stderr, "expected classes 1 0\n");
    return 1;
  }
  return 0;
}
