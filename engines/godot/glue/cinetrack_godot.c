/* SPDX-License-Identifier: MIT */
/*
 * The Godot 3 glue of cinetrack: a NativeScript class CinetrackCamera, attached to a
 * Camera, that steers that camera with a cinetrack tracker. It reaches cinetrack through
 * cinetrack.h only, as any host does.
 *
 * Each physics frame (_physics_process):
 *   1. the first frame, the static geometry is read once (scene_reader.gd's read_static)
 *      and added as one static instance; the tracker is created;
 *   2. every moving body (read_bodies) is a DYNAMIC instance: its transform is set, its
 *      velocity given (the body's own, or derived from the change of its origin since the
 *      last frame); bodies gone from the scene are removed;
 *   3. the scene is committed, the tracker updated with the physics step, and the
 *      camera's global transform set from the pose.
 * Godot's front faces are clockwise seen from outside, cinetrack's counter-clockwise:
 * every triangle read from Godot is reversed here, once.
 *
 * Threads: every call comes on Godot's main thread. An error stops the camera where it
 * is, prints the reason once through Godot's error log and is kept for get_stats().
 */
/* clock_gettime is POSIX, outside strict C99. */
#define _POSIX_C_SOURCE 199309L

#include <gdnative_api_struct.gen.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cinetrack/cinetrack.h"

static const godot_gdnative_core_api_struct* api;
static const godot_gdnative_ext_nativescript_api_struct* nsapi;
static godot_method_bind* mb_set_global_transform;

#define READER_PATH "res://addons/cinetrack/scene_reader.gd"

enum {
  PROP_TARGET,
  PROP_TARGET_OFFSET,
  PROP_TARGET_RADIUS,
  PROP_CONFIG_JSON,
  PROP_BACKEND,
  PROP_SCENE_LAYERS,
  PROP_COUNT
};

typedef struct body {
  int64_t key;
  uint32_t mesh;
  uint32_t instance;
  double origin[3];
  int seen;
} body;

typedef struct camera_data {
  godot_variant props[PROP_COUNT];
  godot_variant reader;
  int has_reader;
  ct_context context;
  ct_scene scene;
  ct_tracker tracker;
  body* bodies;
  size_t body_count, body_capacity;
  double target_prev[3];
  int has_target_prev;
  double last_update_ms, total_update_ms;
  uint64_t updates;
  uint32_t static_triangles;
  uint32_t static_mesh, static_instance; /* 0 while there is none */
  int refresh_static;                    /* read the static geometry again next frame */
  int failed;
  char error[512];
} camera_data;

/* ---- small helpers ---------------------------------------------------------------- */

static godot_variant variant_string(const char* s) {
  godot_string gs = api->godot_string_chars_to_utf8(s);
  godot_variant v;
  api->godot_variant_new_string(&v, &gs);
  api->godot_string_destroy(&gs);
  return v;
}

/* A variant's text as a malloc'd UTF-8 string (NULL when out of memory). */
static char* variant_text(const godot_variant* v) {
  godot_string gs = api->godot_variant_as_string(v);
  godot_char_string cs = api->godot_string_utf8(&gs);
  const char* text = api->godot_char_string_get_data(&cs);
  const size_t n = strlen(text);
  char* copy = malloc(n + 1);
  if (copy) memcpy(copy, text, n + 1);
  api->godot_char_string_destroy(&cs);
  api->godot_string_destroy(&gs);
  return copy;
}

static void fail(camera_data* d, const char* what) {
  if (d->failed) return;
  d->failed = 1;
  snprintf(d->error, sizeof d->error, "CinetrackCamera: %s", what);
  api->godot_print_error(d->error, "_physics_process", __FILE__, __LINE__);
}

static int check(camera_data* d, ct_status s, const char* call) {
  if (s == CT_OK) return 1;
  char msg[400];
  snprintf(msg, sizeof msg, "%s: %s (%s)", call, ct_status_name(s), ct_last_error_message());
  fail(d, msg);
  return 0;
}

/* Calls a method of the scene reader with the camera as its one argument. */
static godot_variant call_reader(camera_data* d, godot_object* owner, const char* method) {
  godot_string name = api->godot_string_chars_to_utf8(method);
  godot_variant self;
  api->godot_variant_new_object(&self, owner);
  const godot_variant* args[1] = {&self};
  godot_variant_call_error err;
  godot_variant r = api->godot_variant_call(&d->reader, &name, args, 1, &err);
  api->godot_variant_destroy(&self);
  api->godot_string_destroy(&name);
  if (err.error != GODOT_CALL_ERROR_CALL_OK) {
    char msg[160];
    snprintf(msg, sizeof msg, "the scene reader's %s failed (call error %d)", method,
             (int)err.error);
    fail(d, msg);
  }
  return r;
}

static int load_reader(camera_data* d) {
  godot_object* loader = api->godot_global_get_singleton("ResourceLoader");
  godot_variant vloader, path, script;
  api->godot_variant_new_object(&vloader, loader);
  path = variant_string(READER_PATH);
  const godot_variant* args[1] = {&path};
  godot_variant_call_error err;
  godot_string load = api->godot_string_chars_to_utf8("load");
  script = api->godot_variant_call(&vloader, &load, args, 1, &err);
  api->godot_string_destroy(&load);
  api->godot_variant_destroy(&path);
  api->godot_variant_destroy(&vloader);
  if (err.error != GODOT_CALL_ERROR_CALL_OK ||
      api->godot_variant_get_type(&script) != GODOT_VARIANT_TYPE_OBJECT) {
    api->godot_variant_destroy(&script);
    fail(d, "cannot load " READER_PATH);
    return 0;
  }
  godot_string snew = api->godot_string_chars_to_utf8("new");
  d->reader = api->godot_variant_call(&script, &snew, NULL, 0, &err);
  api->godot_string_destroy(&snew);
  api->godot_variant_destroy(&script);
  d->has_reader = 1;
  if (err.error != GODOT_CALL_ERROR_CALL_OK) {
    fail(d, "cannot instance " READER_PATH);
    return 0;
  }
  return 1;
}

/* Triangles as Godot gives them (clockwise from outside) into a cinetrack mesh. */
static int add_mesh(camera_data* d, const godot_pool_vector3_array* tris, uint32_t* out_mesh,
                    uint32_t* out_triangles) {
  const godot_int n = api->godot_pool_vector3_array_size(tris);
  const uint32_t triangles = (uint32_t)(n / 3);
  *out_triangles = triangles;
  if (triangles == 0) return 1;
  float* xyz = malloc(sizeof(float) * 9 * triangles);
  uint32_t* idx = malloc(sizeof(uint32_t) * 3 * triangles);
  if (!xyz || !idx) {
    free(xyz);
    free(idx);
    fail(d, "out of memory reading geometry");
    return 0;
  }
  godot_pool_vector3_array_read_access* r = api->godot_pool_vector3_array_read(tris);
  const godot_vector3* p = api->godot_pool_vector3_array_read_access_ptr(r);
  for (uint32_t i = 0; i < 3 * triangles; ++i) {
    xyz[3 * i + 0] = api->godot_vector3_get_axis(&p[i], GODOT_VECTOR3_AXIS_X);
    xyz[3 * i + 1] = api->godot_vector3_get_axis(&p[i], GODOT_VECTOR3_AXIS_Y);
    xyz[3 * i + 2] = api->godot_vector3_get_axis(&p[i], GODOT_VECTOR3_AXIS_Z);
  }
  api->godot_pool_vector3_array_read_access_destroy(r);
  for (uint32_t t = 0; t < triangles; ++t) { /* reversed winding */
    idx[3 * t + 0] = 3 * t + 0;
    idx[3 * t + 1] = 3 * t + 2;
    idx[3 * t + 2] = 3 * t + 1;
  }
  const int ok = check(d, ct_scene_add_mesh(d->scene, xyz, 3 * triangles, idx, triangles, out_mesh),
                       "ct_scene_add_mesh");
  free(xyz);
  free(idx);
  return ok;
}

/* A Godot Transform as cinetrack's column-major 4x4. */
static void to_matrix(const godot_transform* t, double m[16]) {
  godot_basis b = api->godot_transform_get_basis(t);
  godot_vector3 o = api->godot_transform_get_origin(t);
  for (int c = 0; c < 3; ++c) {
    godot_vector3 axis = api->godot_basis_get_axis(&b, c);
    m[4 * c + 0] = api->godot_vector3_get_axis(&axis, GODOT_VECTOR3_AXIS_X);
    m[4 * c + 1] = api->godot_vector3_get_axis(&axis, GODOT_VECTOR3_AXIS_Y);
    m[4 * c + 2] = api->godot_vector3_get_axis(&axis, GODOT_VECTOR3_AXIS_Z);
    m[4 * c + 3] = 0.0;
  }
  m[12] = api->godot_vector3_get_axis(&o, GODOT_VECTOR3_AXIS_X);
  m[13] = api->godot_vector3_get_axis(&o, GODOT_VECTOR3_AXIS_Y);
  m[14] = api->godot_vector3_get_axis(&o, GODOT_VECTOR3_AXIS_Z);
  m[15] = 1.0;
}

static void vec3(const godot_variant* v, double out[3]) {
  godot_vector3 g = api->godot_variant_as_vector3(v);
  out[0] = api->godot_vector3_get_axis(&g, GODOT_VECTOR3_AXIS_X);
  out[1] = api->godot_vector3_get_axis(&g, GODOT_VECTOR3_AXIS_Y);
  out[2] = api->godot_vector3_get_axis(&g, GODOT_VECTOR3_AXIS_Z);
}

static double now_ms(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/* ---- the frame's steps -------------------------------------------------------------- */

/* Reads the static geometry into one static instance, replacing what an earlier read
 * added (refresh_static). */
static int read_static(camera_data* d, godot_object* owner) {
  if (d->static_instance) {
    if (!check(d, ct_scene_remove_instance(d->scene, d->static_instance),
               "ct_scene_remove_instance"))
      return 0;
    d->static_instance = 0;
  }
  if (d->static_mesh) {
    if (!check(d, ct_scene_remove_mesh(d->scene, d->static_mesh), "ct_scene_remove_mesh")) return 0;
    d->static_mesh = 0;
  }
  godot_variant vs = call_reader(d, owner, "read_static");
  if (d->failed) {
    api->godot_variant_destroy(&vs);
    return 0;
  }
  godot_pool_vector3_array tris = api->godot_variant_as_pool_vector3_array(&vs);
  api->godot_variant_destroy(&vs);
  const int ok = add_mesh(d, &tris, &d->static_mesh, &d->static_triangles);
  api->godot_pool_vector3_array_destroy(&tris);
  if (!ok) return 0;
  if (d->static_triangles == 0) return 1;
  const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  return check(d, ct_scene_add_instance(d->scene, d->static_mesh, identity, 0, &d->static_instance),
               "ct_scene_add_instance");
}

/* Context, scene with the static geometry, tracker. */
static int setup(camera_data* d, godot_object* owner) {
  if (!load_reader(d)) return 0;
  ct_context_desc desc;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = (int32_t)api->godot_variant_as_int(&d->props[PROP_BACKEND]);
  if (!check(d, ct_context_create(&desc, &d->context), "ct_context_create")) return 0;
  if (!check(d, ct_scene_create(d->context, &d->scene), "ct_scene_create")) return 0;

  if (!read_static(d, owner)) return 0;

  /* The config: the node's JSON with the target sphere's properties put first (so the
   * properties are what counts unless the JSON gives a "target" object itself, which then
   * replaces them whole). */
  char* user = variant_text(&d->props[PROP_CONFIG_JSON]);
  if (!user) {
    fail(d, "out of memory reading config_json");
    return 0;
  }
  const char* body = user;
  while (*body == ' ' || *body == '\n' || *body == '\t' || *body == '\r') ++body;
  if (*body != '\0' && *body != '{') {
    free(user);
    fail(d, "config_json must be empty or a JSON object");
    return 0;
  }
  const char* rest = *body == '{' ? body + 1 : "}";
  while (*rest == ' ' || *rest == '\n' || *rest == '\t' || *rest == '\r') ++rest;
  double offset[3];
  vec3(&d->props[PROP_TARGET_OFFSET], offset);
  const double radius = api->godot_variant_as_real(&d->props[PROP_TARGET_RADIUS]);
  const size_t capacity = strlen(rest) + 160;
  char* config = malloc(capacity);
  if (!config) {
    free(user);
    fail(d, "out of memory composing the config");
    return 0;
  }
  snprintf(config, capacity,
           "{\"target\": {\"offset_m\": [%.9g, %.9g, %.9g], \"radius_m\": %.9g}%s%s", offset[0],
           offset[1], offset[2], radius, *rest == '}' ? "" : ", ", rest);
  free(user);
  const int ok = check(d, ct_tracker_create(d->scene, config, &d->tracker), "ct_tracker_create");
  free(config);
  return ok;
}

static body* find_body(camera_data* d, int64_t key) {
  for (size_t i = 0; i < d->body_count; ++i)
    if (d->bodies[i].key == key) return &d->bodies[i];
  return NULL;
}

/* One moving body: [key, local triangles, global Transform, linear velocity or null,
 * angular velocity or null]. */
static int update_body(camera_data* d, const godot_array* entry, double dt) {
  godot_variant vkey = api->godot_array_get(entry, 0), vtris = api->godot_array_get(entry, 1),
                vxf = api->godot_array_get(entry, 2), vlin = api->godot_array_get(entry, 3),
                vang = api->godot_array_get(entry, 4);
  const int64_t key = api->godot_variant_as_int(&vkey);
  godot_transform xf = api->godot_variant_as_transform(&vxf);
  double m[16];
  to_matrix(&xf, m);
  body* b = find_body(d, key);
  int ok = 1;
  if (!b) {
    godot_pool_vector3_array tris = api->godot_variant_as_pool_vector3_array(&vtris);
    uint32_t mesh = 0, triangles = 0;
    ok = add_mesh(d, &tris, &mesh, &triangles);
    api->godot_pool_vector3_array_destroy(&tris);
    if (ok && triangles > 0) {
      if (d->body_count == d->body_capacity) {
        size_t cap = d->body_capacity ? 2 * d->body_capacity : 16;
        body* grown = realloc(d->bodies, cap * sizeof *grown);
        if (!grown) {
          fail(d, "out of memory tracking bodies");
          ok = 0;
        } else {
          d->bodies = grown;
          d->body_capacity = cap;
        }
      }
      if (ok) {
        b = &d->bodies[d->body_count++];
        memset(b, 0, sizeof *b);
        b->key = key;
        b->mesh = mesh;
        ok = check(d, ct_scene_add_instance(d->scene, mesh, m, CT_INSTANCE_DYNAMIC, &b->instance),
                   "ct_scene_add_instance");
        memcpy(b->origin, m + 12, sizeof b->origin);
      }
    }
  } else {
    ok = check(d, ct_scene_set_transform(d->scene, b->instance, m), "ct_scene_set_transform");
  }
  if (ok && b) {
    b->seen = 1;
    double lin[3] = {0, 0, 0}, ang[3] = {0, 0, 0};
    const int has_ang = api->godot_variant_get_type(&vang) == GODOT_VARIANT_TYPE_VECTOR3;
    if (api->godot_variant_get_type(&vlin) == GODOT_VARIANT_TYPE_VECTOR3) {
      vec3(&vlin, lin);
    } else if (dt > 0) { /* a body without a velocity of its own: from its motion */
      for (int k = 0; k < 3; ++k) lin[k] = (m[12 + k] - b->origin[k]) / dt;
    }
    if (has_ang) vec3(&vang, ang);
    memcpy(b->origin, m + 12, sizeof b->origin);
    ok = check(d, ct_scene_set_instance_velocity(d->scene, b->instance, lin, has_ang ? ang : NULL),
               "ct_scene_set_instance_velocity");
  }
  api->godot_variant_destroy(&vkey);
  api->godot_variant_destroy(&vtris);
  api->godot_variant_destroy(&vxf);
  api->godot_variant_destroy(&vlin);
  api->godot_variant_destroy(&vang);
  return ok;
}

static int update_bodies(camera_data* d, godot_object* owner, double dt) {
  for (size_t i = 0; i < d->body_count; ++i) d->bodies[i].seen = 0;
  godot_variant vb = call_reader(d, owner, "read_bodies");
  if (d->failed) {
    api->godot_variant_destroy(&vb);
    return 0;
  }
  godot_array list = api->godot_variant_as_array(&vb);
  api->godot_variant_destroy(&vb);
  const godot_int n = api->godot_array_size(&list);
  int ok = 1;
  for (godot_int i = 0; ok && i < n; ++i) {
    godot_variant ve = api->godot_array_get(&list, i);
    godot_array entry = api->godot_variant_as_array(&ve);
    ok = api->godot_array_size(&entry) == 5 ? update_body(d, &entry, dt)
                                            : (fail(d, "bad body entry"), 0);
    api->godot_array_destroy(&entry);
    api->godot_variant_destroy(&ve);
  }
  api->godot_array_destroy(&list);
  for (size_t i = 0; ok && i < d->body_count;) { /* bodies gone from the scene */
    if (d->bodies[i].seen) {
      ++i;
      continue;
    }
    ok = check(d, ct_scene_remove_instance(d->scene, d->bodies[i].instance),
               "ct_scene_remove_instance") &&
         check(d, ct_scene_remove_mesh(d->scene, d->bodies[i].mesh), "ct_scene_remove_mesh");
    d->bodies[i] = d->bodies[--d->body_count];
  }
  return ok;
}

static void apply_pose(godot_object* owner, const ct_camera_pose* pose) {
  godot_quat q;
  api->godot_quat_new(&q, (godot_real)pose->orientation[0], (godot_real)pose->orientation[1],
                      (godot_real)pose->orientation[2], (godot_real)pose->orientation[3]);
  godot_basis basis;
  api->godot_basis_new_with_euler_quat(&basis, &q);
  godot_vector3 origin;
  api->godot_vector3_new(&origin, (godot_real)pose->position[0], (godot_real)pose->position[1],
                         (godot_real)pose->position[2]);
  godot_transform t;
  api->godot_transform_new(&t, &basis, &origin);
  const void* args[1] = {&t};
  api->godot_method_bind_ptrcall(mb_set_global_transform, owner, args, NULL);
}

static void physics_frame(camera_data* d, godot_object* owner, double dt) {
  if (d->failed) return;
  if (!d->tracker && !setup(d, owner)) return;
  if (d->refresh_static) {
    d->refresh_static = 0;
    if (!read_static(d, owner)) return;
  }
  if (!update_bodies(d, owner, dt)) return;
  if (!check(d, ct_scene_commit(d->scene), "ct_scene_commit")) return;

  godot_variant vt = call_reader(d, owner, "read_target");
  const int has_target = api->godot_variant_get_type(&vt) == GODOT_VARIANT_TYPE_VECTOR3;
  double pos[3] = {0, 0, 0};
  if (has_target) vec3(&vt, pos);
  api->godot_variant_destroy(&vt);
  if (d->failed) return;
  if (!has_target) {
    fail(d, "the target property names no Spatial node");
    return;
  }
  ct_target_state target;
  memset(&target, 0, sizeof target);
  target.struct_size = sizeof target;
  for (int k = 0; k < 3; ++k) {
    target.position[k] = pos[k];
    target.velocity[k] = d->has_target_prev && dt > 0 ? (pos[k] - d->target_prev[k]) / dt : 0.0;
    target.desired_velocity[k] = target.velocity[k];
    d->target_prev[k] = pos[k];
  }
  d->has_target_prev = 1;

  ct_camera_pose pose;
  memset(&pose, 0, sizeof pose);
  pose.struct_size = sizeof pose;
  const double t0 = now_ms();
  const ct_status s = ct_tracker_update(d->tracker, dt, &target, &pose);
  d->last_update_ms = now_ms() - t0;
  d->total_update_ms += d->last_update_ms;
  ++d->updates;
  if (!check(d, s, "ct_tracker_update")) return;
  apply_pose(owner, &pose);
}

/* ---- NativeScript surface ----------------------------------------------------------- */

static void* camera_new(godot_object* owner, void* method_data) {
  (void)owner;
  (void)method_data;
  camera_data* d = calloc(1, sizeof *d);
  if (!d) return NULL;
  godot_string empty = api->godot_string_chars_to_utf8("");
  godot_node_path np;
  api->godot_node_path_new(&np, &empty);
  api->godot_variant_new_node_path(&d->props[PROP_TARGET], &np);
  api->godot_node_path_destroy(&np);
  api->godot_string_destroy(&empty);
  godot_vector3 offset;
  api->godot_vector3_new(&offset, 0.0f, 1.2f, 0.0f);
  api->godot_variant_new_vector3(&d->props[PROP_TARGET_OFFSET], &offset);
  api->godot_variant_new_real(&d->props[PROP_TARGET_RADIUS], 0.4);
  d->props[PROP_CONFIG_JSON] = variant_string("");
  api->godot_variant_new_int(&d->props[PROP_BACKEND], CT_BACKEND_AUTO);
  api->godot_variant_new_int(&d->props[PROP_SCENE_LAYERS], 1);
  return d;
}

static void camera_delete(godot_object* owner, void* method_data, void* user_data) {
  (void)owner;
  (void)method_data;
  camera_data* d = user_data;
  if (!d) return;
  ct_tracker_destroy(d->tracker);
  ct_scene_destroy(d->scene);
  ct_context_destroy(d->context);
  for (int i = 0; i < PROP_COUNT; ++i) api->godot_variant_destroy(&d->props[i]);
  if (d->has_reader) api->godot_variant_destroy(&d->reader);
  free(d->bodies);
  free(d);
}

static godot_variant m_physics_process(godot_object* owner, void* md, void* ud, int argc,
                                       godot_variant** argv) {
  (void)md;
  godot_variant nil;
  api->godot_variant_new_nil(&nil);
  if (argc == 1) physics_frame(ud, owner, api->godot_variant_as_real(argv[0]));
  return nil;
}

static void dict_set(godot_dictionary* dict, const char* key, godot_variant* value) {
  godot_variant k = variant_string(key);
  api->godot_dictionary_set(dict, &k, value);
  api->godot_variant_destroy(&k);
  api->godot_variant_destroy(value);
}

static void dict_real(godot_dictionary* dict, const char* key, double x) {
  godot_variant v;
  api->godot_variant_new_real(&v, x);
  dict_set(dict, key, &v);
}

/* refresh_static(): the static geometry is read again at the next physics frame, for a
 * level whose static bodies changed. */
static godot_variant m_refresh_static(godot_object* owner, void* md, void* ud, int argc,
                                      godot_variant** argv) {
  (void)owner;
  (void)md;
  (void)argc;
  (void)argv;
  ((camera_data*)ud)->refresh_static = 1;
  godot_variant nil;
  api->godot_variant_new_nil(&nil);
  return nil;
}

/* get_stats() -> Dictionary: the tracker's counters and the glue's own figures. */
static godot_variant m_get_stats(godot_object* owner, void* md, void* ud, int argc,
                                 godot_variant** argv) {
  (void)owner;
  (void)md;
  (void)argc;
  (void)argv;
  camera_data* d = ud;
  godot_dictionary dict;
  api->godot_dictionary_new(&dict);
  godot_variant err = variant_string(d->error);
  dict_set(&dict, "error", &err);
  dict_real(&dict, "last_update_ms", d->last_update_ms);
  dict_real(&dict, "mean_update_ms", d->updates ? d->total_update_ms / (double)d->updates : 0.0);
  dict_real(&dict, "updates", (double)d->updates);
  dict_real(&dict, "static_triangles", d->static_triangles);
  dict_real(&dict, "bodies", (double)d->body_count);
  ct_tracker_stats s;
  memset(&s, 0, sizeof s);
  s.struct_size = sizeof s;
  if (d->tracker && ct_tracker_get_stats(d->tracker, &s) == CT_OK) {
    dict_real(&dict, "backend", s.backend);
    dict_real(&dict, "plans", (double)s.plans);
    dict_real(&dict, "dropped_plans", (double)s.dropped_plans);
    dict_real(&dict, "failed_plans", (double)s.failed_plans);
    dict_real(&dict, "last_plan_ms", s.last_plan_ms);
    dict_real(&dict, "time", s.time);
    dict_real(&dict, "best_cost", s.best_cost);
    dict_real(&dict, "goal_viewpoint", s.goal_viewpoint);
    dict_real(&dict, "async_waits", (double)s.async_waits);
    dict_real(&dict, "teleport_cuts", (double)s.teleport_cuts);
    dict_real(&dict, "long_frame_cuts", (double)s.long_frame_cuts);
    dict_real(&dict, "lost_camera_cuts", (double)s.lost_camera_cuts);
  }
  godot_variant r;
  api->godot_variant_new_dictionary(&r, &dict);
  api->godot_dictionary_destroy(&dict);
  return r;
}

/* get_plan() -> PoolVector3Array: the played plan's track, for drawing. */
static godot_variant m_get_plan(godot_object* owner, void* md, void* ud, int argc,
                                godot_variant** argv) {
  (void)owner;
  (void)md;
  (void)argc;
  (void)argv;
  camera_data* d = ud;
  godot_pool_vector3_array arr;
  api->godot_pool_vector3_array_new(&arr);
  ct_plan_info info;
  memset(&info, 0, sizeof info);
  info.struct_size = sizeof info;
  if (d->tracker && ct_tracker_get_plan(d->tracker, &info, NULL, 0) == CT_OK && info.has_plan &&
      info.point_count > 0) {
    double* pts = malloc(sizeof(double) * 3 * info.point_count);
    const uint32_t cap = info.point_count;
    if (pts && ct_tracker_get_plan(d->tracker, &info, pts, cap) == CT_OK) {
      for (uint32_t i = 0; i < cap && i < info.point_count; ++i) {
        godot_vector3 v;
        api->godot_vector3_new(&v, (godot_real)pts[3 * i], (godot_real)pts[3 * i + 1],
                               (godot_real)pts[3 * i + 2]);
        api->godot_pool_vector3_array_append(&arr, &v);
      }
    }
    free(pts);
  }
  godot_variant r;
  api->godot_variant_new_pool_vector3_array(&r, &arr);
  api->godot_pool_vector3_array_destroy(&arr);
  return r;
}

/* classify_rays(origins, targets) -> PoolByteArray of ct_ray_class per segment, against
 * the last committed scene (empty before the first physics frame or on mismatch). */
static godot_variant m_classify_rays(godot_object* owner, void* md, void* ud, int argc,
                                     godot_variant** argv) {
  (void)owner;
  (void)md;
  camera_data* d = ud;
  godot_pool_byte_array out;
  api->godot_pool_byte_array_new(&out);
  if (argc == 2 && d->scene) {
    godot_pool_vector3_array o = api->godot_variant_as_pool_vector3_array(argv[0]);
    godot_pool_vector3_array t = api->godot_variant_as_pool_vector3_array(argv[1]);
    const godot_int n = api->godot_pool_vector3_array_size(&o);
    if (n > 0 && n == api->godot_pool_vector3_array_size(&t)) {
      float* fo = malloc(sizeof(float) * 3 * (size_t)n);
      float* ft = malloc(sizeof(float) * 3 * (size_t)n);
      uint8_t* cls = malloc((size_t)n);
      if (fo && ft && cls) {
        for (godot_int i = 0; i < n; ++i) {
          godot_vector3 a = api->godot_pool_vector3_array_get(&o, i),
                        b = api->godot_pool_vector3_array_get(&t, i);
          for (int k = 0; k < 3; ++k) {
            fo[3 * i + k] = api->godot_vector3_get_axis(&a, (godot_vector3_axis)k);
            ft[3 * i + k] = api->godot_vector3_get_axis(&b, (godot_vector3_axis)k);
          }
        }
        if (ct_scene_classify_rays(d->scene, fo, ft, (uint32_t)n, cls) == CT_OK)
          for (godot_int i = 0; i < n; ++i) api->godot_pool_byte_array_append(&out, cls[i]);
      }
      free(fo);
      free(ft);
      free(cls);
    }
    api->godot_pool_vector3_array_destroy(&o);
    api->godot_pool_vector3_array_destroy(&t);
  }
  godot_variant r;
  api->godot_variant_new_pool_byte_array(&r, &out);
  api->godot_pool_byte_array_destroy(&out);
  return r;
}

static void prop_set(godot_object* owner, void* md, void* ud, godot_variant* value) {
  (void)owner;
  camera_data* d = ud;
  const int i = (int)(intptr_t)md;
  api->godot_variant_destroy(&d->props[i]);
  api->godot_variant_new_copy(&d->props[i], value);
}

static godot_variant prop_get(godot_object* owner, void* md, void* ud) {
  (void)owner;
  camera_data* d = ud;
  godot_variant r;
  api->godot_variant_new_copy(&r, &d->props[(int)(intptr_t)md]);
  return r;
}

static void register_property(void* handle, const char* name, int index, godot_variant_type type,
                              godot_property_hint hint, const char* hint_string) {
  camera_data* tmp = camera_new(NULL, NULL);
  godot_property_attributes attr;
  memset(&attr, 0, sizeof attr);
  attr.rset_type = GODOT_METHOD_RPC_MODE_DISABLED;
  attr.type = type;
  attr.hint = hint;
  attr.hint_string = api->godot_string_chars_to_utf8(hint_string);
  attr.usage = GODOT_PROPERTY_USAGE_DEFAULT;
  api->godot_variant_new_copy(&attr.default_value, &tmp->props[index]);
  godot_property_set_func set = {NULL, NULL, NULL};
  set.set_func = prop_set;
  set.method_data = (void*)(intptr_t)index;
  godot_property_get_func get = {NULL, NULL, NULL};
  get.get_func = prop_get;
  get.method_data = (void*)(intptr_t)index;
  nsapi->godot_nativescript_register_property(handle, "CinetrackCamera", name, &attr, set, get);
  api->godot_variant_destroy(&attr.default_value);
  api->godot_string_destroy(&attr.hint_string);
  camera_delete(NULL, NULL, tmp);
}

static void register_method(void* handle, const char* name,
                            godot_variant (*fn)(godot_object*, void*, void*, int,
                                                godot_variant**)) {
  godot_instance_method m = {NULL, NULL, NULL};
  m.method = fn;
  godot_method_attributes attr = {GODOT_METHOD_RPC_MODE_DISABLED};
  nsapi->godot_nativescript_register_method(handle, "CinetrackCamera", name, attr, m);
}

void GDN_EXPORT godot_gdnative_init(godot_gdnative_init_options* options) {
  api = options->api_struct;
  for (unsigned i = 0; i < api->num_extensions; ++i)
    if (api->extensions[i]->type == GDNATIVE_EXT_NATIVESCRIPT)
      nsapi = (const godot_gdnative_ext_nativescript_api_struct*)api->extensions[i];
}

void GDN_EXPORT godot_gdnative_terminate(godot_gdnative_terminate_options* options) {
  (void)options;
  api = NULL;
  nsapi = NULL;
}

void GDN_EXPORT godot_nativescript_init(void* handle) {
  mb_set_global_transform = api->godot_method_bind_get_method("Spatial", "set_global_transform");
  godot_instance_create_func create = {NULL, NULL, NULL};
  create.create_func = camera_new;
  godot_instance_destroy_func destroy = {NULL, NULL, NULL};
  destroy.destroy_func = camera_delete;
  nsapi->godot_nativescript_register_class(handle, "CinetrackCamera", "Camera", create, destroy);
  register_method(handle, "_physics_process", m_physics_process);
  register_method(handle, "get_stats", m_get_stats);
  register_method(handle, "get_plan", m_get_plan);
  register_method(handle, "classify_rays", m_classify_rays);
  register_method(handle, "refresh_static", m_refresh_static);
  register_property(handle, "target", PROP_TARGET, GODOT_VARIANT_TYPE_NODE_PATH,
                    GODOT_PROPERTY_HINT_NONE, "");
  register_property(handle, "target_offset", PROP_TARGET_OFFSET, GODOT_VARIANT_TYPE_VECTOR3,
                    GODOT_PROPERTY_HINT_NONE, "");
  register_property(handle, "target_radius", PROP_TARGET_RADIUS, GODOT_VARIANT_TYPE_REAL,
                    GODOT_PROPERTY_HINT_RANGE, "0.01,10,0.01");
  register_property(handle, "config_json", PROP_CONFIG_JSON, GODOT_VARIANT_TYPE_STRING,
                    GODOT_PROPERTY_HINT_MULTILINE_TEXT, "");
  register_property(handle, "backend", PROP_BACKEND, GODOT_VARIANT_TYPE_INT,
                    GODOT_PROPERTY_HINT_ENUM, "Auto,Embree,Vulkan RT");
  register_property(handle, "scene_layers", PROP_SCENE_LAYERS, GODOT_VARIANT_TYPE_INT,
                    GODOT_PROPERTY_HINT_LAYERS_3D_PHYSICS, "");
}
