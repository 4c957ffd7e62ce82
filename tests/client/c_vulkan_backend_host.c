/* SPDX-License-Identifier: MIT */
/* A C99 host choosing the backend: AUTO must never pick a CPU implementation of Vulkan
 * (lavapipe) and must say what it chose; an explicit VULKAN_RT must accept one and give
 * the same classes as Embree on a plain box. Exits 77 (skipped) when no Vulkan
 * ray-tracing device exists at all, after checking that AUTO fell back to Embree. */
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"

/* The context's messages, concatenated: the backend choice is logged at creation. */
static char logged[4096];

static void keepMessage(void* user_data, ct_log_level level, const char* message) {
  (void)user_data;
  (void)level;
  if (strlen(logged) + strlen(message) + 2 < sizeof logged) {
    strcat(logged, message);
    strcat(logged, "\n");
  }
}

static ct_status createContext(int32_t backend, ct_context* out) {
  ct_context_desc desc;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = backend;
  desc.log_callback = keepMessage;
  logged[0] = '\0';
  return ct_context_create(&desc, out);
}

/* From outside through the box, from inside it, and one that stops short of it. */
static int classifyThree(ct_context context, uint8_t classes[3]) {
  const float origins[9] = {-5, 0.1f, 0.2f, 0.2f, 0.1f, 0, -5, 0.1f, 0.2f};
  const float targets[9] = {5, 0.1f, 0.2f, 5, 0.1f, 0, -3, 0.1f, 0.2f};
  ct_scene scene = NULL;
  uint32_t mesh = 0, instance = 0;
  double box[16];
  CHECK(ct_scene_create(context, &scene));
  CHECK(ct_scene_add_mesh(scene, kUnitCube, 8, kUnitCubeTriangles, 12, &mesh));
  ct_test_box_transform(box, -1, -1, -1, 1, 1, 1);
  CHECK(ct_scene_add_instance(scene, mesh, box, 0, &instance));
  CHECK(ct_scene_commit(scene));
  CHECK(ct_scene_classify_rays(scene, origins, targets, 3, classes));
  ct_scene_destroy(scene);
  return 0;
}

int main(void) {
  ct_context vulkan = NULL, automatic = NULL, embree = NULL;
  ct_backend_kind kind = CT_BACKEND_AUTO;
  uint8_t vulkanClasses[3] = {9, 9, 9}, embreeClasses[3] = {9, 9, 9};
  int vulkanIsCpu = 0;

  const ct_status explicitStatus = createContext(CT_BACKEND_VULKAN_RT, &vulkan);
  if (explicitStatus == CT_OK) {
    printf("VULKAN_RT: %s", logged);
    vulkanIsCpu = strstr(logged, "(CPU,") != NULL;
    CHECK(ct_context_backend(vulkan, &kind));
    EXPECT(kind == CT_BACKEND_VULKAN_RT);
    if (classifyThree(vulkan, vulkanClasses)) return 1;
  } else {
    EXPECT(explicitStatus == CT_ERROR_BACKEND_UNAVAILABLE);
    printf("VULKAN_RT unavailable: %s\n", ct_last_error_message());
  }

  CHECK(createContext(CT_BACKEND_AUTO, &automatic));
  printf("AUTO: %s", logged);
  CHECK(ct_context_backend(automatic, &kind));
  if (kind == CT_BACKEND_VULKAN_RT) {
    EXPECT(explicitStatus == CT_OK && !vulkanIsCpu);
    EXPECT(strstr(logged, "AUTO chose Vulkan") != NULL);
  } else {
    EXPECT(kind == CT_BACKEND_EMBREE);
    EXPECT(strstr(logged, "AUTO chose Embree") != NULL);
    /* With only a CPU device, the message says so. */
    if (vulkanIsCpu) EXPECT(strstr(logged, "CPU implementation") != NULL);
  }

  CHECK(createContext(CT_BACKEND_EMBREE, &embree));
  if (classifyThree(embree, embreeClasses)) return 1;
  EXPECT(embreeClasses[0] == 1 && embreeClasses[1] == 2 && embreeClasses[2] == 0);
  if (explicitStatus == CT_OK)
    EXPECT(memcmp(vulkanClasses, embreeClasses, sizeof vulkanClasses) == 0);

  ct_context_destroy(vulkan);
  ct_context_destroy(automatic);
  ct_context_destroy(embree);
  if (ct_test_failures()) return 1;
  if (explicitStatus != CT_OK) {
    printf("skipped: no Vulkan ray-tracing device\n");
    return 77;
  }
  return 0;
}
