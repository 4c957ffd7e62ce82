/* SPDX-License-Identifier: MIT */
/* The reliability contract driven through the C ABI as a host would: inputs the library
 * accepts never abort it, every pose stays finite and near the target, bad values are
 * refused with short messages, and async plans keep coming when the host's clock runs
 * faster than the wall clock. Each case names the failure it guards against.
 *
 *   cinetrack_c_reliability_host [case]   runs every case, or the one named */
#define _POSIX_C_SOURCE 199309L

#include <math.h>
#include <stdlib.h>
#include <time.h>

#include "c_test_support.h"

/* The tracker's reach: twice the larger of costs.distance_range_m's max (8 m by default) and the
 * farthest viewpoint; the camera stays within it outside one horizon after a cut. */
static double reach_limit(double distance_max, double farthest_viewpoint) {
  return 2.0 * (distance_max > farthest_viewpoint ? distance_max : farthest_viewpoint);
}

static int make_world(ct_context* context, ct_scene* scene) {
  ct_context_desc desc;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  desc.worker_threads = 2;
  CHECK(ct_context_create(&desc, context));
  CHECK(ct_scene_create(*context, scene));
  uint32_t mesh = 0, instance = 0;
  CHECK(ct_scene_add_mesh(*scene, kUnitCube, 8, kUnitCubeTriangles, 12, &mesh));
  double t[16];
  ct_test_box_transform(t, -300, -1, -300, 300, 0, 300); /* the ground, past every walk */
  CHECK(ct_scene_add_instance(*scene, mesh, t, 0, &instance));
  /* A wall beside the path, so that plans have something to avoid. */
  ct_test_box_transform(t, 3, 0, -40, 4, 3, 40);
  CHECK(ct_scene_add_instance(*scene, mesh, t, 0, &instance));
  CHECK(ct_scene_commit(*scene));
  return 0;
}

static void walking_target(ct_target_state* t, double time, double speed) {
  memset(t, 0, sizeof *t);
  t->struct_size = sizeof *t;
  t->position[2] = -speed * time;
  t->velocity[2] = -speed;
  t->desired_velocity[2] = -speed;
}

static double distance_to_centre(const ct_camera_pose* pose, const ct_target_state* t,
                                 double offset_y) {
  const double dx = pose->position[0] - t->position[0];
  const double dy = pose->position[1] - (t->position[1] + offset_y);
  const double dz = pose->position[2] - t->position[2];
  return sqrt(dx * dx + dy * dy + dz * dz);
}

static int pose_finite(const ct_camera_pose* p) {
  for (int i = 0; i < 3; ++i)
    if (!isfinite(p->position[i]) || !isfinite(p->look_at[i])) return 0;
  for (int i = 0; i < 4; ++i)
    if (!isfinite(p->orientation[i])) return 0;
  return 1;
}

/* Walks the target at 1.5 m/s for frames updates: the first of dt 0, the rest of dt.
 * Checks every pose is finite; returns the camera's farthest distance from the target
 * sphere's centre from frame skip on, or a negative number when an update failed. */
static double walk(ct_tracker tracker, int frames, double dt, int skip) {
  ct_target_state target;
  ct_camera_pose pose;
  pose.struct_size = sizeof pose;
  double time = 0, farthest = 0;
  for (int f = 0; f < frames; ++f) {
    walking_target(&target, time, 1.5);
    const ct_status s = ct_tracker_update(tracker, f == 0 ? 0.0 : dt, &target, &pose);
    if (s != CT_OK) {
      fprintf(stderr, "update %d failed: %s (%s)\n", f, ct_status_name(s), ct_last_error_message());
      return -1;
    }
    time += f == 0 ? 0.0 : dt;
    EXPECT(pose_finite(&pose));
    const double d = distance_to_centre(&pose, &target, 1.2);
    if (f >= skip && d > farthest) farthest = d;
  }
  return farthest;
}

static void close_world(ct_tracker tracker, ct_scene scene, ct_context context) {
  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
}

/* 1: viewpoint distances of 1e19 and 1e30 were accepted, and the next update aborted. */
static int huge_viewpoint_distances(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 200}, \"threads\": {\"async\": false}}", &tracker));
  const double distances[] = {1e19, 1e30, 1001.0};
  for (int i = 0; i < 3; ++i) {
    const double viewpoints[3] = {distances[i], 20, 0};
    EXPECT(ct_tracker_set_viewpoints(tracker, viewpoints, 1) == CT_ERROR_INVALID_ARGUMENT);
    EXPECT(strstr(ct_last_error_message(), "distance") != NULL);
  }
  const double largest[3] = {1000.0, 20, 0};
  EXPECT(ct_tracker_set_viewpoints(tracker, largest, 1) == CT_OK);
  EXPECT(walk(tracker, 30, 1.0 / 60.0, 0) >= 0);
  close_world(tracker, scene, context);
  return 0;
}

/* 2: frames of 10, 30 and 60 s (inside the documented 0..60) drove the camera away
 * exponentially in sync mode and aborted; in async mode they left it hundreds of metres
 * off. Each long frame is a cut now, and the camera stays within reach. */
static int long_frames(int async, double dt) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  ct_tracker tracker;
  CHECK(ct_tracker_create(
      scene, async ? "{\"tracks\": {\"count\": 300}, \"threads\": {\"async\": true}}" : "{\"tracks\": {\"count\": 300}, \"threads\": {\"async\": false}}",
      &tracker));
  const double worst = walk(tracker, 16, dt, 0);
  ct_tracker_stats stats;
  memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  CHECK(ct_tracker_get_stats(tracker, &stats));
  printf("long frames (%s, dt %.0f s): farthest %.3g m, long-frame cuts %llu\n",
         async ? "async" : "sync", dt, worst, (unsigned long long)stats.long_frame_cuts);
  EXPECT(worst >= 0 && worst <= reach_limit(8, 8));
  EXPECT(stats.long_frame_cuts == 15);
  close_world(tracker, scene, context);
  return 0;
}

/* 2, below the horizon: frames of 4.9 s never carry the camera off either. */
static int frames_just_below_the_horizon(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 300}, \"threads\": {\"async\": false}}", &tracker));
  const double worst = walk(tracker, 16, 4.9, 3);
  printf("frames of 4.9 s: farthest %.3g m\n", worst);
  EXPECT(worst >= 0 && worst <= reach_limit(8, 8));
  close_world(tracker, scene, context);
  return 0;
}

/* 3: a dynamic instance scaled by 1e-20 was accepted as invertible and the next plan
 * aborted; the same rule now refuses it for static and dynamic instances alike. */
static int near_singular_scales(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  uint32_t mesh = 0, instance = 0;
  CHECK(ct_scene_add_mesh(scene, kUnitCube, 8, kUnitCubeTriangles, 12, &mesh));
  const double scales[] = {1e-20, 1e-30, 9e-7};
  for (int i = 0; i < 3; ++i) {
    double t[16];
    ct_test_box_transform(t, 0, 0, 0, 1, 1, 1);
    t[0] = t[5] = t[10] = scales[i];
    for (uint32_t flags = 0; flags <= CT_INSTANCE_DYNAMIC; flags += CT_INSTANCE_DYNAMIC) {
      EXPECT(ct_scene_add_instance(scene, mesh, t, flags, &instance) == CT_ERROR_INVALID_ARGUMENT);
      EXPECT(strstr(ct_last_error_message(), "transform16") != NULL);
    }
  }
  double ok[16];
  ct_test_box_transform(ok, -2, 0, 5, 2, 2, 6);
  CHECK(ct_scene_add_instance(scene, mesh, ok, CT_INSTANCE_DYNAMIC, &instance));
  double tiny[16];
  memcpy(tiny, ok, sizeof tiny);
  tiny[0] = tiny[5] = tiny[10] = 1e-20;
  EXPECT(ct_scene_set_transform(scene, instance, tiny) == CT_ERROR_INVALID_ARGUMENT);
  CHECK(ct_scene_commit(scene));
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 200}, \"threads\": {\"async\": false}}", &tracker));
  EXPECT(walk(tracker, 20, 1.0 / 60.0, 0) >= 0);
  close_world(tracker, scene, context);
  return 0;
}

/* 4: {"target": {"offset_m": [0, 1e300, 0]}} was accepted and the camera went to y = 1e300. */
static int huge_config_lengths(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  const char* configs[][2] = {
      {"{\"target\": {\"offset_m\": [0, 1e300, 0]}}", "target.offset_m"},
      {"{\"target\": {\"offset_m\": [1001, 0, 0]}}", "target.offset_m"},
      {"{\"goal\": {\"viewpoints\": [{\"distance\": 1e19, \"elevation_deg\": 20, \"azimuth_deg\": 0}]}}",
       "distance"},
      {"{\"costs\": {\"distance_range_m\": [2, 1e9]}}", "costs.distance_range_m"},
      {"{\"target\": {\"radius_m\": 1e9}}", "target.radius_m"},
      {"{\"tracks\": {\"tangent_radius\": 1e9}}", "tracks.tangent_radius"},
      {"{\"schedule\": {\"teleport_distance_m\": 1e9}}", "schedule.teleport_distance_m"},
      {"{\"view_guard\": {\"min_distance_m\": 1e9}}", "view_guard.min_distance_m"},
      {"{\"tracks\": {\"horizon_s\": 1e6}}", "tracks.horizon_s"},
  };
  for (size_t i = 0; i < sizeof configs / sizeof configs[0]; ++i) {
    ct_tracker tracker = NULL;
    EXPECT(ct_tracker_create(scene, configs[i][0], &tracker) == CT_ERROR_INVALID_ARGUMENT);
    EXPECT(tracker == NULL);
    if (!strstr(ct_last_error_message(), configs[i][1])) {
      fprintf(stderr, "%s: message '%s' does not name %s\n", configs[i][0], ct_last_error_message(),
              configs[i][1]);
      EXPECT(0);
    }
  }
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 200}, \"threads\": {\"async\": false}}", &tracker));
  ct_target_state target;
  walking_target(&target, 0, 0);
  target.yaw_rate = 1e6;
  ct_camera_pose pose;
  pose.struct_size = sizeof pose;
  EXPECT(ct_tracker_update(tracker, 0.0, &target, &pose) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "yaw_rate") != NULL);
  const double path[6] = {0, 0, 0, 0, 0, -1};
  EXPECT(ct_tracker_set_prediction(tracker, path, 2, 1e6) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "step_s") != NULL);
  close_world(tracker, scene, context);
  return 0;
}

/* 5: a 10 MB value gave a 10 MB message. */
static int short_messages(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  const size_t big = 10u * 1024u * 1024u;
  const char* shapes[] = {"{\"prediction\": {\"predictor\": \"%s\"}}", "{\"%s\": 1}", "{\"threads\": {\"async\": %s}}",
                          "{\"tracks\": {\"steps\": 1%s}}", "%s"};
  for (size_t s = 0; s < sizeof shapes / sizeof shapes[0]; ++s) {
    char* text = malloc(big + 64);
    if (!text) return 1;
    char* filler = malloc(big + 1);
    if (!filler) return 1;
    memset(filler, s == 3 ? '0' : 'x', big);
    filler[big] = '\0';
    snprintf(text, big + 64, shapes[s], filler);
    ct_tracker tracker = NULL;
    EXPECT(ct_tracker_create(scene, text, &tracker) == CT_ERROR_INVALID_ARGUMENT);
    const size_t length = strlen(ct_last_error_message());
    if (length > 400) {
      fprintf(stderr, "shape %zu: a message of %zu bytes\n", s, length);
      EXPECT(0);
    }
    free(filler);
    free(text);
  }
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  return 0;
}

static double wall_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void sleep_seconds(double s) {
  if (s <= 0) return;
  struct timespec ts;
  ts.tv_sec = (time_t)s;
  ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
  nanosleep(&ts, NULL);
}

static int g_warnings = 0;
static void count_warnings(void* user_data, ct_log_level level, const char* message) {
  (void)user_data;
  if (level == CT_LOG_WARNING && strstr(message, "waits")) ++g_warnings;
}

/* 6: with async plans and a host clock faster than the wall clock, no plan ever came, and
 * nothing said so. The host here runs its clock at speedup times real time (as fast as it
 * can when 0), walking the target past a wall for 20 simulated seconds. */
static int async_ahead_of_the_wall_clock(double speedup) {
  g_warnings = 0;
  ct_context_desc desc;
  memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  desc.worker_threads = 2;
  desc.log_callback = count_warnings;
  ct_context context;
  CHECK(ct_context_create(&desc, &context));
  ct_scene scene;
  CHECK(ct_scene_create(context, &scene));
  uint32_t mesh = 0, instance = 0;
  CHECK(ct_scene_add_mesh(scene, kUnitCube, 8, kUnitCubeTriangles, 12, &mesh));
  double t[16];
  ct_test_box_transform(t, -50, -1, -50, 50, 0, 50);
  CHECK(ct_scene_add_instance(scene, mesh, t, 0, &instance));
  ct_test_box_transform(t, 2.5, 0, -40, 3.5, 3, 10);
  CHECK(ct_scene_add_instance(scene, mesh, t, 0, &instance));
  CHECK(ct_scene_commit(scene));
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 600}, \"threads\": {\"async\": true}}", &tracker));

  const double dt = 1.0 / 60.0, duration = 20.0;
  const int frames = (int)(duration / dt);
  ct_target_state target;
  ct_camera_pose pose;
  pose.struct_size = sizeof pose;
  int in_range = 0;
  double largest_step = 0, previous[3] = {0, 0, 0};
  const double started = wall_seconds();
  for (int f = 0; f < frames; ++f) {
    const double time = f * dt;
    walking_target(&target, time, 1.5);
    CHECK(ct_tracker_update(tracker, f == 0 ? 0.0 : dt, &target, &pose));
    EXPECT(pose_finite(&pose));
    const double d = distance_to_centre(&pose, &target, 1.2);
    if (d >= 2.0 - 1e-6 && d <= 8.0 + 1e-6) ++in_range;
    double step = 0;
    for (int i = 0; i < 3; ++i)
      step += (pose.position[i] - previous[i]) * (pose.position[i] - previous[i]);
    if (f > 0 && sqrt(step) > largest_step) largest_step = sqrt(step);
    memcpy(previous, pose.position, sizeof previous);
    if (speedup > 0) sleep_seconds(started + time / speedup - wall_seconds());
  }
  const double wall = wall_seconds() - started;
  ct_tracker_stats stats;
  memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  CHECK(ct_tracker_get_stats(tracker, &stats));
  const double simulated = (frames - 1) * dt;
  const double share = (double)in_range / frames;
  printf(
      "async at %.1fx real time: %llu plans in %.1f s (%.2f per s), in range %.3f, "
      "%llu waits, %d warnings, %llu cuts, largest step %.3f m\n",
      simulated / wall, (unsigned long long)stats.plans, simulated, stats.plans / simulated, share,
      (unsigned long long)stats.async_waits, g_warnings,
      (unsigned long long)(stats.teleport_cuts + stats.long_frame_cuts + stats.lost_camera_cuts),
      largest_step);
  EXPECT(stats.plans >= 3 * simulated);
  EXPECT(share >= 0.95);
  EXPECT(stats.teleport_cuts == 0 && stats.long_frame_cuts == 0 && stats.lost_camera_cuts == 0);
  EXPECT(stats.async_waits == 0 || g_warnings > 0);
  /* The camera keeps to its curve: a 1.5 m/s walk never moves it 0.2 m in a 60 Hz frame. */
  EXPECT(largest_step < 0.2);
  close_world(tracker, scene, context);
  return 0;
}

static int async_faster_than_real_time(void) {
  return async_ahead_of_the_wall_clock(10.0);
}
static int async_as_fast_as_the_host_runs(void) {
  return async_ahead_of_the_wall_clock(0.0);
}

/* 7: the effective settings, defaults included, read back as JSON. */
static int effective_config(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 200}, \"threads\": {\"async\": false}}", &tracker));
  size_t length = 0;
  CHECK(ct_tracker_get_config(tracker, NULL, 0, &length));
  EXPECT(length > 100);
  char small[8] = "unused";
  size_t small_length = 0;
  EXPECT(ct_tracker_get_config(tracker, small, sizeof small, &small_length) ==
         CT_ERROR_INVALID_ARGUMENT);
  EXPECT(small_length == length && strcmp(small, "unused") == 0);
  EXPECT(ct_tracker_get_config(tracker, small, sizeof small, NULL) == CT_ERROR_INVALID_ARGUMENT);
  char* text = malloc(length);
  if (!text) return 1;
  size_t written = 0;
  CHECK(ct_tracker_get_config(tracker, text, length, &written));
  EXPECT(written == length && strlen(text) + 1 == length);
  EXPECT(strstr(text, "\"count\": 200") != NULL);
  EXPECT(strstr(text, "\"horizon_s\": 5") != NULL);
  const double viewpoints[3] = {6.5, 15, 30};
  CHECK(ct_tracker_set_viewpoints(tracker, viewpoints, 1));
  ct_tracker copy;
  CHECK(ct_tracker_create(scene, text, &copy));
  free(text);
  CHECK(ct_tracker_get_config(tracker, NULL, 0, &length));
  text = malloc(length);
  if (!text) return 1;
  CHECK(ct_tracker_get_config(tracker, text, length, &written));
  EXPECT(strstr(text, "6.5") != NULL);
  free(text);
  ct_tracker_destroy(copy);
  close_world(tracker, scene, context);
  return 0;
}

/* 8: run-time settings changed through the ABI; bad text and creation keys change nothing
 * and the message names the key. */
static char* config_text(ct_tracker tracker) {
  size_t length = 0;
  if (ct_tracker_get_config(tracker, NULL, 0, &length) != CT_OK) return NULL;
  char* text = malloc(length);
  if (text && ct_tracker_get_config(tracker, text, length, &length) != CT_OK) {
    free(text);
    return NULL;
  }
  return text;
}

static int set_config(void) {
  ct_context context;
  ct_scene scene;
  if (make_world(&context, &scene)) return 1;
  ct_tracker tracker;
  CHECK(ct_tracker_create(scene, "{\"tracks\": {\"count\": 200}, \"threads\": {\"async\": false}}", &tracker));
  CHECK(ct_tracker_set_config(tracker, "{\"schedule\": {\"interval_s\": 0.5}, \"costs\": {\"weights\": {\"occlusion\": 0.3}}}"));
  char* before = config_text(tracker);
  if (!before) return 1;
  EXPECT(strstr(before, "\"interval_s\": 0.5") != NULL);
  EXPECT(strstr(before, "\"occlusion\": 0.3") != NULL);
  struct {
    const char* json;
    ct_status status;
    const char* named;
  } bad[] = {
      {"{\"schedule\": {\"interval_s\": 1}, \"tracks\": {\"count\": 300}}", CT_ERROR_INVALID_STATE, "tracks"},
      {"{\"schedule\": {\"interval_s\": 1}, \"threads\": {\"async\": true}}", CT_ERROR_INVALID_STATE, "async"},
      {"{\"schedule\": {\"interval_s\": -1}}", CT_ERROR_INVALID_ARGUMENT, "schedule.interval_s"},
      {"{\"costs\": {\"weights\": {\"occlusionn\": 1}}}", CT_ERROR_INVALID_ARGUMENT, "weights.occlusionn"},
      {"{\"schedule\": {\"interval_s\": 1},", CT_ERROR_INVALID_ARGUMENT, "malformed JSON"},
      {"[1]", CT_ERROR_INVALID_ARGUMENT, "object"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
    EXPECT(ct_tracker_set_config(tracker, bad[i].json) == bad[i].status);
    EXPECT(strstr(ct_last_error_message(), bad[i].named) != NULL);
    char* after = config_text(tracker);
    EXPECT(after && strcmp(after, before) == 0);
    free(after);
  }
  EXPECT(ct_tracker_set_config(tracker, NULL) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(ct_tracker_set_config(NULL, "{}") == CT_ERROR_INVALID_ARGUMENT);
  CHECK(ct_tracker_set_config(tracker, before));  /* the dump, creation keys at their values */
  free(before);
  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  return 0;
}

typedef struct named_case {
  const char* name;
  int (*run)(void);
} named_case;

static int long_frames_sync_10(void) {
  return long_frames(0, 10);
}
static int long_frames_sync_30(void) {
  return long_frames(0, 30);
}
static int long_frames_sync_60(void) {
  return long_frames(0, 60);
}
static int long_frames_async_30(void) {
  return long_frames(1, 30);
}
static int long_frames_async_60(void) {
  return long_frames(1, 60);
}

int main(int argc, char** argv) {
  const named_case cases[] = {
      {"huge_viewpoint_distances", huge_viewpoint_distances},
      {"long_frames_sync_10", long_frames_sync_10},
      {"long_frames_sync_30", long_frames_sync_30},
      {"long_frames_sync_60", long_frames_sync_60},
      {"long_frames_async_30", long_frames_async_30},
      {"long_frames_async_60", long_frames_async_60},
      {"frames_just_below_the_horizon", frames_just_below_the_horizon},
      {"near_singular_scales", near_singular_scales},
      {"huge_config_lengths", huge_config_lengths},
      {"short_messages", short_messages},
      {"async_faster_than_real_time", async_faster_than_real_time},
      {"async_as_fast_as_the_host_runs", async_as_fast_as_the_host_runs},
      {"effective_config", effective_config},
      {"set_config", set_config},
  };
  int ran = 0;
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    if (argc > 1 && strcmp(argv[1], cases[i].name) != 0) continue;
    ++ran;
    const int before = ct_test_failures();
    if (cases[i].run() != 0) ++*ct_test_failure_count();
    printf("%s: %s\n", cases[i].name, ct_test_failures() == before ? "ok" : "FAILED");
  }
  if (ran == 0) {
    fprintf(stderr, "no case named %s\n", argv[1]);
    return 2;
  }
  return ct_test_failures() == 0 ? 0 : 1;
}
