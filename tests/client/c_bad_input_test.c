/* SPDX-License-Identifier: MIT */
/* Bad input, function by function, through the real shared library (C99, -Wall -Wextra
 * -pedantic -Werror).
 *
 * For every ct_* function of cinetrack.h: NULL handles and pointers, NaN and infinite
 * numbers, out-of-range ids, indices at or past the vertex count, counts of 0 and above
 * the documented maxima, malformed JSON, unknown keys, wrong-typed and out-of-range
 * values, struct_size 0 and sizeof - 1. Each bad call must
 *   - return its documented status,
 *   - set a fresh ct_last_error_message() that names the argument (strstr),
 *   - not crash, leave output parameters alone, and
 *   - leave the handle as it was: after every refused scene edit the scene is committed
 *     and the same rays get the same classes; after every refused tracker call the
 *     tracker is stepped on beside a twin that never saw the call, and both must give
 *     bit-identical poses, stats and plans (so a half-applied change would show at the
 *     next plan, which the stepping always reaches).
 *
 * The test prints every failed check with the function, the input, what was expected and
 * what came back, and exits non-zero when any failed. Checks of behaviour that does not
 * match the header yet are not switched off: they fail until the library is fixed. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "c_test_support.h"

/* ---- Checking ----------------------------------------------------------------------- */

static int g_checks = 0;
static int g_failures = 0;
static const char* g_section = "";

static void section(const char* name) {
  g_section = name;
  printf("-- %s\n", name);
  fflush(stdout);
}

/* Its own check, which also counts the checks and names the section. */
#undef EXPECT
#define EXPECT(cond)                                                                         \
  do {                                                                                       \
    ++g_checks;                                                                              \
    if (!(cond)) {                                                                           \
      ++g_failures;                                                                          \
      fprintf(stderr, "FAIL %s:%d [%s] %s\n", __FILE__, __LINE__, g_section, #cond);        \
    }                                                                                        \
  } while (0)

/* The message of a call made just before each bad call, so that a call which fails
 * without setting its own message is caught instead of passing on a stale one. No bad
 * call below passes struct_size 7 to ct_context_create. */
static char g_marker[512];

static void set_marker(void) {
  ct_context_desc desc;
  ct_context context = NULL;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = 7;
  if (ct_context_create(&desc, &context) == CT_OK) ct_context_destroy(context);
  strncpy(g_marker, ct_last_error_message(), sizeof g_marker - 1);
  g_marker[sizeof g_marker - 1] = '\0';
}

static void expect_error(ct_status got, ct_status want, const char* word1, const char* word2,
                         const char* call, int line) {
  const char* message = ct_last_error_message();
  const char* problem = NULL;
  ++g_checks;
  if (message == NULL)
    problem = "ct_last_error_message() returned NULL";
  else if (got != want)
    problem = "wrong status";
  else if (message[0] == '\0')
    problem = "empty message";
  else if (g_marker[0] != '\0' && strcmp(message, g_marker) == 0)
    problem = "the call did not set its own message (the previous one is still there)";
  else if (strstr(message, word1) == NULL || (word2 != NULL && strstr(message, word2) == NULL))
    problem = "the message does not name the argument";
  if (problem == NULL) return;
  ++g_failures;
  fprintf(stderr,
          "FAIL %s:%d [%s] %s\n"
          "  call:     %s\n"
          "  expected: %s, message naming '%s%s%s'\n"
          "  got:      %s, message \"%s\"\n",
          __FILE__, line, g_section, problem, call, ct_status_name(want), word1,
          word2 ? "' and '" : "", word2 ? word2 : "", ct_status_name(got), message ? message : "(null)");
}

/* A call that must fail with status and a message naming word1 (and word2 if not NULL). */
#define EXPECT_ERROR2(call, status, word1, word2)                                \
  do {                                                                           \
    ct_status s_;                                                                \
    set_marker();                                                                \
    s_ = (call);                                                                 \
    expect_error(s_, (status), (word1), (word2), #call, __LINE__);               \
  } while (0)
#define EXPECT_ERROR(call, status, word) EXPECT_ERROR2(call, status, word, NULL)

#define EXPECT_OK(call)                                                                       \
  do {                                                                                        \
    ct_status s_ = (call);                                                                    \
    ++g_checks;                                                                               \
    if (s_ != CT_OK) {                                                                        \
      ++g_failures;                                                                           \
      fprintf(stderr, "FAIL %s:%d [%s] %s\n  expected CT_OK, got %s: \"%s\"\n", __FILE__,    \
              __LINE__, g_section, #call, ct_status_name(s_), ct_last_error_message());       \
    }                                                                                         \
  } while (0)

/* For fatal setup steps: without them the rest cannot run. */
#define REQUIRE_OK(call)                                                                      \
  do {                                                                                        \
    ct_status s_ = (call);                                                                    \
    if (s_ != CT_OK) {                                                                        \
      fprintf(stderr, "FATAL %s:%d [%s] %s: %s \"%s\"\n", __FILE__, __LINE__, g_section,     \
              #call, ct_status_name(s_), ct_last_error_message());                           \
      exit(2);                                                                                \
    }                                                                                         \
  } while (0)

/* ---- Geometry ----------------------------------------------------------------------- */

/* The probe box position: where every bad add_instance / set_transform below would put
 * geometry if it were (partly) applied, right across probe ray 6. */
static void probe_box_transform(double t[16]) { ct_test_box_transform(t, 9.5, 0.5, 11.5, 10.5, 1.5, 12.5); }

/* ---- The shared scene and its probe rays -------------------------------------------- */

#define PROBE_RAYS 8
static const float kProbeOrigins[PROBE_RAYS * 3] = {
    0, 1, 0,      /* 0 visible down the corridor */
    0, 1, 0,      /* 1 through the wall */
    5, 1, 5,      /* 2 from inside the dynamic box */
    5, 1, 2,      /* 3 into the dynamic box from outside */
    0, 1, 0,      /* 4 into the floor from above */
    0, -0.5f, 0,  /* 5 from inside the floor */
    10, 1, 10,    /* 6 across the probe box position, nothing there */
    -3, 1, -6};   /* 7 through the pillar */
static const float kProbeTargets[PROBE_RAYS * 3] = {
    0, 1, -5, 3, 1, 0, 5, 1, 8, 5, 1, 8, 0, -0.5f, 0, 0, 1, 0, 10, 1, 14, -3, 1, -11};
static const uint8_t kProbeExpected[PROBE_RAYS] = {
    CT_RAY_VISIBLE,  CT_RAY_OCCLUDED, CT_RAY_COLLIDED, CT_RAY_OCCLUDED,
    CT_RAY_OCCLUDED, CT_RAY_COLLIDED, CT_RAY_VISIBLE,  CT_RAY_OCCLUDED};

static ct_context g_context = NULL;
static ct_scene g_scene = NULL;
static uint32_t g_box = 0;         /* the cube mesh */
static uint32_t g_floor = 0;       /* static instances */
static uint32_t g_wall = 0;
static uint32_t g_pillar = 0;
static uint32_t g_dynamic = 0;     /* a dynamic cube at (5, 1, 5) */
static double g_dynamic_transform[16];
static uint8_t g_baseline[PROBE_RAYS];

/* Commits (publishing anything a refused edit might have left pending) and checks that the
 * probe rays still get their baseline classes. */
static void expect_scene_unchanged(int line) {
  uint8_t classes[PROBE_RAYS];
  int i;
  ct_status s = ct_scene_commit(g_scene);
  ++g_checks;
  if (s != CT_OK) {
    ++g_failures;
    fprintf(stderr, "FAIL %s:%d [%s] ct_scene_commit after the bad call: %s \"%s\"\n", __FILE__,
            line, g_section, ct_status_name(s), ct_last_error_message());
    return;
  }
  memset(classes, 0xEE, sizeof classes);
  s = ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, PROBE_RAYS, classes);
  ++g_checks;
  if (s != CT_OK) {
    ++g_failures;
    fprintf(stderr, "FAIL %s:%d [%s] ct_scene_classify_rays after the bad call: %s \"%s\"\n",
            __FILE__, line, g_section, ct_status_name(s), ct_last_error_message());
    return;
  }
  for (i = 0; i < PROBE_RAYS; ++i) {
    ++g_checks;
    if (classes[i] != g_baseline[i]) {
      ++g_failures;
      fprintf(stderr, "FAIL %s:%d [%s] the scene changed: probe ray %d is class %u, was %u\n",
              __FILE__, line, g_section, i, classes[i], g_baseline[i]);
    }
  }
}
#define SCENE_UNCHANGED() expect_scene_unchanged(__LINE__)

/* ---- Log capture -------------------------------------------------------------------- */

typedef struct LogCapture {
  int messages;
  int warnings;
  int destroy_reports; /* messages from ct_context_destroy about live objects */
  char last[512];
} LogCapture;

static void capture_log(void* user_data, ct_log_level level, const char* message) {
  LogCapture* log = (LogCapture*)user_data;
  ++log->messages;
  if (level >= CT_LOG_WARNING) ++log->warnings;
  if (message && strstr(message, "ct_context_destroy") && strstr(message, "scene")) ++log->destroy_reports;
  strncpy(log->last, message ? message : "(null)", sizeof log->last - 1);
  log->last[sizeof log->last - 1] = '\0';
}

static LogCapture g_log;

/* ---- Library ------------------------------------------------------------------------ */

static void* other_thread(void* arg) {
  int* ok = (int*)arg;
  /* A fresh thread has no error yet, whatever the main thread did. */
  const char* before = ct_last_error_message();
  ct_status s;
  *ok = before != NULL && before[0] == '\0';
  s = ct_scene_commit(NULL);
  *ok = *ok && s == CT_ERROR_INVALID_ARGUMENT && strstr(ct_last_error_message(), "scene") != NULL;
  return NULL;
}

static void test_library(void) {
  static const ct_status known[] = {CT_OK,
                                    CT_ERROR_INVALID_ARGUMENT,
                                    CT_ERROR_NOT_FOUND,
                                    CT_ERROR_OUT_OF_MEMORY,
                                    CT_ERROR_BACKEND_UNAVAILABLE,
                                    CT_ERROR_DEVICE_LOST,
                                    CT_ERROR_INVALID_STATE,
                                    CT_ERROR_INTERNAL};
  static const char* const names[] = {"CT_OK",
                                      "CT_ERROR_INVALID_ARGUMENT",
                                      "CT_ERROR_NOT_FOUND",
                                      "CT_ERROR_OUT_OF_MEMORY",
                                      "CT_ERROR_BACKEND_UNAVAILABLE",
                                      "CT_ERROR_DEVICE_LOST",
                                      "CT_ERROR_INVALID_STATE",
                                      "CT_ERROR_INTERNAL"};
  const int unknown[] = {1, -8, 12345, -12345, 0x7FFFFFFF, (int)0x80000000u};
  size_t i;
  pthread_t thread;
  int thread_ok = 0;

  section("ct_version");
  EXPECT(ct_version() == CT_VERSION);
  EXPECT(ct_version() >> 22 == CT_VERSION_MAJOR);

  section("ct_last_error_message");
  /* Before any failing call on this thread: "" (and never NULL). */
  EXPECT(ct_last_error_message() != NULL);
  EXPECT(ct_last_error_message() != NULL && ct_last_error_message()[0] == '\0');
  /* Per thread: another thread's error does not replace this thread's message. */
  set_marker();
  EXPECT(pthread_create(&thread, NULL, other_thread, &thread_ok) == 0);
  EXPECT(pthread_join(thread, NULL) == 0);
  EXPECT(thread_ok);
  EXPECT(strcmp(ct_last_error_message(), g_marker) == 0);

  section("ct_status_name");
  for (i = 0; i < sizeof known / sizeof known[0]; ++i) {
    const char* name = ct_status_name(known[i]);
    EXPECT(name != NULL && strcmp(name, names[i]) == 0);
  }
  for (i = 0; i < sizeof unknown / sizeof unknown[0]; ++i) EXPECT(ct_status_name((ct_status)unknown[i]) != NULL);

  section("ct_*_destroy(NULL)");
  ct_tracker_destroy(NULL);
  ct_scene_destroy(NULL);
  ct_context_destroy(NULL);
  EXPECT(1); /* reaching this line is the check */
}

/* ---- Context ------------------------------------------------------------------------ */

static void test_context(void) {
  ct_context_desc desc;
  ct_context sentinel = (ct_context)(void*)&desc; /* any non-NULL value the library never returns */
  ct_context out = sentinel;
  ct_backend_kind kind = (ct_backend_kind)77;
  ct_status s;
  int i;
  const int32_t bad_backends[] = {3, -1, 1000, CT_BACKEND_FORCE_32BIT};

  section("ct_context_create");
  EXPECT_ERROR(ct_context_create(NULL, NULL), CT_ERROR_INVALID_ARGUMENT, "out_context");
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  EXPECT_ERROR(ct_context_create(&desc, NULL), CT_ERROR_INVALID_ARGUMENT, "out_context");

  desc.struct_size = 0;
  EXPECT_ERROR2(ct_context_create(&desc, &out), CT_ERROR_INVALID_ARGUMENT, "desc", "struct_size");
  EXPECT(out == sentinel);
  desc.struct_size = sizeof desc - 1;
  EXPECT_ERROR2(ct_context_create(&desc, &out), CT_ERROR_INVALID_ARGUMENT, "desc", "struct_size");
  EXPECT(out == sentinel);
  desc.struct_size = sizeof desc;

  for (i = 0; i < (int)(sizeof bad_backends / sizeof bad_backends[0]); ++i) {
    desc.backend = bad_backends[i];
    EXPECT_ERROR(ct_context_create(&desc, &out), CT_ERROR_INVALID_ARGUMENT, "backend");
    EXPECT(out == sentinel);
  }
  desc.backend = CT_BACKEND_AUTO;
  /* Not in the header's list of limits, but enforced: a thread count that is a mistake. */
  desc.worker_threads = 5000;
  EXPECT_ERROR(ct_context_create(&desc, &out), CT_ERROR_INVALID_ARGUMENT, "worker_threads");
  EXPECT(out == sentinel);
  desc.worker_threads = 0;

  /* VULKAN_RT is valid input: it either runs here or says it cannot. */
  desc.backend = CT_BACKEND_VULKAN_RT;
  set_marker();
  s = ct_context_create(&desc, &out);
  if (s == CT_OK) {
    EXPECT(ct_context_backend(out, &kind) == CT_OK && kind == CT_BACKEND_VULKAN_RT);
    ct_context_destroy(out);
    out = sentinel;
  } else {
    expect_error(s, CT_ERROR_BACKEND_UNAVAILABLE, "VULKAN", NULL, "ct_context_create(VULKAN_RT)", __LINE__);
    EXPECT(out == sentinel);
  }

  /* A newer caller's larger struct is fine: the fields it adds are ignored. */
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc + 16;
  out = NULL;
  EXPECT_OK(ct_context_create(&desc, &out));
  ct_context_destroy(out);
  out = sentinel;

  /* NULL desc: all defaults (AUTO never answers AUTO). */
  out = NULL;
  EXPECT_OK(ct_context_create(NULL, &out));
  if (out) {
    EXPECT_OK(ct_context_backend(out, &kind));
    EXPECT(kind != CT_BACKEND_AUTO);
    ct_context_destroy(out);
  }

  /* The context every later section uses, with a log callback. */
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  desc.worker_threads = 2;
  desc.log_callback = capture_log;
  desc.log_user_data = &g_log;
  REQUIRE_OK(ct_context_create(&desc, &g_context));

  section("ct_context_backend");
  kind = (ct_backend_kind)77;
  EXPECT_ERROR(ct_context_backend(NULL, &kind), CT_ERROR_INVALID_ARGUMENT, "context");
  EXPECT(kind == (ct_backend_kind)77);
  EXPECT_ERROR(ct_context_backend(g_context, NULL), CT_ERROR_INVALID_ARGUMENT, "out_kind");
  EXPECT_ERROR(ct_context_backend(NULL, NULL), CT_ERROR_INVALID_ARGUMENT, "context");
  EXPECT_OK(ct_context_backend(g_context, &kind));
  EXPECT(kind == CT_BACKEND_EMBREE);
}

/* ---- Scene -------------------------------------------------------------------------- */

static void build_scene(void) {
  double t[16];
  uint8_t classes[PROBE_RAYS];
  int i;
  REQUIRE_OK(ct_scene_create(g_context, &g_scene));
  REQUIRE_OK(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 12, &g_box));
  ct_test_box_transform(t, -40, -1, -40, 40, 0, 40);
  REQUIRE_OK(ct_scene_add_instance(g_scene, g_box, t, 0, &g_floor));
  ct_test_box_transform(t, 1.5, 0, -30, 1.7, 3, 6);
  REQUIRE_OK(ct_scene_add_instance(g_scene, g_box, t, 0, &g_wall));
  ct_test_box_transform(t, -3.5, 0, -9, -2.5, 3, -8);
  REQUIRE_OK(ct_scene_add_instance(g_scene, g_box, t, 0, &g_pillar));
  ct_test_box_transform(g_dynamic_transform, 4.5, 0.5, 4.5, 5.5, 1.5, 5.5);
  REQUIRE_OK(ct_scene_add_instance(g_scene, g_box, g_dynamic_transform, CT_INSTANCE_DYNAMIC, &g_dynamic));
  REQUIRE_OK(ct_scene_commit(g_scene));
  REQUIRE_OK(ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, PROBE_RAYS, classes));
  for (i = 0; i < PROBE_RAYS; ++i) {
    g_baseline[i] = classes[i];
    if (classes[i] != kProbeExpected[i]) {
      fprintf(stderr, "FATAL: probe ray %d is class %u, expected %u: the probe scene is wrong\n", i,
              classes[i], kProbeExpected[i]);
      exit(2);
    }
  }
}

/* A transform with one element replaced. */
static void with_element(double out[16], const double base[16], int element, double value) {
  memcpy(out, base, 16 * sizeof(double));
  out[element] = value;
}

static void test_scene_create(void) {
  ct_scene sentinel = (ct_scene)(void*)&g_log;
  ct_scene out = sentinel;
  section("ct_scene_create");
  EXPECT_ERROR(ct_scene_create(NULL, &out), CT_ERROR_INVALID_ARGUMENT, "context");
  EXPECT(out == sentinel);
  EXPECT_ERROR(ct_scene_create(g_context, NULL), CT_ERROR_INVALID_ARGUMENT, "out_scene");
  EXPECT_ERROR(ct_scene_create(NULL, NULL), CT_ERROR_INVALID_ARGUMENT, "context");
  /* The context still makes scenes. */
  out = NULL;
  EXPECT_OK(ct_scene_create(g_context, &out));
  ct_scene_destroy(out);
}

static void test_scene_add_mesh(void) {
  float xyz[8 * 3];
  uint32_t indices[12 * 3];
  const uint32_t sentinel = 0xABCD1234u;
  uint32_t id = sentinel;
  uint32_t fresh = 0;
  const float bad_numbers[3] = {NAN, INFINITY, -INFINITY};
  const int bad_slots[3] = {0, 13, 23};
  int i, j;

  section("ct_scene_add_mesh");
  EXPECT_ERROR(ct_scene_add_mesh(NULL, kUnitCube, 8, kUnitCubeTriangles, 12, &id), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, NULL, 8, kUnitCubeTriangles, 12, &id), CT_ERROR_INVALID_ARGUMENT, "xyz");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, NULL, 12, &id), CT_ERROR_INVALID_ARGUMENT, "indices");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 12, NULL), CT_ERROR_INVALID_ARGUMENT,
               "out_mesh_id");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  /* Counts: 0 and above the maxima (the buffers are small: the count must be refused
   * before anything is read). */
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 0, kUnitCubeTriangles, 12, &id), CT_ERROR_INVALID_ARGUMENT,
               "vertex_count");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 0, &id), CT_ERROR_INVALID_ARGUMENT,
               "triangle_count");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, CT_MAX_MESH_VERTICES + 1, kUnitCubeTriangles, 12, &id),
               CT_ERROR_INVALID_ARGUMENT, "vertex_count");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 0xFFFFFFFFu, kUnitCubeTriangles, 12, &id), CT_ERROR_INVALID_ARGUMENT,
               "vertex_count");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, CT_MAX_MESH_TRIANGLES + 1, &id),
               CT_ERROR_INVALID_ARGUMENT, "triangle_count");
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 0xFFFFFFFFu, &id), CT_ERROR_INVALID_ARGUMENT,
               "triangle_count");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  /* NaN and infinite coordinates, first, middle and last. */
  for (i = 0; i < 3; ++i)
    for (j = 0; j < 3; ++j) {
      memcpy(xyz, kUnitCube, sizeof xyz);
      xyz[bad_slots[j]] = bad_numbers[i];
      EXPECT_ERROR(ct_scene_add_mesh(g_scene, xyz, 8, kUnitCubeTriangles, 12, &id), CT_ERROR_INVALID_ARGUMENT, "xyz");
      EXPECT(id == sentinel);
    }
  SCENE_UNCHANGED();

  /* Indices at and past the vertex count, first and last. */
  memcpy(indices, kUnitCubeTriangles, sizeof indices);
  indices[0] = 8;
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, indices, 12, &id), CT_ERROR_INVALID_ARGUMENT, "indices");
  memcpy(indices, kUnitCubeTriangles, sizeof indices);
  indices[35] = 8;
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, indices, 12, &id), CT_ERROR_INVALID_ARGUMENT, "indices");
  memcpy(indices, kUnitCubeTriangles, sizeof indices);
  indices[17] = 0xFFFFFFFFu;
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 8, indices, 12, &id), CT_ERROR_INVALID_ARGUMENT, "indices");
  /* The same indices with fewer vertices declared: index 7 is past a count of 7. */
  EXPECT_ERROR(ct_scene_add_mesh(g_scene, kUnitCube, 7, kUnitCubeTriangles, 12, &id), CT_ERROR_INVALID_ARGUMENT, "indices");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  /* The scene still takes meshes. */
  EXPECT_OK(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 12, &fresh));
  EXPECT(fresh != 0 && fresh != g_box);
  EXPECT_OK(ct_scene_remove_mesh(g_scene, fresh));
  SCENE_UNCHANGED();
}

static void test_scene_remove_mesh(void) {
  uint32_t spare = 0;
  section("ct_scene_remove_mesh");
  EXPECT_ERROR(ct_scene_remove_mesh(NULL, g_box), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_remove_mesh(g_scene, 0), CT_ERROR_NOT_FOUND, "mesh_id");
  EXPECT_ERROR(ct_scene_remove_mesh(g_scene, 12345), CT_ERROR_NOT_FOUND, "mesh_id");
  EXPECT_ERROR(ct_scene_remove_mesh(g_scene, 0xFFFFFFFFu), CT_ERROR_NOT_FOUND, "mesh_id");
  /* Still instanced. */
  EXPECT_ERROR(ct_scene_remove_mesh(g_scene, g_box), CT_ERROR_INVALID_STATE, "mesh_id");
  SCENE_UNCHANGED();
  /* Removed once: the id names nothing any more. */
  EXPECT_OK(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 12, &spare));
  EXPECT_OK(ct_scene_remove_mesh(g_scene, spare));
  EXPECT_ERROR(ct_scene_remove_mesh(g_scene, spare), CT_ERROR_NOT_FOUND, "mesh_id");
  SCENE_UNCHANGED();
}

static void test_scene_add_instance(void) {
  double probe[16], bad[16];
  const uint32_t sentinel = 0xABCD1234u;
  uint32_t id = sentinel;
  uint32_t removed_mesh = 0, probe_instance = 0;
  const int elements[] = {0, 5, 10, 12, 13, 14, 15};
  const double numbers[] = {NAN, INFINITY, -INFINITY};
  int i, j;
  uint8_t classes[PROBE_RAYS];

  section("ct_scene_add_instance");
  probe_box_transform(probe);
  EXPECT_OK(ct_scene_add_mesh(g_scene, kUnitCube, 8, kUnitCubeTriangles, 12, &removed_mesh));
  EXPECT_OK(ct_scene_remove_mesh(g_scene, removed_mesh));

  EXPECT_ERROR(ct_scene_add_instance(NULL, g_box, probe, 0, &id), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, NULL, 0, &id), CT_ERROR_INVALID_ARGUMENT, "transform16");
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, probe, 0, NULL), CT_ERROR_INVALID_ARGUMENT,
               "out_instance_id");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  EXPECT_ERROR(ct_scene_add_instance(g_scene, 0, probe, 0, &id), CT_ERROR_NOT_FOUND, "mesh_id");
  EXPECT_ERROR(ct_scene_add_instance(g_scene, 999, probe, 0, &id), CT_ERROR_NOT_FOUND, "mesh_id");
  EXPECT_ERROR(ct_scene_add_instance(g_scene, removed_mesh, probe, CT_INSTANCE_DYNAMIC, &id), CT_ERROR_NOT_FOUND,
               "mesh_id");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, probe, 0x4u, &id), CT_ERROR_INVALID_ARGUMENT, "flags");
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, probe, 0x80000000u | CT_INSTANCE_DYNAMIC, &id),
               CT_ERROR_INVALID_ARGUMENT, "flags");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  /* NaN and infinity in the scale, translation and last-row elements. */
  for (i = 0; i < (int)(sizeof elements / sizeof elements[0]); ++i)
    for (j = 0; j < 3; ++j) {
      with_element(bad, probe, elements[i], numbers[j]);
      EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, bad, 0, &id), CT_ERROR_INVALID_ARGUMENT, "transform");
      EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, bad, CT_INSTANCE_DYNAMIC, &id), CT_ERROR_INVALID_ARGUMENT,
                   "transform");
    }
  /* Not affine (last row), and singular. */
  with_element(bad, probe, 3, 0.5);
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, bad, 0, &id), CT_ERROR_INVALID_ARGUMENT, "transform");
  with_element(bad, probe, 15, 2.0);
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, bad, CT_INSTANCE_DYNAMIC, &id), CT_ERROR_INVALID_ARGUMENT,
               "transform");
  with_element(bad, probe, 0, 0.0);
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, bad, 0, &id), CT_ERROR_INVALID_ARGUMENT, "transform");
  memset(bad, 0, sizeof bad);
  EXPECT_ERROR(ct_scene_add_instance(g_scene, g_box, bad, CT_INSTANCE_DYNAMIC, &id), CT_ERROR_INVALID_ARGUMENT,
               "transform");
  EXPECT(id == sentinel);
  SCENE_UNCHANGED();

  /* The scene still takes instances: the probe box blocks ray 6, and is gone again. */
  EXPECT_OK(ct_scene_add_instance(g_scene, g_box, probe, CT_INSTANCE_DYNAMIC, &probe_instance));
  EXPECT_OK(ct_scene_commit(g_scene));
  EXPECT_OK(ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, PROBE_RAYS, classes));
  EXPECT(classes[6] == CT_RAY_OCCLUDED);
  EXPECT_OK(ct_scene_remove_instance(g_scene, probe_instance));
  SCENE_UNCHANGED();
}

static void test_scene_set_transform(void) {
  double probe[16], bad[16];
  const int elements[] = {0, 5, 10, 12, 13, 14, 15};
  const double numbers[] = {NAN, INFINITY, -INFINITY};
  uint32_t removed = 0;
  int i, j;

  section("ct_scene_set_transform");
  probe_box_transform(probe);
  EXPECT_OK(ct_scene_add_instance(g_scene, g_box, probe, 0, &removed));
  EXPECT_OK(ct_scene_remove_instance(g_scene, removed));

  EXPECT_ERROR(ct_scene_set_transform(NULL, g_dynamic, probe), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_set_transform(g_scene, g_dynamic, NULL), CT_ERROR_INVALID_ARGUMENT, "transform16");
  EXPECT_ERROR(ct_scene_set_transform(g_scene, 0, probe), CT_ERROR_NOT_FOUND, "instance_id");
  EXPECT_ERROR(ct_scene_set_transform(g_scene, 9999, probe), CT_ERROR_NOT_FOUND, "instance_id");
  EXPECT_ERROR(ct_scene_set_transform(g_scene, removed, probe), CT_ERROR_NOT_FOUND, "instance_id");
  SCENE_UNCHANGED();

  /* Every bad transform would move the dynamic cube (or the static wall) onto probe ray 6
   * and off rays 2 and 3 if any of it were applied. */
  for (i = 0; i < (int)(sizeof elements / sizeof elements[0]); ++i)
    for (j = 0; j < 3; ++j) {
      with_element(bad, probe, elements[i], numbers[j]);
      EXPECT_ERROR(ct_scene_set_transform(g_scene, g_dynamic, bad), CT_ERROR_INVALID_ARGUMENT, "transform");
    }
  SCENE_UNCHANGED();
  with_element(bad, probe, 12, NAN);
  EXPECT_ERROR(ct_scene_set_transform(g_scene, g_wall, bad), CT_ERROR_INVALID_ARGUMENT, "transform");
  with_element(bad, probe, 7, 1.0);
  EXPECT_ERROR(ct_scene_set_transform(g_scene, g_dynamic, bad), CT_ERROR_INVALID_ARGUMENT, "transform");
  with_element(bad, probe, 10, 0.0);
  EXPECT_ERROR(ct_scene_set_transform(g_scene, g_wall, bad), CT_ERROR_INVALID_ARGUMENT, "transform");
  memset(bad, 0, sizeof bad);
  EXPECT_ERROR(ct_scene_set_transform(g_scene, g_dynamic, bad), CT_ERROR_INVALID_ARGUMENT, "transform");
  SCENE_UNCHANGED();

  /* Still movable: away and back. */
  EXPECT_OK(ct_scene_set_transform(g_scene, g_dynamic, probe));
  EXPECT_OK(ct_scene_set_transform(g_scene, g_dynamic, g_dynamic_transform));
  SCENE_UNCHANGED();
}

static void test_scene_set_instance_velocity(void) {
  const double still[3] = {0, 0, 0};
  const double fast[3] = {0, 0, 2e4};
  double bad[3] = {1, 0, 0};
  section("ct_scene_set_instance_velocity");
  EXPECT_ERROR(ct_scene_set_instance_velocity(NULL, g_dynamic, still, NULL),
               CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_set_instance_velocity(g_scene, g_dynamic, NULL, still),
               CT_ERROR_INVALID_ARGUMENT, "linear_velocity3");
  EXPECT_ERROR(ct_scene_set_instance_velocity(g_scene, 9999, still, NULL), CT_ERROR_NOT_FOUND,
               "instance_id");
  EXPECT_ERROR(ct_scene_set_instance_velocity(g_scene, g_wall, still, NULL), CT_ERROR_INVALID_STATE,
               "instance_id");
  EXPECT_ERROR(ct_scene_set_instance_velocity(g_scene, g_dynamic, fast, NULL),
               CT_ERROR_INVALID_ARGUMENT, "linear_velocity");
  bad[1] = NAN;
  EXPECT_ERROR(ct_scene_set_instance_velocity(g_scene, g_dynamic, bad, NULL),
               CT_ERROR_INVALID_ARGUMENT, "linear_velocity");
  EXPECT_ERROR(ct_scene_set_instance_velocity(g_scene, g_dynamic, still, bad),
               CT_ERROR_INVALID_ARGUMENT, "angular_velocity");
  SCENE_UNCHANGED();
  /* A velocity moves nothing now: the committed scene is the scene without motion. */
  bad[1] = 0;
  EXPECT_OK(ct_scene_set_instance_velocity(g_scene, g_dynamic, bad, still));
  SCENE_UNCHANGED();
  EXPECT_OK(ct_scene_set_instance_velocity(g_scene, g_dynamic, still, NULL));
  SCENE_UNCHANGED();
}

static void test_scene_remove_instance(void) {
  double probe[16];
  uint32_t removed = 0;
  section("ct_scene_remove_instance");
  probe_box_transform(probe);
  EXPECT_OK(ct_scene_add_instance(g_scene, g_box, probe, 0, &removed));
  EXPECT_OK(ct_scene_remove_instance(g_scene, removed));
  EXPECT_ERROR(ct_scene_remove_instance(NULL, g_dynamic), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_remove_instance(g_scene, 0), CT_ERROR_NOT_FOUND, "instance_id");
  EXPECT_ERROR(ct_scene_remove_instance(g_scene, 9999), CT_ERROR_NOT_FOUND, "instance_id");
  EXPECT_ERROR(ct_scene_remove_instance(g_scene, 0xFFFFFFFFu), CT_ERROR_NOT_FOUND, "instance_id");
  EXPECT_ERROR(ct_scene_remove_instance(g_scene, removed), CT_ERROR_NOT_FOUND, "instance_id");
  /* A mesh id is not an instance id (the box mesh's id may equal no instance). */
  EXPECT_ERROR(ct_scene_remove_instance(g_scene, 5000 + g_box), CT_ERROR_NOT_FOUND, "instance_id");
  SCENE_UNCHANGED();
}

static void test_scene_commit(void) {
  section("ct_scene_commit");
  EXPECT_ERROR(ct_scene_commit(NULL), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_OK(ct_scene_commit(g_scene));
  EXPECT_OK(ct_scene_commit(g_scene)); /* nothing pending: still fine */
  SCENE_UNCHANGED();
}

static void test_scene_classify_rays(void) {
  float origins[PROBE_RAYS * 3], targets[PROBE_RAYS * 3];
  uint8_t classes[PROBE_RAYS], untouched[PROBE_RAYS];
  const float numbers[] = {NAN, INFINITY, -INFINITY};
  int i;

  section("ct_scene_classify_rays");
  memset(untouched, 0xEE, sizeof untouched);
  memcpy(classes, untouched, sizeof classes);
  EXPECT_ERROR(ct_scene_classify_rays(NULL, kProbeOrigins, kProbeTargets, PROBE_RAYS, classes),
               CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT_ERROR(ct_scene_classify_rays(g_scene, NULL, kProbeTargets, PROBE_RAYS, classes), CT_ERROR_INVALID_ARGUMENT,
               "origins");
  EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, NULL, PROBE_RAYS, classes), CT_ERROR_INVALID_ARGUMENT,
               "targets");
  EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, PROBE_RAYS, NULL),
               CT_ERROR_INVALID_ARGUMENT, "classes_out");
  EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, 0, classes), CT_ERROR_INVALID_ARGUMENT,
               "count");
  EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, CT_MAX_RAYS_PER_CALL + 1, classes),
               CT_ERROR_INVALID_ARGUMENT, "count");
  EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, kProbeTargets, 0xFFFFFFFFu, classes),
               CT_ERROR_INVALID_ARGUMENT, "count");
  EXPECT(memcmp(classes, untouched, sizeof classes) == 0);

  for (i = 0; i < 3; ++i) {
    memcpy(origins, kProbeOrigins, sizeof origins);
    origins[0] = numbers[i];
    EXPECT_ERROR(ct_scene_classify_rays(g_scene, origins, kProbeTargets, PROBE_RAYS, classes),
                 CT_ERROR_INVALID_ARGUMENT, "origins");
    memcpy(origins, kProbeOrigins, sizeof origins);
    origins[PROBE_RAYS * 3 - 2] = numbers[i];
    EXPECT_ERROR(ct_scene_classify_rays(g_scene, origins, kProbeTargets, PROBE_RAYS, classes),
                 CT_ERROR_INVALID_ARGUMENT, "origins");
    memcpy(targets, kProbeTargets, sizeof targets);
    targets[PROBE_RAYS * 3 - 1] = numbers[i];
    EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, targets, PROBE_RAYS, classes),
                 CT_ERROR_INVALID_ARGUMENT, "targets");
    memcpy(targets, kProbeTargets, sizeof targets);
    targets[4] = numbers[i];
    EXPECT_ERROR(ct_scene_classify_rays(g_scene, kProbeOrigins, targets, PROBE_RAYS, classes),
                 CT_ERROR_INVALID_ARGUMENT, "targets");
  }
  /* Refused calls write no classes. */
  EXPECT(memcmp(classes, untouched, sizeof classes) == 0);
  SCENE_UNCHANGED();
}

/* ---- Tracker ------------------------------------------------------------------------ */

static const char* const kFastConfig =
    "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 200, \"steps\": 20}, \"prediction\": {\"predictor\": \"constant_velocity\"}}";

/* Two trackers on the shared scene: A gets every bad call, B none; both are stepped with
 * the same input and must stay bit-identical. */
static ct_tracker g_a = NULL;
static ct_tracker g_b = NULL;
static int g_frame = 0;
static const double kDt = 1.0 / 30.0;

static void init_target(ct_target_state* t) {
  memset(t, 0, sizeof *t);
  t->struct_size = sizeof *t;
}

/* The target runs down the corridor (-Z) with a gentle weave. */
static void target_at(int frame, ct_target_state* t) {
  const double time = frame * kDt;
  init_target(t);
  t->position[0] = 0.6 * sin(0.8 * time);
  t->position[2] = -1.5 * time;
  t->velocity[0] = 0.48 * cos(0.8 * time);
  t->velocity[2] = -1.5;
  t->desired_velocity[0] = t->velocity[0];
  t->desired_velocity[2] = t->velocity[2];
  t->yaw_rate = 0.1 * sin(0.8 * time);
  t->behavior = (frame / 90) % 2;
}

static int same_doubles(const double* a, const double* b, int n) { return memcmp(a, b, n * sizeof(double)) == 0; }

static void init_pose(ct_camera_pose* p) {
  memset(p, 0, sizeof *p);
  p->struct_size = sizeof *p;
}

/* Steps both twins by frames frames and compares everything deterministic: not
 * last_plan_rays, which under pruned plans depends on which worker tightened the bound
 * first (the choice does not). */
static void expect_twins_equal(int frames, int line) {
  int f;
  for (f = 0; f < frames; ++f) {
    ct_target_state target;
    ct_camera_pose pa, pb;
    ct_status sa, sb;
    ++g_frame;
    target_at(g_frame, &target);
    init_pose(&pa);
    init_pose(&pb);
    sa = ct_tracker_update(g_a, kDt, &target, &pa);
    sb = ct_tracker_update(g_b, kDt, &target, &pb);
    ++g_checks;
    if (sa != CT_OK || sb != CT_OK) {
      ++g_failures;
      fprintf(stderr, "FAIL %s:%d [%s] update after the bad call: A %s, B %s (\"%s\")\n", __FILE__, line, g_section,
              ct_status_name(sa), ct_status_name(sb), ct_last_error_message());
      return;
    }
    ++g_checks;
    if (!same_doubles(pa.position, pb.position, 3) || !same_doubles(pa.orientation, pb.orientation, 4) ||
        !same_doubles(pa.look_at, pb.look_at, 3) || !same_doubles(&pa.visibility, &pb.visibility, 1)) {
      ++g_failures;
      fprintf(stderr,
              "FAIL %s:%d [%s] the tracker changed: frame %d, pose A (%.9g %.9g %.9g) vs twin B (%.9g %.9g %.9g)\n",
              __FILE__, line, g_section, g_frame, pa.position[0], pa.position[1], pa.position[2], pb.position[0],
              pb.position[1], pb.position[2]);
      return;
    }
  }
  {
    ct_tracker_stats sa, sb;
    ct_plan_info qa, qb;
    double la[3 * 64], lb[3 * 64];
    memset(&sa, 0, sizeof sa);
    memset(&sb, 0, sizeof sb);
    sa.struct_size = sb.struct_size = sizeof sa;
    memset(&qa, 0, sizeof qa);
    memset(&qb, 0, sizeof qb);
    qa.struct_size = qb.struct_size = sizeof qa;
    memset(la, 0, sizeof la);
    memset(lb, 0, sizeof lb);
    EXPECT_OK(ct_tracker_get_stats(g_a, &sa));
    EXPECT_OK(ct_tracker_get_stats(g_b, &sb));
    EXPECT_OK(ct_tracker_get_plan(g_a, &qa, la, 64));
    EXPECT_OK(ct_tracker_get_plan(g_b, &qb, lb, 64));
    ++g_checks;
    if (sa.plans != sb.plans || sa.failed_plans != sb.failed_plans || sa.dropped_plans != sb.dropped_plans ||
        !same_doubles(&sa.time, &sb.time, 1) ||
        !same_doubles(&sa.best_cost, &sb.best_cost, 1) || !same_doubles(sa.scales, sb.scales, 4) ||
        sa.goal_viewpoint != sb.goal_viewpoint || sa.predictor != sb.predictor || qa.has_plan != qb.has_plan ||
        qa.track_index != qb.track_index || !same_doubles(&qa.start_time, &qb.start_time, 1) ||
        !same_doubles(qa.goal, qb.goal, 3) || qa.point_count != qb.point_count ||
        !same_doubles(la, lb, 3 * 64)) {
      ++g_failures;
      fprintf(stderr,
              "FAIL %s:%d [%s] the tracker changed: stats/plan of A differ from twin B (plans %llu/%llu, "
              "time %.9g/%.9g, viewpoint %d/%d, track %u/%u, cost %.9g/%.9g)\n",
              __FILE__, line, g_section, (unsigned long long)sa.plans, (unsigned long long)sb.plans, sa.time,
              sb.time, sa.goal_viewpoint, sb.goal_viewpoint, qa.track_index, qb.track_index, sa.best_cost,
              sb.best_cost);
    }
  }
}
/* 8 frames at 30 Hz: 0.27 s, past schedule.interval_s, so a plan always runs in between. */
#define TWINS_UNCHANGED() expect_twins_equal(8, __LINE__)

static void expect_create_error(const char* json, const char* word, int line) {
  ct_tracker sentinel = (ct_tracker)(void*)&g_log;
  ct_tracker out = sentinel;
  ct_status s;
  char call[600];
  set_marker();
  s = ct_tracker_create(g_scene, json, &out);
  snprintf(call, sizeof call, "ct_tracker_create(scene, %.500s, &out)", json);
  expect_error(s, CT_ERROR_INVALID_ARGUMENT, word, NULL, call, line);
  ++g_checks;
  if (out != sentinel) {
    ++g_failures;
    fprintf(stderr, "FAIL %s:%d [%s] %s wrote out_tracker on error\n", __FILE__, line, g_section, call);
    if (s == CT_OK) ct_tracker_destroy(out);
  }
}
#define EXPECT_CREATE_ERROR(json, word) expect_create_error((json), (word), __LINE__)

/* Deeply nested JSON in a child process: a stack overflow must not take the test along. */
static void expect_deep_json_refused(void) {
  const size_t depth = 100000;
  char* json = (char*)malloc(2 * depth + 32);
  pid_t child;
  int status = 0;
  size_t i, n = 0;
  if (!json) return;
  json[n++] = '{';
  memcpy(json + n, "\"goal\":{\"viewpoints\":", 21);
  n += 21;
  for (i = 0; i < depth; ++i) json[n++] = '[';
  for (i = 0; i < depth; ++i) json[n++] = ']';
  json[n++] = '}';
  json[n++] = '}';
  json[n] = '\0';
  fflush(stdout);
  fflush(stderr);
  child = fork();
  if (child == 0) {
    ct_tracker out = NULL;
    ct_status s = ct_tracker_create(g_scene, json, &out);
    _exit(s == CT_ERROR_INVALID_ARGUMENT && out == NULL && strstr(ct_last_error_message(), "viewpoints") ? 0 : 1);
  }
  ++g_checks;
  if (child < 0 || waitpid(child, &status, 0) != child || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ++g_failures;
    fprintf(stderr,
            "FAIL %s:%d [%s] ct_tracker_create with 100000 nested arrays under \"viewpoints\": expected "
            "INVALID_ARGUMENT naming 'viewpoints', got %s\n",
            __FILE__, __LINE__, g_section,
            child < 0 ? "no child process" : WIFSIGNALED(status) ? "a crash (signal)" : "another status");
  }
  free(json);
}

static void test_tracker_create(void) {
  ct_tracker sentinel = (ct_tracker)(void*)&g_log;
  ct_tracker out = sentinel;
  char many[64 * 64 + 64];
  int i, n;

  section("ct_tracker_create");
  EXPECT_ERROR(ct_tracker_create(NULL, kFastConfig, &out), CT_ERROR_INVALID_ARGUMENT, "scene");
  EXPECT(out == sentinel);
  EXPECT_ERROR(ct_tracker_create(g_scene, kFastConfig, NULL), CT_ERROR_INVALID_ARGUMENT, "out_tracker");
  EXPECT_ERROR(ct_tracker_create(NULL, NULL, NULL), CT_ERROR_INVALID_ARGUMENT, "scene");

  /* Malformed JSON. */
  EXPECT_CREATE_ERROR("{", "config");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": }}", "config");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": 10,}}", "config");
  EXPECT_CREATE_ERROR("{} trailing", "config");
  EXPECT_CREATE_ERROR("not json", "config");
  EXPECT_CREATE_ERROR("{'steps': 10}", "config");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": NaN}}", "config");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": Infinity}}", "config");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": -inf}}", "config");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": 1e999}}", "1e999"); /* refused by the parser: overflow */
  EXPECT_CREATE_ERROR("{\"tracks\": {\"seed\": \"\xff\xfe\"}}", "config");
  /* Valid JSON that is not an object. */
  EXPECT_CREATE_ERROR("[1, 2]", "config");
  EXPECT_CREATE_ERROR("42", "config");
  EXPECT_CREATE_ERROR("\"async\"", "config");
  EXPECT_CREATE_ERROR("null", "config");
  expect_deep_json_refused();

  /* Unknown keys, at every level. */
  EXPECT_CREATE_ERROR("{\"horizon\": 5}", "horizon");
  EXPECT_CREATE_ERROR("{\"Steps\": 10}", "Steps");
  EXPECT_CREATE_ERROR("{\"threads\": {\"async\": false}, \"trakcs\": 200}", "trakcs");
  EXPECT_CREATE_ERROR("{\"costs\": {\"weights\": {\"occlusionn\": 1}}}", "weights.occlusionn");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"enable\": true}}", "adaptive_scale.enable");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": [{\"distance\": 4, \"elevation_deg\": 20, \"azimuth_deg\": 0, \"roll\": 0}]}}",
                      "roll");

  /* Wrong types. */
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": \"100\"}}", "steps");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": 10.5}}", "steps");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": null}}", "steps");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"count\": [200]}}", "tracks");
  EXPECT_CREATE_ERROR("{\"threads\": {\"async\": 1}}", "async");
  EXPECT_CREATE_ERROR("{\"threads\": {\"async\": \"false\"}}", "async");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": true}}", "tracks.horizon_s");
  EXPECT_CREATE_ERROR("{\"costs\": {\"weights\": 0.4}}", "weights");
  EXPECT_CREATE_ERROR("{\"costs\": {\"weights\": {\"occlusion\": \"high\"}}}", "costs.weights.occlusion");
  EXPECT_CREATE_ERROR("{\"target\": {\"offset_m\": [0, 1.2]}}", "target.offset_m");
  EXPECT_CREATE_ERROR("{\"target\": {\"offset_m\": [0, \"1\", 0]}}", "target.offset_m[1]");
  EXPECT_CREATE_ERROR("{\"costs\": {\"distance_range_m\": 2}}", "costs.distance_range_m");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": {}}}", "viewpoints");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": [4, 20, 30]}}", "viewpoints[0]");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": true}", "adaptive_scale");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"enabled\": 1}}", "adaptive_scale.enabled");
  EXPECT_CREATE_ERROR("{\"prediction\": {\"predictor\": 2}}", "predictor");
  EXPECT_CREATE_ERROR("{\"evaluation\": {\"continuity\": null}}", "continuity");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"seed\": -1}}", "seed");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"seed\": 1.5}}", "seed");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"seed\": \"1\"}}", "seed");

  /* Out of range. */
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": 0}}", "steps");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": 1001}}", "steps");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"steps\": -5}}", "steps");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"count\": 0}}", "tracks");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"count\": 100001}}", "tracks");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"count\": 99999999999999999999}}", "tracks");
  EXPECT_CREATE_ERROR("{\"target\": {\"samples\": 0}}", "target.samples");
  EXPECT_CREATE_ERROR("{\"target\": {\"samples\": 256}}", "target.samples");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": 0}}", "tracks.horizon_s");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"horizon_s\": -1}}", "tracks.horizon_s");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"tangent_radius\": 0}}", "tracks.tangent_radius");
  EXPECT_CREATE_ERROR("{\"target\": {\"radius_m\": -0.4}}", "target.radius_m");
  EXPECT_CREATE_ERROR("{\"evaluation\": {\"ray_epsilon_m\": -1e-4}}", "evaluation.ray_epsilon_m");
  EXPECT_CREATE_ERROR("{\"schedule\": {\"interval_s\": 0}}", "schedule.interval_s");
  EXPECT_CREATE_ERROR("{\"schedule\": {\"progress\": 0}}", "schedule.progress");
  EXPECT_CREATE_ERROR("{\"schedule\": {\"progress\": 1.5}}", "schedule.progress");
  EXPECT_CREATE_ERROR("{\"schedule\": {\"deviation_m\": 0}}", "schedule.deviation_m");
  EXPECT_CREATE_ERROR("{\"schedule\": {\"min_interval_s\": -0.1}}", "schedule.min_interval_s");
  EXPECT_CREATE_ERROR("{\"costs\": {\"weights\": {\"collision\": -0.2}}}", "costs.weights.collision");
  EXPECT_CREATE_ERROR("{\"costs\": {\"distance_change_lambda_m2\": 0}}", "costs.distance_change_lambda_m2");
  EXPECT_CREATE_ERROR("{\"costs\": {\"decay_sigma_ratio\": 0}}", "costs.decay_sigma_ratio");
  EXPECT_CREATE_ERROR("{\"costs\": {\"decay_floor\": 1.5}}", "costs.decay_floor");
  EXPECT_CREATE_ERROR("{\"costs\": {\"distance_range_m\": [8, 2]}}", "costs.distance_range_m");
  EXPECT_CREATE_ERROR("{\"costs\": {\"distance_range_m\": [-1, 2]}}", "costs.distance_range_m");
  EXPECT_CREATE_ERROR("{\"tracks\": {\"min_extent_m\": 0}}", "tracks.min_extent_m");
  EXPECT_CREATE_ERROR("{\"goal\": {\"max_occluded\": -0.1}}", "goal.max_occluded");
  EXPECT_CREATE_ERROR("{\"goal\": {\"max_occluded\": 1.1}}", "goal.max_occluded");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": []}}", "viewpoints");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": [{\"distance\": 0, \"elevation_deg\": 20, \"azimuth_deg\": 0}]}}",
                      "viewpoints[0].distance");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": [{\"distance\": 4, \"elevation_deg\": 20, \"azimuth_deg\": 0}, "
                      "{\"distance\": 4, \"elevation_deg\": 90, \"azimuth_deg\": 0}]}}",
                      "viewpoints[1].elevation_deg");
  EXPECT_CREATE_ERROR("{\"goal\": {\"viewpoints\": [{\"distance\": 4, \"elevation_deg\": 20}]}}", "viewpoints[0].azimuth_deg");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"resolution\": 0}}", "adaptive_scale.resolution");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"resolution\": 65}}", "adaptive_scale.resolution");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"min\": 0}}", "adaptive_scale.min");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"min\": 2, \"max\": 1}}", "adaptive_scale");
  EXPECT_CREATE_ERROR("{\"adaptive_scale\": {\"inflation\": 0.5}}", "adaptive_scale.inflation");
  EXPECT_CREATE_ERROR("{\"evaluation\": {\"continuity\": \"c2\"}}", "continuity");
  EXPECT_CREATE_ERROR("{\"prediction\": {\"predictor\": \"kalman\"}}", "predictor");
  EXPECT_CREATE_ERROR("{\"playback\": {\"look_damping_s\": -1}}", "playback.look_damping_s");
  /* Each value in range, the product over the rays-per-plan limit. */
  EXPECT_CREATE_ERROR("{\"tracks\": {\"count\": 100000, \"steps\": 1000}, \"target\": {\"samples\": 255}}", "tracks");
  /* More viewpoints than CT_MAX_VIEWPOINTS. */
  n = snprintf(many, sizeof many, "{\"goal\": {\"viewpoints\": [");
  for (i = 0; i <= (int)CT_MAX_VIEWPOINTS; ++i)
    n += snprintf(many + n, sizeof many - n, "%s{\"distance\":4,\"elevation_deg\":20,\"azimuth_deg\":0}",
                  i ? "," : "");
  snprintf(many + n, sizeof many - n, "]}}");
  EXPECT_CREATE_ERROR(many, "viewpoints");

  /* The scene is untouched by refused trackers, and still makes trackers. */
  SCENE_UNCHANGED();
  out = NULL;
  EXPECT_OK(ct_tracker_create(g_scene, kFastConfig, &out));
  ct_tracker_destroy(out);
}

static void test_tracker_set_viewpoints(void) {
  double v[3 * 3] = {4, 20, 30, 4, 15, 0, 6, 60, 0};
  double many[3 * (CT_MAX_VIEWPOINTS + 1)];
  const double k_nan = NAN, k_inf = INFINITY;
  /* (field, value, word): each put into viewpoint 1 of 3. */
  const struct {
    int field;
    double value;
    const char* word;
  } bad[] = {{0, 0.0, "viewpoints[1].distance"},       {0, -4.0, "viewpoints[1].distance"},
             {0, k_nan, "viewpoints[1].distance"},       {0, k_inf, "viewpoints[1].distance"},
             {1, 90.0, "viewpoints[1].elevation_deg"}, {1, -90.0, "viewpoints[1].elevation_deg"},
             {1, 135.0, "viewpoints[1].elevation_deg"}, {1, k_nan, "viewpoints[1].elevation_deg"},
             {1, -k_inf, "viewpoints[1].elevation_deg"}, {2, k_nan, "viewpoints[1].azimuth_deg"},
             {2, k_inf, "viewpoints[1].azimuth_deg"},    {2, -k_inf, "viewpoints[1].azimuth_deg"}};
  size_t i;

  section("ct_tracker_set_viewpoints");
  for (i = 0; i < sizeof many / sizeof many[0]; i += 3) {
    many[i] = 4;
    many[i + 1] = 20;
    many[i + 2] = 0;
  }
  EXPECT_ERROR(ct_tracker_set_viewpoints(NULL, v, 3), CT_ERROR_INVALID_ARGUMENT, "tracker");
  EXPECT_ERROR(ct_tracker_set_viewpoints(g_a, NULL, 3), CT_ERROR_INVALID_ARGUMENT, "viewpoints");
  EXPECT_ERROR(ct_tracker_set_viewpoints(g_a, v, 0), CT_ERROR_INVALID_ARGUMENT, "count");
  EXPECT_ERROR(ct_tracker_set_viewpoints(g_a, many, CT_MAX_VIEWPOINTS + 1), CT_ERROR_INVALID_ARGUMENT, "count");
  EXPECT_ERROR(ct_tracker_set_viewpoints(g_a, v, 0xFFFFFFFFu), CT_ERROR_INVALID_ARGUMENT, "count");
  TWINS_UNCHANGED();
  for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
    double copy[9];
    memcpy(copy, v, sizeof copy);
    copy[3 + bad[i].field] = bad[i].value;
    EXPECT_ERROR(ct_tracker_set_viewpoints(g_a, copy, 3), CT_ERROR_INVALID_ARGUMENT, bad[i].word);
    if (i % 4 == 3) TWINS_UNCHANGED();
  }
  TWINS_UNCHANGED();
  /* Valid on both: still accepted, and the twins stay equal. */
  EXPECT_OK(ct_tracker_set_viewpoints(g_a, v, 3));
  EXPECT_OK(ct_tracker_set_viewpoints(g_b, v, 3));
  EXPECT_OK(ct_tracker_set_viewpoints(g_a, many, CT_MAX_VIEWPOINTS));
  EXPECT_OK(ct_tracker_set_viewpoints(g_b, many, CT_MAX_VIEWPOINTS));
  TWINS_UNCHANGED();
}

/* Sets one double of a target state by index: 0-2 position, 3-5 velocity, 6-8 desired
 * velocity, 9 yaw rate. */
static void poke_target(ct_target_state* t, int field, double value) {
  if (field < 3)
    t->position[field] = value;
  else if (field < 6)
    t->velocity[field - 3] = value;
  else if (field < 9)
    t->desired_velocity[field - 6] = value;
  else
    t->yaw_rate = value;
}

static const char* target_field_name(int field) {
  if (field < 3) return "position";
  if (field < 6) return ".velocity";
  if (field < 9) return "desired_velocity";
  return "yaw_rate";
}

static void test_tracker_reset(void) {
  ct_target_state t;
  double camera[3] = {0, 2, 4};
  const double numbers[] = {NAN, INFINITY, -INFINITY};
  int field, k;

  section("ct_tracker_reset");
  target_at(g_frame, &t);
  EXPECT_ERROR(ct_tracker_reset(NULL, &t, NULL), CT_ERROR_INVALID_ARGUMENT, "tracker");
  EXPECT_ERROR(ct_tracker_reset(g_a, NULL, NULL), CT_ERROR_INVALID_ARGUMENT, "target");
  EXPECT_ERROR(ct_tracker_reset(g_a, NULL, camera), CT_ERROR_INVALID_ARGUMENT, "target");
  t.struct_size = 0;
  EXPECT_ERROR2(ct_tracker_reset(g_a, &t, NULL), CT_ERROR_INVALID_ARGUMENT, "target", "struct_size");
  t.struct_size = sizeof t - 1;
  EXPECT_ERROR2(ct_tracker_reset(g_a, &t, camera), CT_ERROR_INVALID_ARGUMENT, "target", "struct_size");
  TWINS_UNCHANGED();
  for (field = 0; field < 10; ++field)
    for (k = 0; k < 3; ++k) {
      target_at(g_frame, &t);
      poke_target(&t, field, numbers[k]);
      EXPECT_ERROR2(ct_tracker_reset(g_a, &t, NULL), CT_ERROR_INVALID_ARGUMENT, "target", target_field_name(field));
      EXPECT_ERROR2(ct_tracker_reset(g_a, &t, camera), CT_ERROR_INVALID_ARGUMENT, "target",
                    target_field_name(field));
    }
  TWINS_UNCHANGED();
  target_at(g_frame, &t);
  for (field = 0; field < 3; ++field)
    for (k = 0; k < 3; ++k) {
      double bad[3] = {0, 2, 4};
      bad[field] = numbers[k];
      EXPECT_ERROR(ct_tracker_reset(g_a, &t, bad), CT_ERROR_INVALID_ARGUMENT, "camera_position");
    }
  TWINS_UNCHANGED();
  /* Valid resets on both (with and without a camera position, and with a newer caller's
   * larger struct): the twins stay equal. */
  EXPECT_OK(ct_tracker_reset(g_a, &t, camera));
  EXPECT_OK(ct_tracker_reset(g_b, &t, camera));
  TWINS_UNCHANGED();
  {
    struct {
      ct_target_state target;
      double appended[4];
    } newer;
    memset(&newer, 0, sizeof newer);
    target_at(g_frame, &newer.target);
    newer.target.struct_size = sizeof newer;
    EXPECT_OK(ct_tracker_reset(g_a, &newer.target, camera));
    EXPECT_OK(ct_tracker_reset(g_b, &newer.target, camera));
  }
  TWINS_UNCHANGED();
  target_at(g_frame, &t);
  EXPECT_OK(ct_tracker_reset(g_a, &t, NULL));
  EXPECT_OK(ct_tracker_reset(g_b, &t, NULL));
  TWINS_UNCHANGED();
}

static void test_tracker_update(void) {
  ct_target_state t;
  ct_camera_pose pose, untouched;
  const double numbers[] = {NAN, INFINITY, -INFINITY};
  const double bad_dt[] = {NAN, INFINITY, -INFINITY, -1e-3, -1.0, 60.0001, 61.0, 1e300};
  size_t i;
  int field, k;

  section("ct_tracker_update");
  init_pose(&untouched);
  for (i = 0; i < 3; ++i) untouched.position[i] = 1234.5;
  untouched.visibility = -7;
  pose = untouched;
  target_at(g_frame + 1, &t);

  EXPECT_ERROR(ct_tracker_update(NULL, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "tracker");
  EXPECT_ERROR(ct_tracker_update(g_a, kDt, NULL, &pose), CT_ERROR_INVALID_ARGUMENT, "target");
  EXPECT_ERROR(ct_tracker_update(g_a, kDt, &t, NULL), CT_ERROR_INVALID_ARGUMENT, "out_pose");
  pose.struct_size = 0;
  EXPECT_ERROR2(ct_tracker_update(g_a, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "out_pose", "struct_size");
  pose.struct_size = sizeof pose - 1;
  EXPECT_ERROR2(ct_tracker_update(g_a, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "out_pose", "struct_size");
  pose = untouched;
  t.struct_size = 0;
  EXPECT_ERROR2(ct_tracker_update(g_a, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "target", "struct_size");
  t.struct_size = sizeof t - 1;
  EXPECT_ERROR2(ct_tracker_update(g_a, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "target", "struct_size");
  EXPECT(memcmp(&pose, &untouched, sizeof pose) == 0);
  TWINS_UNCHANGED();

  target_at(g_frame + 1, &t);
  for (i = 0; i < sizeof bad_dt / sizeof bad_dt[0]; ++i)
    EXPECT_ERROR(ct_tracker_update(g_a, bad_dt[i], &t, &pose), CT_ERROR_INVALID_ARGUMENT, "dt");
  EXPECT(memcmp(&pose, &untouched, sizeof pose) == 0);
  TWINS_UNCHANGED();

  for (field = 0; field < 10; ++field)
    for (k = 0; k < 3; ++k) {
      target_at(g_frame + 1, &t);
      poke_target(&t, field, numbers[k]);
      EXPECT_ERROR2(ct_tracker_update(g_a, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "target",
                    target_field_name(field));
    }
  EXPECT(memcmp(&pose, &untouched, sizeof pose) == 0);
  TWINS_UNCHANGED();

  /* dt = 0 and dt = 60 are in range: both twins take them. */
  {
    ct_camera_pose pa, pb;
    init_pose(&pa);
    init_pose(&pb);
    target_at(g_frame, &t);
    EXPECT_OK(ct_tracker_update(g_a, 0.0, &t, &pa));
    EXPECT_OK(ct_tracker_update(g_b, 0.0, &t, &pb));
    EXPECT(memcmp(&pa, &pb, sizeof pa) == 0);
  }
  TWINS_UNCHANGED();
}

static void test_tracker_set_prediction(void) {
  enum { kPoints = 40 };
  double path[3 * kPoints];
  double big[3 * 4];
  const double numbers[] = {NAN, INFINITY, -INFINITY};
  const double bad_steps[] = {0.0, -0.1, -1e-300, NAN, INFINITY, -INFINITY};
  const int slots[] = {0, 3 * 17 + 1, 3 * kPoints - 1};
  size_t i, j;
  int p;

  section("ct_tracker_set_prediction");
  /* Both twins plan with the host's path from here on, so a path changed by a refused
   * call would show in the next plan. */
  for (p = 0; p < kPoints; ++p) {
    const double time = g_frame * kDt + p * 0.125;
    path[3 * p + 0] = 0.6 * sin(0.8 * time) + 0.05 * p;
    path[3 * p + 1] = 0;
    path[3 * p + 2] = -1.5 * time;
  }
  memset(big, 0, sizeof big);
  EXPECT_OK(ct_tracker_set_predictor(g_a, CT_PREDICTOR_HOST));
  EXPECT_OK(ct_tracker_set_predictor(g_b, CT_PREDICTOR_HOST));
  EXPECT_OK(ct_tracker_set_prediction(g_a, path, kPoints, 0.125));
  EXPECT_OK(ct_tracker_set_prediction(g_b, path, kPoints, 0.125));

  EXPECT_ERROR(ct_tracker_set_prediction(NULL, path, kPoints, 0.125), CT_ERROR_INVALID_ARGUMENT, "tracker");
  EXPECT_ERROR(ct_tracker_set_prediction(g_a, NULL, kPoints, 0.125), CT_ERROR_INVALID_ARGUMENT, "positions");
  EXPECT_ERROR(ct_tracker_set_prediction(g_a, big, 0, 0.125), CT_ERROR_INVALID_ARGUMENT, "count");
  EXPECT_ERROR(ct_tracker_set_prediction(g_a, big, CT_MAX_PREDICTION_POINTS + 1, 0.125), CT_ERROR_INVALID_ARGUMENT,
               "count");
  EXPECT_ERROR(ct_tracker_set_prediction(g_a, big, 0xFFFFFFFFu, 0.125), CT_ERROR_INVALID_ARGUMENT, "count");
  TWINS_UNCHANGED();
  for (i = 0; i < sizeof bad_steps / sizeof bad_steps[0]; ++i)
    EXPECT_ERROR(ct_tracker_set_prediction(g_a, big, 4, bad_steps[i]), CT_ERROR_INVALID_ARGUMENT, "step_s");
  TWINS_UNCHANGED();
  for (i = 0; i < 3; ++i)
    for (j = 0; j < 3; ++j) {
      double copy[3 * kPoints];
      memcpy(copy, path, sizeof copy);
      copy[slots[j]] = numbers[i];
      EXPECT_ERROR(ct_tracker_set_prediction(g_a, copy, kPoints, 0.125), CT_ERROR_INVALID_ARGUMENT, "positions");
    }
  TWINS_UNCHANGED();

  EXPECT_OK(ct_tracker_set_predictor(g_a, CT_PREDICTOR_CONSTANT_VELOCITY));
  EXPECT_OK(ct_tracker_set_predictor(g_b, CT_PREDICTOR_CONSTANT_VELOCITY));
  TWINS_UNCHANGED();
}

static void test_tracker_set_predictor(void) {
  const int bad[] = {3, -1, 1000, CT_PREDICTOR_FORCE_32BIT};
  ct_status sa, sb;
  size_t i;
  section("ct_tracker_set_predictor");
  EXPECT_ERROR(ct_tracker_set_predictor(NULL, CT_PREDICTOR_CONSTANT_VELOCITY), CT_ERROR_INVALID_ARGUMENT, "tracker");
  for (i = 0; i < sizeof bad / sizeof bad[0]; ++i)
    EXPECT_ERROR(ct_tracker_set_predictor(g_a, (ct_predictor_kind)bad[i]), CT_ERROR_INVALID_ARGUMENT, "predictor");
  TWINS_UNCHANGED();
  /* Bullet is valid input and always built in: accepted, the same on both twins. */
  sa = ct_tracker_set_predictor(g_a, CT_PREDICTOR_BULLET);
  EXPECT(sa == CT_OK);
  sb = ct_tracker_set_predictor(g_b, CT_PREDICTOR_BULLET);
  EXPECT(sa == sb);
  TWINS_UNCHANGED();
  EXPECT_OK(ct_tracker_set_predictor(g_a, CT_PREDICTOR_CONSTANT_VELOCITY));
  EXPECT_OK(ct_tracker_set_predictor(g_b, CT_PREDICTOR_CONSTANT_VELOCITY));
  TWINS_UNCHANGED();
}

static void test_tracker_get_stats(void) {
  ct_tracker_stats stats, untouched;
  section("ct_tracker_get_stats");
  memset(&untouched, 0x5A, sizeof untouched);
  untouched.struct_size = sizeof untouched;
  stats = untouched;
  EXPECT_ERROR(ct_tracker_get_stats(NULL, &stats), CT_ERROR_INVALID_ARGUMENT, "tracker");
  EXPECT_ERROR(ct_tracker_get_stats(g_a, NULL), CT_ERROR_INVALID_ARGUMENT, "out_stats");
  EXPECT(memcmp(&stats, &untouched, sizeof stats) == 0);
  stats.struct_size = untouched.struct_size = 0;
  EXPECT_ERROR2(ct_tracker_get_stats(g_a, &stats), CT_ERROR_INVALID_ARGUMENT, "out_stats", "struct_size");
  EXPECT(memcmp(&stats, &untouched, sizeof stats) == 0);
  stats.struct_size = untouched.struct_size = sizeof stats - 1;
  EXPECT_ERROR2(ct_tracker_get_stats(g_a, &stats), CT_ERROR_INVALID_ARGUMENT, "out_stats", "struct_size");
  EXPECT(memcmp(&stats, &untouched, sizeof stats) == 0);
  TWINS_UNCHANGED();
  /* A newer caller's larger struct is fine. */
  {
    struct {
      ct_tracker_stats stats;
      double appended[4];
    } newer;
    memset(&newer, 0, sizeof newer);
    newer.stats.struct_size = sizeof newer;
    EXPECT_OK(ct_tracker_get_stats(g_a, &newer.stats));
    EXPECT(newer.stats.plans > 0);
  }
}

static void test_tracker_get_plan(void) {
  ct_plan_info plan, untouched;
  double line[3 * 32];
  section("ct_tracker_get_plan");
  memset(&untouched, 0x5A, sizeof untouched);
  untouched.struct_size = sizeof untouched;
  plan = untouched;
  EXPECT_ERROR(ct_tracker_get_plan(NULL, &plan, line, 32), CT_ERROR_INVALID_ARGUMENT, "tracker");
  EXPECT_ERROR(ct_tracker_get_plan(g_a, NULL, line, 32), CT_ERROR_INVALID_ARGUMENT, "out_plan");
  EXPECT_ERROR(ct_tracker_get_plan(g_a, &plan, NULL, 1), CT_ERROR_INVALID_ARGUMENT, "positions_out");
  EXPECT_ERROR(ct_tracker_get_plan(g_a, &plan, NULL, 0xFFFFFFFFu), CT_ERROR_INVALID_ARGUMENT, "positions_out");
  EXPECT(memcmp(&plan, &untouched, sizeof plan) == 0);
  plan.struct_size = untouched.struct_size = 0;
  EXPECT_ERROR2(ct_tracker_get_plan(g_a, &plan, line, 32), CT_ERROR_INVALID_ARGUMENT, "out_plan", "struct_size");
  EXPECT(memcmp(&plan, &untouched, sizeof plan) == 0);
  plan.struct_size = untouched.struct_size = sizeof plan - 1;
  EXPECT_ERROR2(ct_tracker_get_plan(g_a, &plan, NULL, 0), CT_ERROR_INVALID_ARGUMENT, "out_plan", "struct_size");
  EXPECT(memcmp(&plan, &untouched, sizeof plan) == 0);
  TWINS_UNCHANGED();
  /* Asking for the size first is valid. */
  memset(&plan, 0, sizeof plan);
  plan.struct_size = sizeof plan;
  EXPECT_OK(ct_tracker_get_plan(g_a, &plan, NULL, 0));
  EXPECT(plan.has_plan == 1 && plan.point_count == 21);
  /* A newer caller's larger struct is fine. */
  {
    struct {
      ct_plan_info plan;
      double appended[4];
    } newer;
    memset(&newer, 0, sizeof newer);
    newer.plan.struct_size = sizeof newer;
    EXPECT_OK(ct_tracker_get_plan(g_a, &newer.plan, line, 32));
    EXPECT(newer.plan.has_plan == 1);
  }
}

/* ---- Lifetimes ---------------------------------------------------------------------- */

static void test_lifetimes(void) {
  ct_context_desc desc;
  ct_context context = NULL;
  ct_scene scene = NULL;
  ct_tracker tracker = NULL;
  LogCapture log;
  uint32_t mesh = 0, instance = 0;
  double t[16];
  uint8_t classes[PROBE_RAYS];
  int f;

  section("ct_context_destroy with a live scene");
  memset(&log, 0, sizeof log);
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  desc.log_callback = capture_log;
  desc.log_user_data = &log;
  REQUIRE_OK(ct_context_create(&desc, &context));
  REQUIRE_OK(ct_scene_create(context, &scene));
  ct_context_destroy(context);
  EXPECT(log.destroy_reports == 1);
  /* The scene keeps working until it is destroyed itself. */
  EXPECT_OK(ct_scene_add_mesh(scene, kUnitCube, 8, kUnitCubeTriangles, 12, &mesh));
  ct_test_box_transform(t, -40, -1, -40, 40, 0, 40);
  EXPECT_OK(ct_scene_add_instance(scene, mesh, t, 0, &instance));
  EXPECT_OK(ct_scene_commit(scene));
  EXPECT_OK(ct_scene_classify_rays(scene, kProbeOrigins, kProbeTargets, PROBE_RAYS, classes));
  EXPECT(classes[4] == CT_RAY_OCCLUDED && classes[5] == CT_RAY_COLLIDED && classes[0] == CT_RAY_VISIBLE);

  section("a tracker keeps its scene alive");
  EXPECT_OK(ct_tracker_create(scene, kFastConfig, &tracker));
  ct_scene_destroy(scene);
  for (f = 1; f <= 20 && tracker; ++f) {
    ct_target_state target;
    ct_camera_pose pose;
    target_at(f, &target);
    init_pose(&pose);
    EXPECT_OK(ct_tracker_update(tracker, kDt, &target, &pose));
  }
  ct_tracker_destroy(tracker);
}

int main(void) {
  ct_target_state t;
  ct_camera_pose pose;

  setvbuf(stdout, NULL, _IOLBF, 0);
  memset(&g_log, 0, sizeof g_log);
  test_library();
  test_context();

  section("scene setup");
  build_scene();
  test_scene_create();
  test_scene_add_mesh();
  test_scene_remove_mesh();
  test_scene_add_instance();
  test_scene_set_transform();
  test_scene_set_instance_velocity();
  test_scene_remove_instance();
  test_scene_commit();
  test_scene_classify_rays();

  test_tracker_create();

  section("tracker twins");
  REQUIRE_OK(ct_tracker_create(g_scene, kFastConfig, &g_a));
  REQUIRE_OK(ct_tracker_create(g_scene, kFastConfig, &g_b));
  /* Refused before the first update: the first good update must still start A afresh. */
  target_at(1, &t);
  t.position[0] = NAN;
  init_pose(&pose);
  EXPECT_ERROR(ct_tracker_update(g_a, kDt, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "position");
  EXPECT_ERROR(ct_tracker_update(g_a, NAN, &t, &pose), CT_ERROR_INVALID_ARGUMENT, "dt");
  TWINS_UNCHANGED();
  TWINS_UNCHANGED();

  test_tracker_set_viewpoints();
  test_tracker_reset();
  test_tracker_update();
  test_tracker_set_prediction();
  test_tracker_set_predictor();
  test_tracker_get_stats();
  test_tracker_get_plan();

  section("tracker twins: the comparison had something to compare");
  {
    ct_tracker_stats stats;
    memset(&stats, 0, sizeof stats);
    stats.struct_size = sizeof stats;
    EXPECT_OK(ct_tracker_get_stats(g_a, &stats));
    EXPECT(stats.plans >= 5);
    EXPECT(stats.failed_plans == 0);
  }

  test_lifetimes();

  section("teardown");
  ct_tracker_destroy(g_a);
  ct_tracker_destroy(g_b);
  SCENE_UNCHANGED();
  ct_scene_destroy(g_scene);
  g_log.destroy_reports = 0;
  ct_context_destroy(g_context);
  /* Every refused create left no reference behind: nothing is reported as still alive. */
  EXPECT(g_log.destroy_reports == 0);

  printf("%d checks, %d failed\n", g_checks, g_failures);
  return g_failures == 0 ? 0 : 1;
}
