# SPDX-License-Identifier: MIT
"""The scene and probe of tests/client/c_tracker_host.c, for the Python binding tests."""
import math

BOX_VERTICES = [(-0.5, -0.5, -0.5), (0.5, -0.5, -0.5), (0.5, 0.5, -0.5), (-0.5, 0.5, -0.5),
                (-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (0.5, 0.5, 0.5), (-0.5, 0.5, 0.5)]
BOX_TRIANGLES = [0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5]

CONFIG = {"threads": {"async": False}, "tracks": {"count": 800},
          "prediction": {"predictor": "constant_velocity"}}
SPEED = 1.5
DT = 1.0 / 60.0
FRAMES = 600


def box_transform(x0, y0, z0, x1, y1, z1):
    """Column-major 4x4 placing the unit box on [x0, x1] x [y0, y1] x [z0, z1]."""
    return (x1 - x0, 0, 0, 0,
            0, y1 - y0, 0, 0,
            0, 0, z1 - z0, 0,
            0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1), 1)


def build_scene(scene):
    """Floor, a wall on the target's right, a pillar on its left; committed. Returns the
    box mesh id and the instance ids."""
    box = scene.add_mesh(BOX_VERTICES, BOX_TRIANGLES)
    instances = [
        scene.add_instance(box, box_transform(-40, -1, -40, 40, 0, 40)),   # floor
        scene.add_instance(box, box_transform(1.5, 0, -30, 1.7, 3, 6)),    # wall on the right
        scene.add_instance(box, box_transform(-3.5, 0, -9, -2.5, 3, -8)),  # pillar on the left
    ]
    scene.commit()
    return box, instances


def probe(scene, camera, centre):
    """Fraction of 64 rays from the camera that reach the target sphere (radius 0.4 m)."""
    from cinetrack import RayClass
    if math.dist(camera, centre) < 0.7:
        return 0.0
    origins, targets = [], []
    for i in range(64):
        y = 1.0 - (2.0 * i + 1.0) / 64.0
        r = math.sqrt(1.0 - y * y)
        phi = 2.399963229728653 * i
        origins.append(tuple(camera))
        targets.append((centre[0] + 0.4 * r * math.cos(phi), centre[1] + 0.4 * y,
                        centre[2] + 0.4 * r * math.sin(phi)))
    classes = scene.classify_rays(origins, targets)
    return sum(1 for c in classes if c == RayClass.VISIBLE) / 64.0
