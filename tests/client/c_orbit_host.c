/* SPDX-License-Identifier: MIT */
/* A C99 host that feeds a player's stick and mouse through ct_tracker_set_look_input, as
 * an engine would each frame before ct_tracker_update: the shown camera turns in the
 * first frame, holds the request, recenters after the configured idle time, and bad
 * input is refused by name without touching the tracker. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"

static const double kPi = 3.14159265358979323846;

/* The camera's azimuth about the target sphere's centre (0 on its +z side, growing
 * towards +x), the convention of ct_look_input. */
static double azimuthOf(const ct_camera_pose* pose, const double centre[3]) {
  return atan2(pose->position[0] - centre[0], pose->position[2] - centre[2]);
}

static double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

static ct_look_input lookInput(ct_look_mode mode, double yaw, double pitch) {
  ct_look_input in;
  memset(&in, 0, sizeof in);
  in.struct_size = sizeof in;
  in.mode = mode;
  in.yaw = yaw;
  in.pitch = pitch;
  return in;
}

static int badInputIsRefused(ct_tracker tracker) {
  ct_look_input in = lookInput(CT_LOOK_RATE, NAN, 0);
  EXPECT(ct_tracker_set_look_input(tracker, &in) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "look_input.yaw") != NULL);
  in = lookInput(CT_LOOK_DELTA, 0, INFINITY);
  EXPECT(ct_tracker_set_look_input(tracker, &in) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "look_input.pitch") != NULL);
  in = lookInput(CT_LOOK_RATE, 0, 0);
  in.zoom = 1e300;
  EXPECT(ct_tracker_set_look_input(tracker, &in) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "look_input.zoom") != NULL);
  in = lookInput((ct_look_mode)7, 0, 0);
  EXPECT(ct_tracker_set_look_input(tracker, &in) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "look_input.mode") != NULL);
  in = lookInput(CT_LOOK_RATE, 0, 0);
  in.struct_size = 4;
  EXPECT(ct_tracker_set_look_input(tracker, &in) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(ct_tracker_set_look_input(tracker, NULL) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(ct_tracker_set_look_input(NULL, &in) == CT_ERROR_INVALID_ARGUMENT);
  return 0;
}

int main(void) {
  ct_context context;
  ct_scene scene;
  ct_tracker tracker;
  uint32_t box;
  ct_target_state target;
  ct_camera_pose pose;
  ct_tracker_stats stats;
  ct_look_input input;
  const double dt = 1.0 / 60.0, rate = 2.0;
  const double centre[3] = {0, 1.2, 0};
  double before, start;
  int frame;

  CHECK(ct_test_open_world(&context, &scene, &box));
  CHECK(ct_test_add_box(scene, box, -40, -1, -40, 40, 0, 40)); /* floor */
  CHECK(ct_scene_commit(scene));
  CHECK(ct_tracker_create(scene,
                          "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 600}, "
                          "\"prediction\": {\"predictor\": \"constant_velocity\"}, "
                          "\"orbit\": {\"recenter_idle_s\": 0.5, \"recenter_time_s\": 0.5}}",
                          &tracker));

  ct_test_start_frames(&target, &pose, &stats);
  /* A target standing still: the planner settles on its camera in 2 s. */
  for (frame = 0; frame < 120; ++frame) CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  CHECK(badInputIsRefused(tracker));
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.look_state == CT_LOOK_STATE_OFF);

  /* The stick to the right at 2 rad/s: the first frame turns the view by rate * dt. */
  before = azimuthOf(&pose, centre);
  input = lookInput(CT_LOOK_RATE, rate, 0);
  CHECK(ct_tracker_set_look_input(tracker, &input));
  CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  EXPECT(fabs(wrap(before - azimuthOf(&pose, centre)) - rate * dt) < 0.25 * rate * dt);
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.look_state == CT_LOOK_STATE_STEERING);
  start = before;
  /* Held for 0.5 s in all: a turn of 1 rad, shown within a few degrees of it. */
  for (frame = 1; frame < 30; ++frame) CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  EXPECT(fabs(wrap(start - azimuthOf(&pose, centre)) - 1.0) < 5 * kPi / 180);

  /* Released: the camera holds, then recenters after 0.5 s idle over 0.5 s. */
  input = lookInput(CT_LOOK_RATE, 0, 0);
  CHECK(ct_tracker_set_look_input(tracker, &input));
  for (frame = 0; frame < 20; ++frame) CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.look_state == CT_LOOK_STATE_STEERING);
  for (frame = 0; frame < 30; ++frame) CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.look_state == CT_LOOK_STATE_RECENTERING);
  for (frame = 0; frame < 40; ++frame) CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.look_state == CT_LOOK_STATE_OFF);
  EXPECT(stats.look_offset_deg == 0);

  /* A mouse delta of a quarter turn up is cut at the pitch limit (orbit.pitch_max_deg). */
  input = lookInput(CT_LOOK_DELTA, 0, kPi / 2);
  CHECK(ct_tracker_set_look_input(tracker, &input));
  CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  {
    const double dx = pose.position[0] - centre[0], dy = pose.position[1] - centre[1],
                 dz = pose.position[2] - centre[2];
    const double elevationDeg = asin(dy / sqrt(dx * dx + dy * dy + dz * dz)) * 180 / kPi;
    EXPECT(fabs(elevationDeg - 60.0) < 1e-6);
  }

  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  if (ct_test_failures() == 0) printf("c_orbit_host: ok\n");
  return ct_test_failures() == 0 ? 0 : 1;
}
