/* SPDX-License-Identifier: MIT */
/*
 * cinetrack: motion-predictive cinematic camera tracking. The whole C ABI.
 *
 * Conventions (see docs/API.md for the long form):
 *   - Right-handed, +Y up, metres, seconds. 4x4 matrices are column-major, 16 doubles.
 *   - Coordinates, transform elements and target velocities are bounded by
 *     CT_MAX_COORDINATE (1e7): rays are traced in float, whose step there is already a
 *     metre. Instance velocities are bounded by 1e4, and the lengths that place the camera
 *     by CT_MAX_DISTANCE (see the limits below).
 *   - Every function returns a ct_status: CT_OK (0) or a negative error. After an error,
 *     ct_last_error_message() gives a human-readable reason naming the argument, kept
 *     per thread. A call that fails leaves its handle exactly as it was.
 *   - Every struct passed in begins with uint32_t struct_size, set to sizeof(the struct)
 *     as the caller's header knows it; fields are only ever appended, and a zeroed field
 *     means the default.
 *   - Handles are opaque. ct_*_destroy(NULL) is a no-op.
 *   - Threads: one handle is used by one thread at a time; different handles may be used
 *     concurrently. A scene shared by several trackers is edited and committed only from
 *     the thread that updates them. The library's work runs on its context's worker
 *     threads (ct_context_desc.worker_threads, a budget for the whole context) or on the
 *     host's job system (ct_job_system); none of those threads ever calls the host back
 *     except through the job system's own functions.
 *   - Memory passed in is copied before the call returns unless stated otherwise; the
 *     caller keeps ownership of every buffer it passes.
 */
#ifndef CINETRACK_CINETRACK_H
#define CINETRACK_CINETRACK_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#  if defined(CINETRACK_BUILDING_LIBRARY)
#    define CT_API __declspec(dllexport)
#  else
#    define CT_API __declspec(dllimport)
#  endif
#else
#  define CT_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Compile-time version of this header; ct_version() gives the library's. */
#define CT_VERSION_MAJOR 0
#define CT_VERSION_MINOR 2
#define CT_VERSION_PATCH 0
#define CT_MAKE_VERSION(major, minor, patch) (((major) << 22) | ((minor) << 12) | (patch))
#define CT_VERSION CT_MAKE_VERSION(CT_VERSION_MAJOR, CT_VERSION_MINOR, CT_VERSION_PATCH)

typedef enum ct_status {
  CT_OK = 0,
  CT_ERROR_INVALID_ARGUMENT = -1,    /* NULL, NaN/inf, bad count, wrong struct_size, ... */
  CT_ERROR_NOT_FOUND = -2,           /* an id that names nothing in this scene */
  CT_ERROR_OUT_OF_MEMORY = -3,
  CT_ERROR_BACKEND_UNAVAILABLE = -4, /* the backend asked for cannot run here */
  CT_ERROR_DEVICE_LOST = -5,         /* the GPU was lost; destroy and recreate */
  CT_ERROR_INVALID_STATE = -6,       /* the call is not allowed in the handle's state */
  CT_ERROR_INTERNAL = -7,            /* a bug in cinetrack: please report the message */
  CT_STATUS_FORCE_32BIT = 0x7FFFFFFF
} ct_status;

typedef enum ct_backend_kind {
  CT_BACKEND_AUTO = 0,      /* a hardware GPU with ray tracing if present, else Embree */
  CT_BACKEND_EMBREE = 1,    /* CPU, the reference */
  CT_BACKEND_VULKAN_RT = 2, /* Vulkan ray-tracing pipelines (also a CPU Vulkan if asked) */
  CT_BACKEND_FORCE_32BIT = 0x7FFFFFFF
} ct_backend_kind;

typedef enum ct_log_level {
  CT_LOG_DEBUG = 0,
  CT_LOG_INFO = 1,
  CT_LOG_WARNING = 2,
  CT_LOG_ERROR = 3,
  CT_LOG_FORCE_32BIT = 0x7FFFFFFF
} ct_log_level;

typedef enum ct_ray_class {
  CT_RAY_VISIBLE = 0,  /* nothing between camera and target */
  CT_RAY_OCCLUDED = 1, /* a front face stands between them */
  CT_RAY_COLLIDED = 2, /* the first face hit is a back face: the ray starts inside a closed
                        * mesh. A ray with both ends inside the same mesh crosses no face
                        * and reads VISIBLE; the planner and tracker tell a camera inside
                        * geometry by a separate probe straight up (+Y) from the camera,
                        * which reads COLLIDED there. A ray with an end beyond ten times
                        * CT_MAX_COORDINATE is not traced and reads COLLIDED too. */
  CT_RAY_CLASS_FORCE_32BIT = 0x7FFFFFFF
} ct_ray_class;

/* Instance flags for ct_scene_add_instance. */
#define CT_INSTANCE_DYNAMIC 0x1u      /* moves often: kept out of the static structure */
#define CT_INSTANCE_NOT_OCCLUDER 0x2u /* never hit by any ray (flag the target's own mesh) */

/* Documented maxima: larger counts are rejected as mistakes. */
#define CT_MAX_MESH_VERTICES (1u << 26)
#define CT_MAX_MESH_TRIANGLES (1u << 26)
#define CT_MAX_RAYS_PER_CALL (1u << 26)
#define CT_MAX_COORDINATE 1e7
/* Lengths that place the camera relative to the target (viewpoint distances, the config's
 * target.offset_m components, target.radius_m, tracks.tangent_radius, costs.distance_range_m,
 * schedule.teleport_distance_m, view_guard.min_distance_m) are at most CT_MAX_DISTANCE metres. */
#define CT_MAX_DISTANCE 1e3
/* tracks.horizon_s and the step_s of ct_tracker_set_prediction are at most CT_MAX_TIME_STEP s. */
#define CT_MAX_TIME_STEP 60.0
/* |ct_target_state.yaw_rate| is at most CT_MAX_YAW_RATE rad/s. */
#define CT_MAX_YAW_RATE 100.0
/* Every column of an instance transform's 3x3 part is at least CT_MIN_AXIS_SCALE long. */
#define CT_MIN_AXIS_SCALE 1e-6
#define CT_MAX_WORKER_THREADS 1024u
/* The worker threads a context runs on when ct_context_desc.worker_threads is 0. */
#define CT_DEFAULT_WORKER_THREADS 2u

typedef enum ct_predictor_kind {
  CT_PREDICTOR_BULLET = 0,            /* a capsule simulated in a physics mirror of the scene */
  CT_PREDICTOR_HOST = 1,              /* the path given by ct_tracker_set_prediction */
  CT_PREDICTOR_CONSTANT_VELOCITY = 2, /* the fallback: straight on at the current velocity */
  CT_PREDICTOR_FORCE_32BIT = 0x7FFFFFFF
} ct_predictor_kind;

/* Why a frame starts a new shot (ct_camera_pose.cut_reason). The camera jumps there: a
 * host drops what it carries over from the frames before (motion blur, temporal
 * anti-aliasing and reprojection history, auto-exposure adaptation, audio panning). */
typedef enum ct_cut_reason {
  CT_CUT_NONE = 0,        /* the frame continues the shot before */
  CT_CUT_EDITOR = 1,      /* the target was out of sight with no way back: cuts.* config keys */
  CT_CUT_TELEPORT = 2,    /* the target jumped, or left the camera behind (teleport_cuts) */
  CT_CUT_LONG_FRAME = 3,  /* dt of at least tracks.horizon_s (long_frame_cuts) */
  CT_CUT_LOST_CAMERA = 4, /* the camera was more than twice its reach away (lost_camera_cuts) */
  CT_CUT_FORCE_32BIT = 0x7FFFFFFF
} ct_cut_reason;

/* How ct_look_input's values are read. */
typedef enum ct_look_mode {
  CT_LOOK_RATE = 0,  /* a stick: yaw and pitch in rad/s, zoom per second; held until the next call */
  CT_LOOK_DELTA = 1, /* a mouse: yaw and pitch in rad, zoom as is; added up until an update spends them */
  CT_LOOK_FORCE_32BIT = 0x7FFFFFFF
} ct_look_mode;

/* What the player's look input is doing (ct_tracker_stats.look_state). */
typedef enum ct_look_state {
  CT_LOOK_STATE_OFF = 0,         /* the camera shown is the planner's */
  CT_LOOK_STATE_STEERING = 1,    /* input, or less than orbit.recenter_idle_s since the last */
  CT_LOOK_STATE_RECENTERING = 2, /* fading back onto the planner's camera (orbit.recenter_time_s) */
  CT_LOOK_STATE_FORCE_32BIT = 0x7FFFFFFF
} ct_look_state;

/* The player's look request: the camera orbits the target sphere's centre. */
typedef struct ct_look_input {
  uint32_t struct_size; /* sizeof(ct_look_input) */
  int32_t mode;         /* ct_look_mode */
  double yaw;           /* positive turns the view right (the camera moves to its left round the target) */
  double pitch;         /* positive raises the camera (the view looks further down) */
  double zoom;          /* natural log of the factor on the camera's distance; positive moves out */
} ct_look_input;

/* |yaw|, |pitch| and |zoom| of a ct_look_input are at most CT_MAX_LOOK_INPUT. */
#define CT_MAX_LOOK_INPUT 100.0

/* Documented maxima of the tracker calls. */
#define CT_MAX_VIEWPOINTS 64u
#define CT_MAX_PREDICTION_POINTS (1u << 20)

typedef struct ct_context_t* ct_context;
typedef struct ct_scene_t* ct_scene;
typedef struct ct_tracker_t* ct_tracker;

/* The tracked target, as the host's gameplay knows it this frame. */
typedef struct ct_target_state {
  uint32_t struct_size;         /* sizeof(ct_target_state) */
  int32_t behavior;             /* host-defined behaviour id (walk, run, ...); a change re-plans */
  double position[3];           /* the target's base (feet), metres */
  double velocity[3];           /* m/s */
  double desired_velocity[3];   /* the player's input, m/s */
  double yaw_rate;              /* rad/s about +Y, positive turns left (counter-clockwise from above) */
} ct_target_state;

/* The camera this frame. struct_size is set by the caller (output structs carry it too, so
 * older callers with a shorter struct get only the fields they know). */
typedef struct ct_camera_pose {
  uint32_t struct_size;         /* sizeof(ct_camera_pose) */
  uint32_t reserved;            /* 0 */
  double position[3];           /* metres */
  double orientation[4];        /* unit quaternion x, y, z, w; looks along local -Z, +Y up, no roll */
  double look_at[3];            /* the point looked at */
  double visibility;            /* the planner's expected visible fraction of the target, 0..1 */
  /* 1 when the tracker cut on its own in this update: this frame starts a new shot, from a
   * position the camera did not fly to (see ct_cut_reason for what a host resets). 0 for a
   * frame that continues the shot, and for the frames after a ct_tracker_reset, which the
   * host asked for. Editor cuts (cuts.enabled) come at most once per cuts.min_interval_s,
   * after the target was out of sight for cuts.unseen_s with no way back in the played
   * plan; they turn the viewing direction by cuts.min_angle_deg or more and keep the
   * camera on the same side of the target's line of action. */
  uint32_t cut;
  int32_t cut_reason;           /* ct_cut_reason: why; CT_CUT_NONE when cut is 0 */
} ct_camera_pose;

/* Counters and the last plan's figures, for overlays and tuning. */
typedef struct ct_tracker_stats {
  uint32_t struct_size;         /* sizeof(ct_tracker_stats) */
  int32_t backend;              /* ct_backend_kind the plans run on */
  uint64_t plans;               /* plans played since the last reset */
  uint64_t dropped_plans;       /* finished too late to start where they were meant to */
  uint64_t failed_plans;
  uint64_t last_plan_rays;
  double last_plan_ms;          /* the last played plan, prediction included */
  double expected_latency_ms;   /* how far ahead async plans are launched */
  double time;                  /* the tracker's clock, seconds since reset */
  double best_cost;             /* the played track's total cost and its parts, weights applied */
  double cost_occlusion;
  double cost_collision;
  double cost_distance_range;
  double cost_view_angle;
  double cost_distance_change;
  double cost_transition;
  double mean_cost_of_five_best;
  double scales[4];             /* adaptive half-axis scales +x, -x, +y, -y */
  double fail_ratio[4];         /* the last plan's share of failed rays per half-axis */
  int32_t goal_viewpoint;       /* index of the last plan's goal viewpoint, -1 before any */
  int32_t predictor;            /* ct_predictor_kind in use */
  uint32_t plan_in_flight;      /* 1 while an async plan runs */
  uint32_t predictor_fallback;  /* 1 when the last plan's predictor fell back to constant velocity */
  /* Jumps of the target that no ct_tracker_reset announced, answered with a cut to the
   * best viewpoint (config key schedule.teleport_distance_m), since the last reset. */
  uint64_t teleport_cuts;
  /* Since the last reset: frames whose dt was at least the config's
   * tracks.horizon_s, each answered with a cut (no played track reaches across such a frame); */
  uint64_t long_frame_cuts;
  /* cuts made because the camera was more than twice its reach (the larger of
   * costs.distance_range_m's max and the farthest viewpoint) from the target sphere's centre, one
   * horizon or more after the last reset or cut; */
  uint64_t lost_camera_cuts;
  /* updates that waited for the async plan in flight because the tracker's clock had
   * reached that plan's start time, running more than twice as fast as the wall clock. */
  uint64_t async_waits;
  /* Editor cuts since the last reset (ct_camera_pose.cut, CT_CUT_EDITOR), counted apart
   * from teleport_cuts, long_frame_cuts and lost_camera_cuts. */
  uint64_t editor_cuts;
  /* Since the last reset: frames in which the view guard (config group view_guard) found
   * the view from where it showed the camera blocked by something committed since the
   * played plan, and looked for a clear spot; */
  uint64_t view_guard_moves;
  /* those moves, or frames on the guard's damped way to a spot, in which the camera was
   * put at the spot at once because the way would have crossed a surface or come closer
   * than evaluation.camera_radius_m to one (a visible jump). */
  uint64_t view_guard_jumps;
  /* After the last update: 0 the camera is shown on the played track, 1 the guard steers it
   * to a clear spot, 2 it steers it back onto the track, 3 it holds it at the spot until the
   * view from the track is clear. */
  uint32_t view_guard_state;
  uint32_t reserved_guard;      /* 0 */
  /* The player's look input (ct_tracker_set_look_input) at the last update: a
   * ct_look_state, and 1 when the camera stopped short of the request at a surface; */
  uint32_t look_state;
  uint32_t look_blocked;
  /* the angle between the shown camera's and the played track's directions from the
   * target sphere's centre, degrees (0 while look_state is CT_LOOK_STATE_OFF). */
  double look_offset_deg;
} ct_tracker_stats;

/* The played plan, for debug drawing. */
typedef struct ct_plan_info {
  uint32_t struct_size;         /* sizeof(ct_plan_info) */
  uint32_t has_plan;            /* 0 before the first plan: nothing else is filled */
  double start_time;            /* seconds on the tracker's clock */
  double horizon;               /* seconds */
  double goal[3];               /* q_goal, metres */
  uint32_t track_index;         /* which sampled track won */
  int32_t goal_viewpoint;
  uint32_t point_count;         /* points of the polyline (steps + 1), whatever the capacity */
  uint32_t reserved;
  double cost;                  /* total; the parts are in ct_tracker_stats */
} ct_plan_info;

/* How many of a plan's cheapest tracks ct_tracker_get_debug gives. */
#define CT_DEBUG_BEST_TRACKS 5u

/* What the tracker decided and saw, for drawing over the host's view
 * (ct_tracker_get_debug). The caller owns every buffer and sets the fields marked "in";
 * the call writes the fields marked "out". A buffer may be NULL with capacity 0: that part
 * is then only counted. The counts change only in ct_tracker_update and ct_tracker_reset,
 * so a query with NULL buffers followed by a call with buffers of those sizes, with no
 * update or reset in between, always fits. The layout has no padding (216 bytes with
 * 64-bit pointers). */
typedef struct ct_debug_draw {
  uint32_t struct_size;          /* in: sizeof(ct_debug_draw) */
  uint32_t has_plan;             /* out: 0 before the first plan since a reset or cut: the
                                  * viewpoint and track parts are then empty */
  /* in: caller-owned buffers */
  double* viewpoint_positions;   /* viewpoint_capacity * 3 doubles: the candidate viewpoints
                                  * of the last plan in priority order, world, as placed
                                  * around the target at the end of its horizon */
  double* track_points;          /* track_point_capacity * 3 doubles: track_count polylines of
                                  * points_per_track positions each, one after the other,
                                  * the cheapest track first (the one played) */
  double* sight_ray_points;      /* sight_ray_capacity * 6 doubles: per ray its origin (the
                                  * played camera) then its end on the target sphere */
  uint8_t* sight_ray_classes;    /* sight_ray_capacity bytes, each a ct_ray_class */
  uint32_t viewpoint_capacity;   /* in: viewpoints the buffer holds */
  uint32_t track_point_capacity; /* in: points the buffer holds, all tracks together */
  uint32_t sight_ray_capacity;   /* in: rays both sight ray buffers hold */
  uint32_t viewpoint_count;      /* out: candidate viewpoints of the last plan */
  int32_t goal_viewpoint;        /* out: the index of the goal among them, -1 without a plan */
  uint32_t track_count;          /* out: 0..CT_DEBUG_BEST_TRACKS */
  uint32_t points_per_track;     /* out: the plan's steps + 1, 0 without a plan */
  uint32_t sight_ray_count;      /* out: the sight rays of the last update (6), 0 before one */
  double track_costs[5];         /* out: CT_DEBUG_BEST_TRACKS entries, the total cost per
                                  * track, ascending; those from track_count on are 0 */
  double goal_position[3];       /* out: q_goal, metres (0 without a plan) */
  double target_centre[3];       /* out: the target sphere of the last update: its position
                                  * plus the config's target_offset */
  double target_radius;          /* out: the config's target_radius */
  double distance_min;           /* out: the config's distance_range */
  double distance_max;
  double view_guard_offset[3];   /* out: shown camera minus the played track's point */
  uint32_t view_guard_active;    /* out: 1 while the offset is not zero (the guard holds the
                                  * camera off its track or steers it back) */
  uint32_t reserved;             /* 0 */
} ct_debug_draw;

/* Called for library messages (backend choice, fallbacks, warnings), always on the thread
 * that made the call that produced the message, before that call returns. message is
 * valid only during the callback. */
typedef void (*ct_log_callback)(void* user_data, ct_log_level level, const char* message);

/* A host's job system, for a host that runs middleware on threads of its own (an engine's
 * task graph or job system, a console's fixed cores): given in ct_context_desc.job_system,
 * every thread cinetrack's work runs on is the host's, and cinetrack starts none.
 *
 * run_tasks  runs task(task_data, i) for every i in [0, task_count), on any of the
 *            host's threads (the calling one included), at once or in any order, and
 *            returns when every one has returned. cinetrack calls it from a thread of
 *            start_job's (a plan) or from a thread calling into cinetrack (a sync plan, a
 *            large ct_scene_classify_rays batch), never from inside one of its own tasks.
 * start_job  starts job(job_data) on one of the host's threads and returns at once. The
 *            job runs one whole plan (milliseconds to tens of milliseconds) and calls
 *            run_tasks; it must run exactly once, and ct_tracker_destroy waits for the
 *            tracker's job in flight, so the host's threads must keep running jobs
 *            while it waits.
 * concurrency how many of the host's threads run tasks at once (>= 1): cinetrack splits
 *            its work into a few times that many tasks.
 *
 * Tasks and jobs never let an exception or a longjmp out; they may run on any thread.
 * With a job system, Embree's BVH builds (ct_scene_add_mesh, and a ct_scene_commit that
 * changes static instances) run single-threaded on the thread that calls them, and the
 * Vulkan driver's own threads, if any, are the driver's. The struct is copied at
 * ct_context_create; the functions and user_data must stay valid for the context's life
 * and every scene and tracker made from it. */
typedef void (*ct_task_fn)(void* task_data, uint32_t task_index);
typedef void (*ct_job_fn)(void* job_data);
typedef void (*ct_run_tasks_fn)(void* user_data, ct_task_fn task, void* task_data,
                                uint32_t task_count);
typedef void (*ct_start_job_fn)(void* user_data, ct_job_fn job, void* job_data);
typedef struct ct_job_system {
  uint32_t struct_size;      /* sizeof(ct_job_system) */
  uint32_t concurrency;      /* >= 1, see above */
  ct_run_tasks_fn run_tasks; /* must not be NULL */
  ct_start_job_fn start_job; /* must not be NULL */
  void* user_data;           /* passed back to run_tasks and start_job */
} ct_job_system;

/* log_callback and log_user_data must stay valid until the context and every scene and
 * tracker made from it are destroyed: those objects log through their context. On 64-bit
 * platforms the compiler puts 4 bytes of padding after worker_threads; bindings that
 * mirror the struct must reproduce it.
 *
 * worker_threads is the budget of the whole context: the threads its plans, ray batches
 * and BVH builds run on, for all its scenes and trackers together, the plans' own thread
 * included. 0 means CT_DEFAULT_WORKER_THREADS. One of them is a plan thread that runs the
 * async plans of every tracker of the context, one at a time, each spread over the rest,
 * which are TBB workers (the process's TBB pool holds at most one fewer worker than the
 * machine has hardware threads, whatever the budget). The plan thread starts with the
 * first async plan; a context whose trackers plan only inside their updates (async off)
 * runs on the calling thread and the TBB workers. docs/INTEGRATION.md says how to choose
 * the number. With job_system, worker_threads is ignored.
 *
 * scene_memory_limit_bytes (appended after 0.1.0; 0 = no limit) caps the geometry each
 * scene of the context may hold, counted as 12 bytes per vertex plus 12 per triangle of
 * every mesh added and not removed, plus 128 bytes per instance. An add that would pass
 * it fails with CT_ERROR_OUT_OF_MEMORY and changes nothing. The library's copies and
 * acceleration structures take a small multiple of the counted bytes.
 *
 * job_system (appended after 0.2.0; NULL = cinetrack's own threads, above) runs all of
 * the context's work on the host's threads (ct_job_system). */
typedef struct ct_context_desc {
  uint32_t struct_size;        /* sizeof(ct_context_desc) */
  int32_t backend;             /* a ct_backend_kind; 0 = AUTO */
  uint32_t worker_threads;     /* the context's thread budget; 0 = CT_DEFAULT_WORKER_THREADS */
  ct_log_callback log_callback; /* may be NULL */
  void* log_user_data;         /* passed back to log_callback; may be NULL */
  uint64_t scene_memory_limit_bytes; /* per scene, see above (0 = no limit) */
  const ct_job_system* job_system;   /* may be NULL, see above */
} ct_context_desc;

/* ---- Library ---------------------------------------------------------------------- */

/* The library's version as CT_MAKE_VERSION(major, minor, patch). Compare with CT_VERSION
 * to detect a header/library mismatch. Thread-safe. */
CT_API uint32_t ct_version(void);

/* The reason for the last error returned on the calling thread; "" if none yet. The
 * string stays valid until the next cinetrack call on this thread. Never NULL. */
CT_API const char* ct_last_error_message(void);

/* A static English name for a status ("CT_ERROR_NOT_FOUND"); never NULL. */
CT_API const char* ct_status_name(ct_status status);

/* ---- Context ---------------------------------------------------------------------- */

/* Creates a context: the backend and worker threads shared by its scenes and trackers.
 *   desc        may be NULL for all defaults (AUTO, CT_DEFAULT_WORKER_THREADS, no log).
 *   out_context receives the handle; must not be NULL. Unchanged on error.
 * Errors: INVALID_ARGUMENT (NULL out_context, struct_size too small, unknown backend,
 *         worker_threads above CT_MAX_WORKER_THREADS, a job_system whose struct_size
 *         is too small, whose concurrency is 0 or above CT_MAX_WORKER_THREADS, or whose
 *         run_tasks or start_job is NULL),
 *         BACKEND_UNAVAILABLE (the backend asked for is not built in or cannot run here).
 * AUTO picks Vulkan only for a hardware GPU with ray-tracing pipelines, never a CPU
 * implementation of Vulkan, else Embree, and logs which it chose at CT_LOG_INFO. */
CT_API ct_status ct_context_create(const ct_context_desc* desc, ct_context* out_context);

/* The backend the context runs on (never AUTO). */
CT_API ct_status ct_context_backend(ct_context context, ct_backend_kind* out_kind);

/* Destroys the context. Scenes and trackers made from it that are still alive are
 * reported through the log callback at CT_LOG_WARNING ("still owns N scene(s) and M
 * tracker(s)") and keep working until they are destroyed themselves. NULL is a no-op. */
CT_API void ct_context_destroy(ct_context context);

/* ---- Scene ------------------------------------------------------------------------ */

/* Creates an empty scene on the context's backend. out_scene must not be NULL. */
CT_API ct_status ct_scene_create(ct_context context, ct_scene* out_scene);

/* Adds a mesh: geometry only, in the world once instanced.
 *   xyz            vertex_count * 3 floats (metres), copied. Must be finite.
 *   indices        triangle_count * 3 vertex indices, each < vertex_count, copied.
 *                  Triangles are counter-clockwise seen from outside; meshes should be
 *                  closed so that a camera inside one reads as a collision.
 *   out_mesh_id    receives the new id (never 0).
 * Errors: INVALID_ARGUMENT for NULL pointers, zero or over-maximum counts, non-finite
 * coordinates or an index at or past vertex_count; OUT_OF_MEMORY when the mesh would take
 * the scene past its context's scene_memory_limit_bytes. */
CT_API ct_status ct_scene_add_mesh(ct_scene scene, const float* xyz, uint32_t vertex_count,
                                   const uint32_t* indices, uint32_t triangle_count,
                                   uint32_t* out_mesh_id);

/* Removes a mesh that no instance uses. Errors: NOT_FOUND, INVALID_STATE (instances left). */
CT_API ct_status ct_scene_remove_mesh(ct_scene scene, uint32_t mesh_id);

/* Places a mesh in the world.
 *   transform16   column-major 4x4, affine (last row 0 0 0 1), finite, invertible: every
 *                 column of its 3x3 part at least CT_MIN_AXIS_SCALE long, and those columns,
 *                 normalised, with |determinant| > 1e-9 (the same rule for static and
 *                 dynamic instances, and for ct_scene_set_transform). Mirroring is
 *                 allowed: facing stays physical.
 *   flags         CT_INSTANCE_* bits.
 * Static instances (no DYNAMIC flag) go into a structure rebuilt only when a static
 * instance changes; flag anything that moves as DYNAMIC. OUT_OF_MEMORY when the instance
 * would take the scene past its context's scene_memory_limit_bytes. */
CT_API ct_status ct_scene_add_instance(ct_scene scene, uint32_t mesh_id, const double* transform16,
                                       uint32_t flags, uint32_t* out_instance_id);

/* Moves an instance. Visible to rays after the next ct_scene_commit. Setting the
 * transform the instance already has is no edit. */
CT_API ct_status ct_scene_set_transform(ct_scene scene, uint32_t instance_id,
                                        const double* transform16);

/* The velocity of a DYNAMIC instance, for motion prediction: plans of the commits that
 * follow also trace the scene as it will be every 0.125 s up to 1.5 s ahead, the
 * instance carried on at these velocities (config prediction.instance_motion) and grown
 * by a margin for what a straight line misses (config prediction.moving_margin_m), so they steer
 * around a box about to fly into the view rather than react once it has.
 *   linear_velocity3    m/s, world, 3 doubles. Not NULL.
 *   angular_velocity3   rad/s, world, about an axis through the instance's origin (the
 *                       translation of its transform; a rigid body's centre of mass
 *                       when the mesh is centred on it). NULL for none.
 * Kept until set again; zero for both ends the prediction of the instance. Cost: while
 * any instance has a velocity, the first tracker update after a commit that launches a
 * plan rebuilds the dynamic structure once per motion slice (docs/BENCHMARKS.md gives
 * the cost); other frames pay nothing more.
 * Errors: INVALID_ARGUMENT (NULL scene or linear_velocity3, a non-finite number, a speed
 * above 1e4), NOT_FOUND (instance_id), INVALID_STATE (a static instance). */
CT_API ct_status ct_scene_set_instance_velocity(ct_scene scene, uint32_t instance_id,
                                                const double* linear_velocity3,
                                                const double* angular_velocity3);

/* Removes an instance. */
CT_API ct_status ct_scene_remove_instance(ct_scene scene, uint32_t instance_id);

/* Publishes every edit since the last commit to rays and plans. Plans already in flight
 * keep tracing the scene as it was when they started. Cost: rebuilds the structure of
 * dynamic instances; static geometry only when a static instance changed. A commit
 * without edits since the last one publishes nothing and costs nothing, so committing
 * every frame is fine: the tracker then sees the same scene, and its occlusion trigger
 * (config schedule.occluded_rays) does not take a static wall for something new. */
CT_API ct_status ct_scene_commit(ct_scene scene);

/* Classifies rays against the last committed scene: each ray runs from origins[i] to
 * targets[i] (xyz floats, world), stopping 1e-4 m short of the target.
 *   classes_out   count bytes, each a ct_ray_class. Caller-owned.
 * count must be 1..CT_MAX_RAYS_PER_CALL. Thread-safe against other classify calls on the
 * same scene, not against edits of it.
 * Errors: INVALID_ARGUMENT (NULL pointers, count, a non-finite or out-of-bound
 * coordinate); DEVICE_LOST (VULKAN_RT: the GPU was lost; destroy and recreate the
 * context); OUT_OF_MEMORY (no device memory for the batch). On any error classes_out is
 * left untouched. */
CT_API ct_status ct_scene_classify_rays(ct_scene scene, const float* origins, const float* targets,
                                        uint32_t count, uint8_t* classes_out);

/* Destroys the scene handle. Trackers made on it keep it alive until they are destroyed.
 * NULL is a no-op. */
CT_API void ct_scene_destroy(ct_scene scene);

/* ---- Tracker ---------------------------------------------------------------------- */

/* Creates a tracker that plans camera tracks through scene.
 *   config_json   a JSON object overriding defaults (see docs/CONFIG.md), or NULL for all
 *                 defaults. Unknown keys, wrong types and out-of-range values are errors
 *                 whose message names the key.
 * The tracker holds a reference to the scene; several trackers may share one scene.
 * Samples the track set (a few ms for the default 2400 tracks). Starts no thread: with
 * threads.async on, its plans run on the context's plan thread (ct_context_desc) or as jobs of
 * the host's job system. */
CT_API ct_status ct_tracker_create(ct_scene scene, const char* config_json, ct_tracker* out_tracker);

/* Replaces the goal viewpoints, in priority order.
 *   viewpoints    count * 3 doubles: distance (m, in (0, CT_MAX_DISTANCE]), elevation (degrees in (-90, 90)
 *                 above the target's horizontal plane), azimuth (degrees about +Y, 0 =
 *                 straight behind the target, positive = to its right). Copied.
 *   count         1..CT_MAX_VIEWPOINTS.
 * Takes effect at the next plan. */
CT_API ct_status ct_tracker_set_viewpoints(ct_tracker tracker, const double* viewpoints, uint32_t count);

/* Starts over: clock at 0, no track, adaptive scales back to their start; the next update
 * plans at once.
 *   camera_position   3 doubles, or NULL to start at the best viewpoint around the target. */
CT_API ct_status ct_tracker_reset(ct_tracker tracker, const ct_target_state* target,
                                  const double* camera_position);

/* Advances the tracker's clock by dt seconds (0..60) and writes the camera pose for the new
 * time into out_pose (whose struct_size the caller sets). With threads.async on, plans run on
 * the tracker's worker, launched ahead of their start by the measured plan latency in
 * wall-clock time, which assumes dt close to the wall time that passed; a call waits for
 * the plan in flight only once the tracker's clock has reached its start time and has run
 * more than twice as fast as the wall clock since the plan was launched (a host running
 * faster than real time), counted in ct_tracker_stats.async_waits and logged at
 * CT_LOG_WARNING; a host at real time is never stalled by a late plan. With threads.async off, a plan that falls due runs inside this call
 * (deterministic: same inputs, same poses). One call runs at most one plan. The first
 * update after creation resets at the given target state, then advances the clock by dt.
 * A target that jumped further than the config's schedule.teleport_distance_m without a
 * ct_tracker_reset gets one (a cut to the best viewpoint, counted in
 * ct_tracker_stats.teleport_cuts) but the clock keeps running. So does a frame whose dt
 * is at least the config's tracks.horizon_s (long_frame_cuts; a paused host may resume with one
 * long frame), and a camera found more than twice its reach from the target one horizon
 * or more after the last reset or cut (lost_camera_cuts); both are logged at
 * CT_LOG_WARNING. A target out of sight with no way back in the played plan gets an
 * editor's cut to a viewpoint that sees it (config group cuts, editor_cuts). Every cut
 * sets out_pose's cut and cut_reason for the frame it is shown in. Every pose is finite.
 * The pose is the played track's point, except while the config's view guard
 * (view_guard.release_s) holds the camera off it because something committed since the
 * plan blocks the view; ct_tracker_get_plan always gives the track itself. */
CT_API ct_status ct_tracker_update(ct_tracker tracker, double dt, const ct_target_state* target,
                                   ct_camera_pose* out_pose);

/* Gives the host's own prediction B(t) of the target (used with CT_PREDICTOR_HOST):
 *   positions   count * 3 doubles, the target's base at now + i * step_s. Copied.
 *   count       1..CT_MAX_PREDICTION_POINTS; step_s in (0, CT_MAX_TIME_STEP].
 * Beyond its end the path holds its last point. */
CT_API ct_status ct_tracker_set_prediction(ct_tracker tracker, const double* positions, uint32_t count,
                                           double step_s);

/* Switches the predictor for the following plans. With CT_PREDICTOR_HOST and no path given
 * yet, plans fall back to constant velocity (ct_tracker_stats.predictor_fallback says so). */
CT_API ct_status ct_tracker_set_predictor(ct_tracker tracker, ct_predictor_kind predictor);

/* Gives the player's look request, applied from the next ct_tracker_update: the camera
 * shown turns in that update, about the target sphere's centre, and the plans take the
 * direction asked for as their first goal viewpoint (ahead of those of
 * ct_tracker_set_viewpoints, so ct_tracker_stats.goal_viewpoint counts it as 0) and follow
 * it, still avoiding occlusion and collision. A direction blocked by geometry (the
 * camera's radius, evaluation.camera_radius_m, touching a surface, or a surface between
 * the target and the camera or on the camera's way) stops the camera at the nearest
 * clear direction towards the planner's. The pitch keeps within orbit.pitch_min_deg and
 * orbit.pitch_max_deg of elevation, the distance within costs.distance_range_m. After
 * orbit.recenter_idle_s without input the camera recenters onto the planner's choice
 * over orbit.recenter_time_s, and the goals return to the configured viewpoints.
 *   CT_LOOK_RATE    a stick: the rates are held until the next call; call each frame, or
 *                   once with zeros when the stick is released.
 *   CT_LOOK_DELTA   a mouse: the deltas add up until the next update spends them.
 * A reset or a cut drops the request. Without any call the tracker's poses are exactly
 * those of a tracker without this input.
 * Errors: INVALID_ARGUMENT (NULL tracker or input, struct_size smaller than the first
 * ct_look_input, a mode that is no ct_look_mode, a value not finite or beyond
 * CT_MAX_LOOK_INPUT, each naming the field); the tracker is then unchanged. The same
 * thread rules as every tracker call: not concurrently with ct_tracker_update. */
CT_API ct_status ct_tracker_set_look_input(ct_tracker tracker, const ct_look_input* input);

/* Fills out_stats (struct_size set by the caller). */
CT_API ct_status ct_tracker_get_stats(ct_tracker tracker, ct_tracker_stats* out_stats);

/* Describes the played plan and writes its track as a polyline of point_count positions
 * sampled at the plan's steps.
 *   positions_out   capacity * 3 doubles, caller-owned; may be NULL when capacity is 0
 *                   (ask for point_count first). At most capacity points are written. */
CT_API ct_status ct_tracker_get_plan(ct_tracker tracker, ct_plan_info* out_plan, double* positions_out,
                                     uint32_t capacity);

/* Fills debug (struct_size and the buffers set by the caller) with what the tracker keeps
 * for drawing: the last plan's candidate and goal viewpoints and its CT_DEBUG_BEST_TRACKS
 * cheapest tracks, the target sphere and distance range, the sight rays of the last update
 * and the view guard's offset. Reads only values the tracker keeps anyway: no ray is cast
 * and no plan waited for, so it may be called every frame; the tracks are sampled once
 * per plan, when the plan is made.
 * Every count is written whatever the buffers' capacities. All or nothing: when a buffer
 * given (not NULL) is smaller than its count, the call returns INVALID_ARGUMENT naming
 * it, writes the counts and the fixed-size fields, and writes no buffer at all.
 * Errors: INVALID_ARGUMENT (NULL tracker or debug, struct_size smaller than the first
 * ct_debug_draw, a buffer NULL with a capacity above 0, a buffer too small). The same
 * thread rules as every tracker call: not concurrently with ct_tracker_update. */
CT_API ct_status ct_tracker_get_debug(ct_tracker tracker, ct_debug_draw* debug);

/* Writes the tracker's effective configuration as a JSON object: every key
 * ct_tracker_create takes, defaults included, with the viewpoints and predictor in force
 * now, so the text can be edited and passed to ct_tracker_create again.
 *   buffer     capacity bytes, caller-owned; may be NULL when capacity is 0.
 *   length     not NULL; always receives the size needed in bytes, terminating NUL included.
 * buffer NULL with capacity 0 asks for the size (CT_OK, nothing written). A capacity below
 * the size needed gives INVALID_ARGUMENT and leaves buffer untouched; otherwise the text
 * and its NUL are written. */
CT_API ct_status ct_tracker_get_config(ct_tracker tracker, char* buffer, size_t capacity,
                                       size_t* length);

/* Changes the tracker's run-time settings: json is an object of keys as ct_tracker_create
 * takes them (docs/CONFIG.md, whose key table marks each key "run time" or "creation"),
 * applied onto the configuration in force. The whole text is validated first: on any
 * error nothing changes. Run-time keys apply from the next plan (the tracker's per-frame
 * checks from the next update). A creation-only key with a value other than the one in
 * force gives INVALID_STATE, with a message naming the key; the same value is accepted,
 * so the text of ct_tracker_get_config, edited, may be passed back.
 * Errors: INVALID_ARGUMENT (NULL tracker or json, malformed JSON, an unknown key, a wrong
 * type or range, a broken cross-key rule), INVALID_STATE (a creation-only key). */
CT_API ct_status ct_tracker_set_config(ct_tracker tracker, const char* json);

/* Destroys the tracker, waiting for its plan in flight if any. NULL is a no-op. */
CT_API void ct_tracker_destroy(ct_tracker tracker);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* CINETRACK_CINETRACK_H */
