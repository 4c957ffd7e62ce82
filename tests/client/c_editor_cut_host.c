/* SPDX-License-Identifier: MIT */
/* A C99 host whose target walks through a closed door into a room the camera cannot
 * follow it into: the tracker answers with an editor cut, which the host reads from the
 * pose (cut, cut_reason) and the statistics (editor_cuts). A pose of the first version's
 * size still works and gets nothing past its end. */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "c_test_support.h"

/* The room x in [-5, 5], z in [-12, -4], 2.4 m high, closed on every side by 2 m of
 * wall: the target's path crosses the front wall (z = -4 to -2), a door kept closed. */
static ct_status buildRoom(ct_scene scene, uint32_t box) {
  ct_status s = CT_OK;
  if (s == CT_OK) s = ct_test_add_box(scene, box, -40, -1, -40, 40, 0, 40);
  if (s == CT_OK) s = ct_test_add_box(scene, box, -7, 0, -4, 7, 4.4, -2);
  if (s == CT_OK) s = ct_test_add_box(scene, box, -7, 0, -14, 7, 4.4, -12);
  if (s == CT_OK) s = ct_test_add_box(scene, box, -7, 0, -12, -5, 4.4, -4);
  if (s == CT_OK) s = ct_test_add_box(scene, box, 5, 0, -12, 7, 4.4, -4);
  if (s == CT_OK) s = ct_test_add_box(scene, box, -5, 2.4, -12, 5, 4.4, -4);
  if (s == CT_OK) s = ct_scene_commit(scene);
  return s;
}

/* Walks along -z from z = 4 at 1.5 m/s and stops at z = -7, inside the room. */
static void targetAt(int frame, ct_target_state* t) {
  const double z = 4.0 - 1.5 * frame / 60.0;
  memset(t, 0, sizeof *t);
  t->struct_size = sizeof *t;
  t->position[2] = z > -7.0 ? z : -7.0;
  t->velocity[2] = z > -7.0 ? -1.5 : 0.0;
  t->desired_velocity[2] = t->velocity[2];
}

int main(void) {
  ct_context context;
  ct_scene scene;
  ct_tracker tracker;
  uint32_t box;
  ct_target_state target;
  ct_camera_pose pose;
  ct_tracker_stats stats;
  int frame, cutFrame = -1, cuts = 0;
  const double dt = 1.0 / 60.0;

  CHECK(ct_test_open_world(&context, &scene, &box));
  CHECK(buildRoom(scene, box));
  /* Collisions cost five times the default, so that no plan takes the camera through the
   * walls after the target. Exhaustive plans: under the pruned default's subsampled scales
   * the camera waits in front of the wall, and the lost-camera cut (frame 334) comes before
   * the editor cut's conditions hold, which is a valid answer but not the one this host
   * reads. */
  CHECK(ct_tracker_create(
      scene,
      "{\"threads\": {\"async\": false}, \"evaluation\": {\"mode\": \"exhaustive\"},"
      " \"tracks\": {\"count\": 600, \"steps\": 50},"
      " \"prediction\": {\"predictor\": \"constant_velocity\"},"
      " \"costs\": {\"weights\": {\"collision\": 5}},"
      " \"cuts\": {\"enabled\": true, \"unseen_s\": 1.0}}",
      &tracker));

  for (frame = 1; frame <= 600; ++frame) {
    targetAt(frame, &target);
    memset(&pose, 0xAB, sizeof pose);
    pose.struct_size = sizeof pose;
    CHECK(ct_tracker_update(tracker, dt, &target, &pose));
    EXPECT(pose.cut == 0 || pose.cut == 1);
    EXPECT((pose.cut == 0) == (pose.cut_reason == CT_CUT_NONE));
    if (pose.cut && pose.cut_reason == CT_CUT_EDITOR) {
      ++cuts;
      if (cutFrame < 0) cutFrame = frame;
      /* The cut's camera is in the room with the target. */
      EXPECT(pose.position[2] < -4.0 && pose.position[2] > -12.0);
      EXPECT(pose.position[1] < 2.4);
    }
  }
  memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  CHECK(ct_tracker_get_stats(tracker, &stats));
  printf("editor cut at frame %d; editor_cuts %llu, teleport_cuts %llu\n", cutFrame,
         (unsigned long long)stats.editor_cuts, (unsigned long long)stats.teleport_cuts);
  EXPECT(cutFrame > 0);
  EXPECT(cuts == 1);
  EXPECT(stats.editor_cuts == 1);
  EXPECT(stats.teleport_cuts == 0);

  /* A host built against the first version's header: its pose ends before cut. */
  {
    unsigned char buffer[sizeof(ct_camera_pose)];
    ct_camera_pose* old = (ct_camera_pose*)buffer;
    size_t i;
    int untouched = 1;
    memset(buffer, 0xAB, sizeof buffer);
    old->struct_size = (uint32_t)offsetof(ct_camera_pose, cut);
    targetAt(frame, &target);
    CHECK(ct_tracker_update(tracker, dt, &target, old));
    for (i = offsetof(ct_camera_pose, cut); i < sizeof buffer; ++i) untouched &= buffer[i] == 0xAB;
    EXPECT(untouched);
    EXPECT(old->struct_size == offsetof(ct_camera_pose, cut));
    /* A size that ends inside cut_reason is a bug of the host. */
    memset(&pose, 0, sizeof pose);
    pose.struct_size = (uint32_t)sizeof pose - 1;
    EXPECT(ct_tracker_update(tracker, dt, &target, &pose) == CT_ERROR_INVALID_ARGUMENT);
  }

  /* Off at run time: the same walk after a reset gives no cut. */
  CHECK(ct_tracker_set_config(tracker, "{\"cuts\": {\"enabled\": false}}"));
  targetAt(0, &target);
  CHECK(ct_tracker_reset(tracker, &target, NULL));
  for (frame = 1; frame <= 600; ++frame) {
    targetAt(frame, &target);
    memset(&pose, 0, sizeof pose);
    pose.struct_size = sizeof pose;
    CHECK(ct_tracker_update(tracker, dt, &target, &pose));
    EXPECT(pose.cut_reason != CT_CUT_EDITOR);
  }
  memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  CHECK(ct_tracker_get_stats(tracker, &stats));
  EXPECT(stats.editor_cuts == 0);

  ct_tracker_destroy(tracker);
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  return ct_test_failures() ? 1 : 0;
}
