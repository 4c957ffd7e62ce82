#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""A short tracking session through the Python binding: a floor, a wall and a pillar, a
target that walks down a corridor and turns, the camera pose every half second, and the
tracker's stats at the end.

    CINETRACK_LIBRARY=build/capi/libcinetrack.so /usr/bin/python3 samples/python/track_demo.py

(Without CINETRACK_LIBRARY the binding looks in the repository's build*/capi/ folders.)
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, os.pardir, os.pardir, "capi", "bindings", "python"))

import cinetrack  # noqa: E402

BOX_VERTICES = [(-0.5, -0.5, -0.5), (0.5, -0.5, -0.5), (0.5, 0.5, -0.5), (-0.5, 0.5, -0.5),
                (-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (0.5, 0.5, 0.5), (-0.5, 0.5, 0.5)]
BOX_TRIANGLES = [0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]


def box(x0, y0, z0, x1, y1, z1):
    """Column-major 4x4 that stretches the unit box over [x0, x1] x [y0, y1] x [z0, z1]."""
    return (x1 - x0, 0, 0, 0, 0, y1 - y0, 0, 0, 0, 0, z1 - z0, 0,
            0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1), 1)


def target_at(t, speed=1.5, turn_at=4.0):
    """Walks -Z, then turns left (towards -X) at a constant yaw rate for a quarter turn."""
    if t < turn_at:
        heading, yaw_rate = 0.0, 0.0
        x, z = 0.0, -speed * t
    else:
        yaw_rate = (math.pi / 2) / 2.0  # a quarter turn in 2 s
        heading = min(yaw_rate * (t - turn_at), math.pi / 2)
        if heading >= math.pi / 2:
            yaw_rate = 0.0
        # integrate the arc in closed form up to the current heading, then straight on
        radius = speed / ((math.pi / 2) / 2.0)
        arc_end = turn_at + 2.0
        h = heading
        x = -radius * (1 - math.cos(h))
        z = -speed * turn_at - radius * math.sin(h)
        if t > arc_end:
            x -= speed * (t - arc_end)
    forward = (-math.sin(heading), 0.0, -math.cos(heading))
    velocity = tuple(speed * c for c in forward)
    return cinetrack.TargetState(position=(x, 0.0, z), velocity=velocity, desired_velocity=velocity,
                                 yaw_rate=yaw_rate)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=8.0, help="length of the session (default 8)")
    parser.add_argument("--tracks", type=int, default=800, help="sampled tracks (default 800)")
    args = parser.parse_args()

    print("cinetrack %d.%d.%d from %s" % (cinetrack.version() + (cinetrack.library_path(),)))
    log = lambda level, message: print("  [%s] %s" % (level.name, message))
    with cinetrack.Context(cinetrack.BackendKind.AUTO, log=log) as context, \
            context.create_scene() as scene:
        print("backend:", context.backend.name)
        mesh = scene.add_mesh(BOX_VERTICES, BOX_TRIANGLES)
        scene.add_instance(mesh, box(-40, -1, -40, 40, 0, 40))      # floor
        scene.add_instance(mesh, box(1.5, 0, -12, 1.7, 3, 6))       # a wall on the right
        scene.add_instance(mesh, box(-3.5, 0, -5, -2.5, 3, -4))     # a pillar on the left
        scene.commit()

        config = {"threads": {"async": False}, "tracks": {"count": args.tracks},
                  "prediction": {"predictor": "constant_velocity"}}
        with cinetrack.Tracker(scene, config) as tracker:
            dt = 1.0 / 60.0
            frames = int(round(args.seconds / dt))
            pose = cinetrack.CameraPose()
            print("%6s  %-26s %-26s %-32s %s" % ("t (s)", "target", "camera", "orientation (x y z w)",
                                                 "visibility"))
            for frame in range(1, frames + 1):
                t = frame * dt
                target = target_at(t)
                tracker.update(dt, target, out=pose)
                if frame % 30 == 0:
                    fmt = lambda v: "(" + ", ".join("%6.2f" % c for c in v) + ")"
                    print("%6.2f  %-26s %-26s %-32s %.2f" % (t, fmt(target.position), fmt(pose.position),
                                                             fmt(pose.orientation), pose.visibility))
            stats = tracker.stats()
            info, polyline = tracker.plan()
            print("plans %d (dropped %d, failed %d), last plan %.1f ms, %d rays, best cost %.3f"
                  % (stats.plans, stats.dropped_plans, stats.failed_plans, stats.last_plan_ms,
                     stats.last_plan_rays, stats.best_cost))
            print("adaptive scales +x %.2f -x %.2f +y %.2f -y %.2f" % tuple(stats.scales))
            if info.has_plan:
                print("played plan: goal viewpoint %d, horizon %.2f s, %d points from (%.2f, %.2f, %.2f) "
                      "to (%.2f, %.2f, %.2f)" % ((info.goal_viewpoint, info.horizon, len(polyline))
                                                 + polyline[0] + polyline[-1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
