# SPDX-License-Identifier: MIT
"""A Python host of the release tarball: package_host.py embree|vulkan_rt VERSION.

Imports cinetrack.py from the tarball (PYTHONPATH) and loads the library it names
(CINETRACK_LIBRARY), asks for the backend explicitly, tracks a walking target past a wall
for two seconds and checks that the camera followed on that backend. Exits non-zero on
any failure."""
import math
import sys

import cinetrack

BOX_VERTICES = [(-0.5, -0.5, -0.5), (0.5, -0.5, -0.5), (0.5, 0.5, -0.5), (-0.5, 0.5, -0.5),
                (-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (0.5, 0.5, 0.5), (-0.5, 0.5, 0.5)]
BOX_TRIANGLES = [0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]


def box(x0, y0, z0, x1, y1, z1):
    return (x1 - x0, 0, 0, 0, 0, y1 - y0, 0, 0, 0, 0, z1 - z0, 0,
            0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1), 1)


def main(backend, version):
    expected = tuple(int(p) for p in version.split("."))
    if cinetrack.version() != expected or (cinetrack.VERSION_MAJOR, cinetrack.VERSION_MINOR,
                                           cinetrack.VERSION_PATCH) != expected:
        print("version: library %s, binding %d.%d.%d, package %s" % (
            cinetrack.version(), cinetrack.VERSION_MAJOR, cinetrack.VERSION_MINOR,
            cinetrack.VERSION_PATCH, version), file=sys.stderr)
        return 1
    with cinetrack.Context(backend) as context, context.create_scene() as scene:
        if context.backend != cinetrack.BackendKind[backend.upper()]:
            print("asked for %s, got %s" % (backend, context.backend), file=sys.stderr)
            return 1
        mesh = scene.add_mesh(BOX_VERTICES, BOX_TRIANGLES)
        scene.add_instance(mesh, box(-40, -1, -40, 40, 0, 40))
        scene.add_instance(mesh, box(1.5, 0, -30, 1.7, 3, 6))
        scene.commit()
        with cinetrack.Tracker(scene, {"threads": {"async": False}, "tracks": {"count": 400},
                                       "prediction": {"predictor": "constant_velocity"}}) as tracker:
            pose = None
            for frame in range(1, 121):
                t = frame / 60.0
                pose = tracker.update(1.0 / 60.0, {"position": (0, 0, -1.5 * t),
                                                    "velocity": (0, 0, -1.5),
                                                    "desired_velocity": (0, 0, -1.5)})
                if not all(math.isfinite(v) for v in pose.position):
                    print("frame %d: the camera position is not finite" % frame, file=sys.stderr)
                    return 1
            stats = tracker.stats()
            if stats.plans < 1 or stats.backend != int(context.backend):
                print("plans %d on backend %d" % (stats.plans, stats.backend), file=sys.stderr)
                return 1
            print("python host: %s, version %s, %d plans, camera at (%.2f, %.2f, %.2f)" % (
                context.backend.name, version, stats.plans, *pose.position))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
