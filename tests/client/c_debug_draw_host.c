/* SPDX-License-Identifier: MIT */
/* A C99 host that reads ct_tracker_get_debug as an engine's debug overlay would: first
 * the counts with NULL buffers, then the data into buffers of those sizes, and checks it
 * against the configuration it created the tracker with (sphere, distance range, steps)
 * and against ct_tracker_get_plan (the cheapest track is the one played). Then a post is
 * committed into the view, and the view guard's counts in ct_tracker_stats and its offset
 * in the debug data are read frame by frame. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"

#define STEPS 40
#define MAX_POINTS (CT_DEBUG_BEST_TRACKS * (STEPS + 1))

static double distance(const double* a, const double* b) {
  const double dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  return sqrt(dx * dx + dy * dy + dz * dz);
}

/* What every call with buffers must give after a plan, and the checks of the buffers. */
static void checkFilled(const ct_debug_draw* d, const double* viewpoints, const double* points,
                        const double* rays, const uint8_t* classes, const double* played,
                        const double* pose) {
  uint32_t i;
  EXPECT(d->has_plan == 1);
  EXPECT(d->viewpoint_count == 2);
  EXPECT(d->goal_viewpoint == 0 || d->goal_viewpoint == 1);
  EXPECT(d->track_count == CT_DEBUG_BEST_TRACKS);
  EXPECT(d->points_per_track == STEPS + 1);
  EXPECT(d->sight_ray_count == 6);
  /* The sphere and range as configured: target at (0, 0, z) plus the offset (0, 1.5, 0). */
  EXPECT(d->target_centre[0] == 0.0 && d->target_centre[1] == 1.5);
  EXPECT(d->target_radius == 0.5);
  EXPECT(d->distance_min == 2.5 && d->distance_max == 7.0);
  for (i = 1; i < d->track_count; ++i) EXPECT(d->track_costs[i - 1] <= d->track_costs[i]);
  /* The goal is one of the candidates, at its distance from the goal frame's centre. */
  EXPECT(distance(d->goal_position, viewpoints + 3 * (uint32_t)d->goal_viewpoint) < 1e-9);
  /* The cheapest track is the one played, point for point. */
  for (i = 0; i <= STEPS; ++i) EXPECT(distance(points + 3 * i, played + 3 * i) < 1e-9);
  for (i = 0; i < d->sight_ray_count; ++i) {
    EXPECT(fabs(distance(rays + 6 * i + 3, d->target_centre) - 0.5) < 1e-9);
    EXPECT(classes[i] == CT_RAY_VISIBLE || classes[i] == CT_RAY_OCCLUDED ||
           classes[i] == CT_RAY_COLLIDED);
    if (!d->view_guard_active) EXPECT(distance(rays + 6 * i, pose) < 1e-9);
  }
  if (!d->view_guard_active)
    EXPECT(d->view_guard_offset[0] == 0 && d->view_guard_offset[1] == 0 &&
           d->view_guard_offset[2] == 0);
}

/* NULL buffers give the counts; a buffer one short is refused and left untouched. */
static int checkQueryAndRefusal(ct_tracker tracker, ct_debug_draw* d, double* points) {
  memset(d, 0, sizeof *d);
  d->struct_size = sizeof *d;
  CHECK(ct_tracker_get_debug(tracker, d));
  EXPECT(d->track_count == CT_DEBUG_BEST_TRACKS && d->points_per_track == STEPS + 1);
  EXPECT(d->sight_ray_count == 6 && d->viewpoint_count == 2);
  points[0] = 12345.0;
  d->track_points = points;
  d->track_point_capacity = d->track_count * d->points_per_track - 1;
  EXPECT(ct_tracker_get_debug(tracker, d) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(strstr(ct_last_error_message(), "track_point_capacity") != NULL);
  EXPECT(points[0] == 12345.0);
  EXPECT(d->track_count == CT_DEBUG_BEST_TRACKS); /* the counts still come back */
  d->track_points = NULL;
  d->track_point_capacity = 1;
  EXPECT(ct_tracker_get_debug(tracker, d) == CT_ERROR_INVALID_ARGUMENT);
  d->struct_size = 8;
  EXPECT(ct_tracker_get_debug(tracker, d) == CT_ERROR_INVALID_ARGUMENT);
  EXPECT(ct_tracker_get_debug(tracker, NULL) == CT_ERROR_INVALID_ARGUMENT);
  return 0;
}

static int run(ct_scene scene) {
  ct_tracker tracker;
  ct_target_state target;
  ct_camera_pose pose;
  ct_plan_info plan;
  ct_debug_draw d;
  double viewpoints[3 * 2], points[3 * MAX_POINTS], rays[6 * 6], played[3 * (STEPS + 1)];
  uint8_t classes[6];
  int frame;

  CHECK(ct_tracker_create(
      scene,
      "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 300, \"steps\": 40},"
      " \"prediction\": {\"predictor\": \"constant_velocity\"},"
      " \"target\": {\"radius_m\": 0.5, \"offset_m\": [0, 1.5, 0]},"
      " \"costs\": {\"distance_range_m\": [2.5, 7]}, \"goal\": {\"viewpoints\": [{\"distance\": 5,"
      " \"elevation_deg\": 20, \"azimuth_deg\": 0}, {\"distance\": 5, \"elevation_deg\": 20,"
      " \"azimuth_deg\": 40}]}}",
      &tracker));
  memset(&d, 0, sizeof d);
  d.struct_size = sizeof d;
  CHECK(ct_tracker_get_debug(tracker, &d));
  EXPECT(d.has_plan == 0 && d.track_count == 0 && d.sight_ray_count == 0 && d.goal_viewpoint == -1);

  ct_test_start_frames(&target, &pose, NULL);
  for (frame = 1; frame <= 60; ++frame) {
    target.position[2] = -1.5 * frame / 60.0;
    target.velocity[2] = -1.5;
    CHECK(ct_tracker_update(tracker, 1.0 / 60.0, &target, &pose));
  }
  if (checkQueryAndRefusal(tracker, &d, points)) return 1;

  memset(&plan, 0, sizeof plan);
  plan.struct_size = sizeof plan;
  CHECK(ct_tracker_get_plan(tracker, &plan, played, STEPS + 1));
  memset(&d, 0, sizeof d);
  d.struct_size = sizeof d;
  d.viewpoint_positions = viewpoints;
  d.viewpoint_capacity = 2;
  d.track_points = points;
  d.track_point_capacity = MAX_POINTS;
  d.sight_ray_points = rays;
  d.sight_ray_classes = classes;
  d.sight_ray_capacity = 6;
  CHECK(ct_tracker_get_debug(tracker, &d));
  checkFilled(&d, viewpoints, points, rays, classes, played, pose.position);
  EXPECT(d.target_centre[2] == target.position[2]);
  EXPECT(fabs(d.track_costs[0] - plan.cost) < 1e-12);
  printf(
      "debug: %u viewpoints (goal %d), %u tracks of %u points, costs %.4f..%.4f, %u sight rays\n",
      d.viewpoint_count, d.goal_viewpoint, d.track_count, d.points_per_track, d.track_costs[0],
      d.track_costs[d.track_count - 1], d.sight_ray_count);

  CHECK(ct_tracker_reset(tracker, &target, NULL));
  CHECK(ct_tracker_get_debug(tracker, &d));
  EXPECT(d.has_plan == 0 && d.track_count == 0 && d.sight_ray_count == 0);
  ct_tracker_destroy(tracker);
  return 0;
}

/* A post committed between camera and target after the plan: the guard steers the shown
 * camera off the track (state 1 on its damped way, 3 while held), counts the move, and
 * every frame's step stays that of the track plus the guard's speed limit unless it
 * counts a jump. */
static int runGuard(ct_scene scene, uint32_t box) {
  ct_tracker tracker;
  ct_target_state target;
  ct_camera_pose pose;
  ct_tracker_stats stats;
  ct_debug_draw d;
  double last[3], centre[3];
  uint64_t jumps = 0;
  int frame, engaged = 0;
  const double dt = 1.0 / 60.0, guardSpeed = 6.0, trackSpeed = 10.0;

  CHECK(ct_tracker_create(scene,
                          "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 300,"
                          " \"steps\": 40}, \"prediction\": {\"predictor\": \"constant_velocity\"},"
                          " \"view_guard\": {\"engage_s\": 0.03, \"max_speed_m_s\": 6}}",
                          &tracker));
  ct_test_start_frames(&target, &pose, &stats);
  for (frame = 1; frame <= 30; ++frame) CHECK(ct_tracker_update(tracker, dt, &target, &pose));
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.view_guard_moves == 0 && stats.view_guard_state == 0);
  /* A 0.4 m post halfway along the line of sight, from the floor to well above it. */
  centre[0] = 0, centre[1] = 1.2, centre[2] = 0;
  {
    const double mx = 0.5 * (pose.position[0] + centre[0]);
    const double mz = 0.5 * (pose.position[2] + centre[2]);
    CHECK(ct_test_add_box(scene, box, mx - 0.2, 0, mz - 0.2, mx + 0.2, 2.2, mz + 0.2));
  }
  CHECK(ct_scene_commit(scene));
  memcpy(last, pose.position, sizeof last);
  for (frame = 0; frame < 90; ++frame) {
    CHECK(ct_tracker_update(tracker, dt, &target, &pose));
    CHECK(ct_tracker_get_stats(tracker, &stats));
    memset(&d, 0, sizeof d);
    d.struct_size = sizeof d;
    CHECK(ct_tracker_get_debug(tracker, &d));
    EXPECT((d.view_guard_active != 0) == (stats.view_guard_state != 0));
    EXPECT(stats.view_guard_state <= 3);
    engaged |= stats.view_guard_state == 1;
    if (stats.view_guard_jumps == jumps)
      EXPECT(distance(pose.position, last) <= (trackSpeed + guardSpeed) * dt);
    jumps = stats.view_guard_jumps;
    memcpy(last, pose.position, sizeof last);
  }
  EXPECT(engaged);
  EXPECT(stats.view_guard_moves >= 1);
  EXPECT(stats.view_guard_jumps <= stats.view_guard_moves);
  printf("view guard: %llu moves, %llu jumps, state %u after 1.5 s\n",
         (unsigned long long)stats.view_guard_moves, (unsigned long long)stats.view_guard_jumps,
         stats.view_guard_state);
  ct_tracker_destroy(tracker);
  return 0;
}

int main(void) {
  ct_context context;
  ct_scene scene;
  uint32_t box;
  int failed;

  CHECK(ct_test_open_world(&context, &scene, &box));
  CHECK(ct_test_add_box(scene, box, -40, -1, -40, 40, 0, 40)); /* floor */
  CHECK(ct_test_add_box(scene, box, 1.5, 0, -30, 1.7, 3, 6));  /* a wall on the target's right */
  CHECK(ct_scene_commit(scene));
  failed = run(scene) || runGuard(scene, box);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  return failed || ct_test_failures() ? 1 : 0;
}
