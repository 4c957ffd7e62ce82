/* SPDX-License-Identifier: MIT */
/* A C99 host that tracks a target through a small scene exactly as an engine would:
 * builds the scene through the ABI, feeds the target every frame at 60 Hz, and checks
 * with its own probe rays that the camera keeps the target in view. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"

/* Fraction of 64 rays from the camera that reach the target sphere (radius 0.4 m). */
static double probe(ct_scene scene, const double camera[3], const double centre[3]) {
  float origins[64 * 3], targets[64 * 3];
  uint8_t classes[64];
  int i, visible = 0;
  const double dx = camera[0] - centre[0], dy = camera[1] - centre[1], dz = camera[2] - centre[2];
  if (sqrt(dx * dx + dy * dy + dz * dz) < 0.7) return 0.0;
  for (i = 0; i < 64; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / 64.0;
    const double r = sqrt(1.0 - y * y);
    const double phi = 2.399963229728653 * i;
    origins[3 * i + 0] = (float)camera[0];
    origins[3 * i + 1] = (float)camera[1];
    origins[3 * i + 2] = (float)camera[2];
    targets[3 * i + 0] = (float)(centre[0] + 0.4 * r * cos(phi));
    targets[3 * i + 1] = (float)(centre[1] + 0.4 * y);
    targets[3 * i + 2] = (float)(centre[2] + 0.4 * r * sin(phi));
  }
  if (ct_scene_classify_rays(scene, origins, targets, 64, classes) != CT_OK) return -1.0;
  for (i = 0; i < 64; ++i) visible += classes[i] == CT_RAY_VISIBLE;
  return visible / 64.0;
}

int main(void) {
  ct_context context;
  ct_scene scene;
  ct_tracker tracker;
  uint32_t box;
  ct_target_state target;
  ct_camera_pose pose;
  ct_tracker_stats stats;
  ct_plan_info plan;
  double polyline[3 * 200];
  double visibilitySum = 0;
  int frames = 0, frame;
  const double dt = 1.0 / 60.0, speed = 1.5;

  CHECK(ct_test_open_world(&context, &scene, &box));
  CHECK(ct_test_add_box(scene, box, -40, -1, -40, 40, 0, 40));    /* floor */
  CHECK(ct_test_add_box(scene, box, 1.5, 0, -30, 1.7, 3, 6));     /* a wall on the target's right */
  CHECK(ct_test_add_box(scene, box, -3.5, 0, -9, -2.5, 3, -8));   /* a pillar on its left */
  CHECK(ct_scene_commit(scene));

  CHECK(ct_tracker_create(scene, "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": 800}, \"prediction\": {\"predictor\": \"constant_velocity\"}}",
                          &tracker));

  ct_test_start_frames(&target, &pose, NULL);
  for (frame = 1; frame <= 600; ++frame) {
    const double t = frame * dt;
    double centre[3];
    double visibility;
    target.position[2] = -speed * t;
    target.velocity[2] = -speed;
    target.desired_velocity[2] = -speed;
    CHECK(ct_tracker_update(tracker, dt, &target, &pose));
    if (!(isfinite(pose.position[0]) && isfinite(pose.position[1]) && isfinite(pose.position[2]))) {
      fprintf(stderr, "frame %d: camera position is not finite\n", frame);
      return 1;
    }
    centre[0] = target.position[0];
    centre[1] = target.position[1] + 1.2;
    centre[2] = target.position[2];
    visibility = probe(scene, pose.position, centre);
    if (t >= 2.0) {
      visibilitySum += visibility;
      ++frames;
    }
  }

  memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  CHECK(ct_tracker_get_stats(tracker, &stats));
  memset(&plan, 0, sizeof plan);
  plan.struct_size = sizeof plan;
  CHECK(ct_tracker_get_plan(tracker, &plan, polyline, 200));
  printf("plans %llu, last plan %.1f ms, mean visibility from 2 s on %.3f, plan polyline %u points\n",
         (unsigned long long)stats.plans, stats.last_plan_ms, visibilitySum / frames, plan.point_count);

  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  if (stats.plans < 30 || !plan.has_plan || visibilitySum / frames < 0.9) {
    fprintf(stderr, "the camera did not keep the target in view\n");
    return 1;
  }
  return 0;
}
