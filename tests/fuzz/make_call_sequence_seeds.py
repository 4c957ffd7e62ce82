#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the seed programs of the call-sequence fuzz target into corpus/call_sequence/.

Each seed is a byte program in the encoding call_sequence_fuzz.cpp reads (one byte picks
the call, the following bytes its arguments), spelled out here call by call so that the
fuzzer starts from call sequences that reach deep states: a scene with geometry, a tracker
planning through it, edits while it tracks, destruction in unusual orders. Run it again
after changing the encoding.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus", "call_sequence")

NO = 1  # a byte that makes every chance(n) false and orNull() keep the pointer


def fraction(value):
    """mostlyNumber() of an ordinary value in [-20, 20)."""
    raw = max(-32768, min(32767, int(round(value * 1638.4))))
    return [NO] + list(struct.pack("<h", raw))


def pick(index=0):
    return [NO, index]


def context_create(backend_index=1, threads_index=1):
    return [0, 4, backend_index, threads_index, NO, NO, NO, NO]  # log, no memory limit, desc, out


def scene_create():
    return [2] + pick() + [NO]


CUBE = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_TRIANGLES = [0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                  3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]


def add_cube_mesh(scene=0):
    program = [4, len(CUBE) - 1, len(CUBE_TRIANGLES) // 3 - 1]
    for vertex in CUBE:
        for c in vertex:
            program += [NO] + fraction(c)
    for i in CUBE_TRIANGLES:
        program += [NO, i]
    program += [NO, NO]  # counts kept
    return program + pick(scene) + [NO, NO, NO]


# Indices into the fuzz target's extremeScale() and longFrame() tables.
SCALE_1E_30, SCALE_1E_20 = 0, 1
FRAME_5, FRAME_10, FRAME_30, FRAME_60 = 1, 2, 3, 5


def transform(scale=(1, 1, 1), translation=(0, 0, 0), angle=0.0, extreme_scale=None):
    program = fraction(angle) + fraction(0) + fraction(1) + fraction(0)
    program += fraction(scale[0] - 0.1) + fraction(scale[1] - 0.1) + [NO] + fraction(scale[2] - 0.1)
    for t in translation:
        program += fraction(t)
    if extreme_scale is None:
        return program + [NO, NO]
    return program + [NO, 6, extreme_scale]  # the degenerate byte picks a uniform scale


def add_instance(flags=0, mesh=0, **placement):
    return [6] + transform(**placement) + [flags] + pick() + [NO, mesh] + [NO, NO]


def set_transform(instance=0, **placement):
    return [7] + transform(**placement) + pick() + [NO, instance] + [NO]


def commit():
    return [9] + pick()


def tracker_create(config=0):
    return [11, config] + pick() + [NO]


def update(frames=8, z=0.0, speed=1.5, long_frame=None, tracker=0):
    program = [13] + pick(tracker) + [frames - 1, 4, 0]
    # Per axis: position, velocity / 0.2, desired velocity / 0.2 (the target reader's order).
    for value in (0, 0, 0, 0, 0, 0, z, -speed / 0.2, -speed / 0.2):
        program += fraction(value)
    program += fraction(0)  # yaw rate
    for _ in range(frames):
        # The frame-kind byte: 6 picks a long frame from the table, NO a 1/60 s one.
        program += ([6, long_frame] if long_frame is not None else [NO]) + [4, NO, NO]
    return program


NUMBER_1E19, NUMBER_1E30 = 8, 9  # number()'s kinds


def set_viewpoints(distance_kind, tracker=0):
    """One viewpoint (4 m, 10 degrees up, behind) whose distance becomes number(kind)."""
    program = [15, 0] + fraction(3) + fraction(10 / 4) + fraction(0)
    return program + [0, 0, distance_kind] + [NO] + pick(tracker) + [NO]


def classify(rays):
    program = [10, len(rays) - 1]
    for origin, target in rays:
        for o, t in zip(origin, target):
            program += [NO] + fraction(o) + [NO] + fraction(t)
    return program + [NO] + pick() + [NO, NO, NO]


def stats():
    return [18, 4] + pick() + [NO]


def plan():
    return [19, 4, 20] + pick() + [NO, NO]


def debug(viewpoints=8, track_points=64, sight_rays=6):
    """ct_tracker_get_debug with every buffer given and the capacities asked for."""
    return [22, NO, NO, NO, NO, NO, viewpoints, track_points, sight_rays] + pick() + [NO]


def world():
    program = context_create() + scene_create() + add_cube_mesh()
    program += add_instance(scale=(19.9, 0.5, 19.9), translation=(0, -0.5, -10))
    program += add_instance(scale=(0.5, 1.5, 0.5), translation=(2.5, 1.5, -6))
    program += add_instance(flags=1, scale=(0.3, 0.3, 0.3), translation=(-1, 2, -4))
    return program + commit()


def small_memory_limit_context():
    return [0, 4, 1, 1, NO, 0, 5, NO, NO]  # scene_memory_limit_bytes = 64 * 5: one cube fits


SEEDS = {
    "memory_limit": small_memory_limit_context() + scene_create() + add_cube_mesh() + add_cube_mesh()
    + add_instance() + add_instance(flags=1, translation=(3, 0, 0)) + commit()
    + classify([((0, 5, 0), (0, -5, 0))]),
    "empty_world": context_create() + scene_create() + commit(),
    "classify": world() + classify([((0, 5, 0), (0, -5, 0)), ((0, 0.2, 0), (0, 0.2, -20)), ((2.5, 1.5, -6), (2.5, 1.5, 0))]),
    "track": world() + tracker_create(0) + update(8) + stats() + plan() + update(8, z=-0.2),
    "track_while_editing": world() + tracker_create(1) + update(4) + set_transform(2, scale=(0.3, 0.3, 0.3), translation=(0, 2, -3))
    + commit() + update(4, z=-0.1) + [8] + pick() + [NO, 1] + commit() + update(8, z=-0.2),
    "async_tracker_destroy_scene_first": world() + tracker_create(2) + update(8) + [3, 0] + update(8, z=-0.2) + [1, 0]
    + update(4, z=-0.3) + [12, 0],
    # Debug data before the first plan (nothing to hold), after it (buffers too small for
    # the tracks: refused, nothing written) and with no room at all.
    "debug_draw": world() + tracker_create(0) + debug() + update(8) + debug() + debug(0, 0, 0) + update(2),
    "context_destroyed_first": world() + tracker_create(3) + [1, 0] + update(8) + stats(),
    # Values that once aborted the library or carried the camera off (issue: inputs the
    # library accepts must never abort it): huge viewpoint distances, frames as long as
    # the horizon and longer, sync and async, near-singular scales on static and dynamic
    # instances, and camera lengths at and past their bound.
    "huge_viewpoint_distances": world() + tracker_create(0) + update(4) + set_viewpoints(NUMBER_1E19)
    + set_viewpoints(NUMBER_1E30) + update(8, z=-0.1),
    "long_frames": world() + tracker_create(0) + update(1) + update(4, long_frame=FRAME_30)
    + update(4, long_frame=FRAME_60) + update(3, long_frame=FRAME_10) + update(2, long_frame=FRAME_5)
    + tracker_create(2) + update(4, long_frame=FRAME_30, tracker=1) + update(8, tracker=1),
    "near_singular_scales": world() + add_instance(flags=1, translation=(0, 1, -3), extreme_scale=SCALE_1E_20)
    + add_instance(flags=0, translation=(0, 1, -3), extreme_scale=SCALE_1E_30)
    + add_instance(flags=1, translation=(1, 1, -3), extreme_scale=SCALE_1E_30) + commit()
    + tracker_create(0) + update(8) + classify([((0, 5, 0), (0, -5, -3))]),
    "camera_lengths_at_the_bound": world() + tracker_create(5) + update(8) + update(2, long_frame=FRAME_10)
    + update(8) + tracker_create(7) + tracker_create(6) + update(8, tracker=1),
    "two_trackers_one_scene": world() + tracker_create(0) + tracker_create(4) + update(6) + [13, NO, 1, 5, 4, 0]
    + fraction(0) * 9 + fraction(0) + [NO, 4, NO, NO] * 6,
}


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, program in SEEDS.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(bytes(b & 0xFF for b in program))
    print("wrote %d seeds to %s" % (len(SEEDS), OUT))


if __name__ == "__main__":
    main()
