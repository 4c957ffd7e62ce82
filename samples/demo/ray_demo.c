/* SPDX-License-Identifier: MIT */
/* A first look at cinetrack through its C ABI: builds a small walled courtyard, puts a
 * target in the middle and asks, for cameras on rings around it, which of their rays
 * reach the target, which are blocked, and which start inside a wall. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cinetrack/cinetrack.h"

#define CHECK(call)                                                                  \
  do {                                                                               \
    ct_status status_ = (call);                                                      \
    if (status_ != CT_OK) {                                                          \
      fprintf(stderr, "%s failed: %s (%s)\n", #call, ct_status_name(status_),        \
              ct_last_error_message());                                              \
      exit(1);                                                                       \
    }                                                                                \
  } while (0)

static const float kUnitBox[8 * 3] = {-0.5f, -0.5f, -0.5f, 0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f,
                                      -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f, -0.5f, 0.5f,
                                      0.5f,  0.5f,  0.5f,  -0.5f, 0.5f,  0.5f};
/* Counter-clockwise seen from outside. */
static const uint32_t kUnitBoxTriangles[12 * 3] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7,
                                                   0, 1, 5, 0, 5, 4, 3, 7, 6, 3, 6, 2,
                                                   0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};

static void boxTransform(double cx, double cy, double cz, double sx, double sy, double sz,
                         double out[16]) {
  memset(out, 0, 16 * sizeof(double));
  out[0] = sx;
  out[5] = sy;
  out[10] = sz;
  out[12] = cx;
  out[13] = cy;
  out[14] = cz;
  out[15] = 1.0;
}

int main(void) {
  printf("cinetrack %u.%u.%u ray classification demo\n", ct_version() >> 22,
         (ct_version() >> 12) & 0x3ff, ct_version() & 0xfff);

  ct_context_desc desc;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_AUTO;
  ct_context context;
  CHECK(ct_context_create(&desc, &context));
  ct_backend_kind kind;
  CHECK(ct_context_backend(context, &kind));
  printf("backend: %s\n", kind == CT_BACKEND_EMBREE ? "Embree (CPU)" : "Vulkan ray tracing");

  ct_scene scene;
  CHECK(ct_scene_create(context, &scene));
  uint32_t box;
  CHECK(ct_scene_add_mesh(scene, kUnitBox, 8, kUnitBoxTriangles, 12, &box));

  /* Four pillars around the target and a wall along +x, 2 m high. */
  double t[16];
  uint32_t instance;
  const double pillars[4][2] = {{3, 0}, {-3, 0}, {0, 3}, {0, -3}};
  for (int i = 0; i < 4; ++i) {
    boxTransform(pillars[i][0], 1.0, pillars[i][1], 1.0, 2.0, 1.0, t);
    CHECK(ct_scene_add_instance(scene, box, t, 0, &instance));
  }
  boxTransform(6.0, 1.0, 0.0, 0.5, 2.0, 12.0, t);
  CHECK(ct_scene_add_instance(scene, box, t, 0, &instance));
  CHECK(ct_scene_commit(scene));

  /* Cameras on rings of radius 2, 4 and 6 m at 1 m height, 20 rays each to points on a
   * 0.4 m sphere around the target at (0, 1.2, 0). */
  enum { kCameras = 72, kRaysPerCamera = 20 };
  const double radii[3] = {2.0, 4.0, 6.0};
  static float origins[3 * kCameras * kRaysPerCamera];
  static float targets[3 * kCameras * kRaysPerCamera];
  static uint8_t classes[kCameras * kRaysPerCamera];
  int r = 0;
  for (int c = 0; c < kCameras; ++c) {
    const double ring = radii[c % 3];
    const double angle = 2.0 * 3.14159265358979 * (c / 3) / (kCameras / 3);
    for (int s = 0; s < kRaysPerCamera; ++s, ++r) {
      const double y = 1.0 - (2.0 * s + 1.0) / kRaysPerCamera;
      const double rr = sqrt(1.0 - y * y);
      const double phi = 2.39996322972865332 * s;
      origins[3 * r + 0] = (float)(ring * cos(angle));
      origins[3 * r + 1] = 1.0f;
      origins[3 * r + 2] = (float)(ring * sin(angle));
      targets[3 * r + 0] = (float)(0.4 * rr * cos(phi));
      targets[3 * r + 1] = (float)(1.2 + 0.4 * y);
      targets[3 * r + 2] = (float)(0.4 * rr * sin(phi));
    }
  }
  CHECK(ct_scene_classify_rays(scene, origins, targets, kCameras * kRaysPerCamera, classes));

  int counts[3][3] = {{0}};
  for (int i = 0; i < kCameras * kRaysPerCamera; ++i) counts[(i / kRaysPerCamera) % 3][classes[i]]++;
  printf("%-10s %8s %9s %9s\n", "ring", "visible", "occluded", "collided");
  for (int ring = 0; ring < 3; ++ring)
    printf("%6.1f m   %8d %9d %9d\n", radii[ring], counts[ring][0], counts[ring][1], counts[ring][2]);
  printf("(the 6 m ring runs through the wall along +x: those cameras are inside it)\n");

  ct_scene_destroy(scene);
  ct_context_destroy(context);
  return 0;
}
