/* SPDX-License-Identifier: MIT */
/* Prints the C compiler's layout of every struct in cinetrack.h, one line each:
 *   struct <name> <sizeof>
 *   field <struct> <field> <offsetof> <sizeof>
 * The Python and C# binding tests compare their mirrors of the structs against it, so a
 * field added to the header but not to a binding (or a padding difference) fails a test. */
#include <stddef.h>
#include <stdio.h>

#include "cinetrack/cinetrack.h"

#define STRUCT(s) printf("struct %s %u\n", #s, (unsigned)sizeof(s))
#define FIELD(s, f) printf("field %s %s %u %u\n", #s, #f, (unsigned)offsetof(s, f), (unsigned)sizeof(((s*)0)->f))

int main(void) {
  STRUCT(ct_target_state);
  FIELD(ct_target_state, struct_size);
  FIELD(ct_target_state, behavior);
  FIELD(ct_target_state, position);
  FIELD(ct_target_state, velocity);
  FIELD(ct_target_state, desired_velocity);
  FIELD(ct_target_state, yaw_rate);

  STRUCT(ct_camera_pose);
  FIELD(ct_camera_pose, struct_size);
  FIELD(ct_camera_pose, reserved);
  FIELD(ct_camera_pose, position);
  FIELD(ct_camera_pose, orientation);
  FIELD(ct_camera_pose, look_at);
  FIELD(ct_camera_pose, visibility);
  FIELD(ct_camera_pose, cut);
  FIELD(ct_camera_pose, cut_reason);

  STRUCT(ct_tracker_stats);
  FIELD(ct_tracker_stats, struct_size);
  FIELD(ct_tracker_stats, backend);
  FIELD(ct_tracker_stats, plans);
  FIELD(ct_tracker_stats, dropped_plans);
  FIELD(ct_tracker_stats, failed_plans);
  FIELD(ct_tracker_stats, last_plan_rays);
  FIELD(ct_tracker_stats, last_plan_ms);
  FIELD(ct_tracker_stats, expected_latency_ms);
  FIELD(ct_tracker_stats, time);
  FIELD(ct_tracker_stats, best_cost);
  FIELD(ct_tracker_stats, cost_occlusion);
  FIELD(ct_tracker_stats, cost_collision);
  FIELD(ct_tracker_stats, cost_distance_range);
  FIELD(ct_tracker_stats, cost_view_angle);
  FIELD(ct_tracker_stats, cost_distance_change);
  FIELD(ct_tracker_stats, cost_transition);
  FIELD(ct_tracker_stats, mean_cost_of_five_best);
  FIELD(ct_tracker_stats, scales);
  FIELD(ct_tracker_stats, fail_ratio);
  FIELD(ct_tracker_stats, goal_viewpoint);
  FIELD(ct_tracker_stats, predictor);
  FIELD(ct_tracker_stats, plan_in_flight);
  FIELD(ct_tracker_stats, predictor_fallback);
  FIELD(ct_tracker_stats, teleport_cuts);
  FIELD(ct_tracker_stats, long_frame_cuts);
  FIELD(ct_tracker_stats, lost_camera_cuts);
  FIELD(ct_tracker_stats, async_waits);
  FIELD(ct_tracker_stats, editor_cuts);
  FIELD(ct_tracker_stats, view_guard_moves);
  FIELD(ct_tracker_stats, view_guard_jumps);
  FIELD(ct_tracker_stats, view_guard_state);
  FIELD(ct_tracker_stats, reserved_guard);
  FIELD(ct_tracker_stats, look_state);
  FIELD(ct_tracker_stats, look_blocked);
  FIELD(ct_tracker_stats, look_offset_deg);

  STRUCT(ct_look_input);
  FIELD(ct_look_input, struct_size);
  FIELD(ct_look_input, mode);
  FIELD(ct_look_input, yaw);
  FIELD(ct_look_input, pitch);
  FIELD(ct_look_input, zoom);

  STRUCT(ct_plan_info);
  FIELD(ct_plan_info, struct_size);
  FIELD(ct_plan_info, has_plan);
  FIELD(ct_plan_info, start_time);
  FIELD(ct_plan_info, horizon);
  FIELD(ct_plan_info, goal);
  FIELD(ct_plan_info, track_index);
  FIELD(ct_plan_info, goal_viewpoint);
  FIELD(ct_plan_info, point_count);
  FIELD(ct_plan_info, reserved);
  FIELD(ct_plan_info, cost);

  STRUCT(ct_debug_draw);
  FIELD(ct_debug_draw, struct_size);
  FIELD(ct_debug_draw, has_plan);
  FIELD(ct_debug_draw, viewpoint_positions);
  FIELD(ct_debug_draw, track_points);
  FIELD(ct_debug_draw, sight_ray_points);
  FIELD(ct_debug_draw, sight_ray_classes);
  FIELD(ct_debug_draw, viewpoint_capacity);
  FIELD(ct_debug_draw, track_point_capacity);
  FIELD(ct_debug_draw, sight_ray_capacity);
  FIELD(ct_debug_draw, viewpoint_count);
  FIELD(ct_debug_draw, goal_viewpoint);
  FIELD(ct_debug_draw, track_count);
  FIELD(ct_debug_draw, points_per_track);
  FIELD(ct_debug_draw, sight_ray_count);
  FIELD(ct_debug_draw, track_costs);
  FIELD(ct_debug_draw, goal_position);
  FIELD(ct_debug_draw, target_centre);
  FIELD(ct_debug_draw, target_radius);
  FIELD(ct_debug_draw, distance_min);
  FIELD(ct_debug_draw, distance_max);
  FIELD(ct_debug_draw, view_guard_offset);
  FIELD(ct_debug_draw, view_guard_active);
  FIELD(ct_debug_draw, reserved);

  STRUCT(ct_context_desc);
  FIELD(ct_context_desc, struct_size);
  FIELD(ct_context_desc, backend);
  FIELD(ct_context_desc, worker_threads);
  FIELD(ct_context_desc, log_callback);
  FIELD(ct_context_desc, log_user_data);
  FIELD(ct_context_desc, scene_memory_limit_bytes);
  FIELD(ct_context_desc, job_system);

  STRUCT(ct_job_system);
  FIELD(ct_job_system, struct_size);
  FIELD(ct_job_system, concurrency);
  FIELD(ct_job_system, run_tasks);
  FIELD(ct_job_system, start_job);
  FIELD(ct_job_system, user_data);
  return 0;
}
