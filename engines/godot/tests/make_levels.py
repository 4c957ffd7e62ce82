#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the engine tests' levels (levels/*.tscn) as Godot 3 scene text.

The levels are built from boxes: each wall, pillar, ramp and bridge is a StaticBody with a
BoxShape and a CubeMesh of the same size (its looks), so that the engine's physics, which
the probes query, and cinetrack, which reads the shapes, see the same solids. Layers: bit 1
is what the cameras count as the scene, bit 2 what the target walks on and bumps into;
static geometry is on both, the moving crates only on bit 1 (they pass through the
target rather than pin it). Run it again after changing a level: python3 make_levels.py
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


class Level:
    def __init__(self, name):
        self.name = name
        self.subs = []        # (id, text)
        self.shape_ids = {}   # size -> (shape id, mesh id)
        self.nodes = []

    def _box_resources(self, size):
        key = tuple(round(s, 4) for s in size)
        if key not in self.shape_ids:
            sid = len(self.subs) + 1
            self.subs.append((sid, '[sub_resource type="BoxShape" id=%d]\nextents = Vector3( %g, %g, %g )\n'
                              % (sid, size[0] / 2, size[1] / 2, size[2] / 2)))
            mid = len(self.subs) + 1
            self.subs.append((mid, '[sub_resource type="CubeMesh" id=%d]\nsize = Vector3( %g, %g, %g )\n'
                              % (mid, size[0], size[1], size[2])))
            self.shape_ids[key] = (sid, mid)
        return self.shape_ids[key]

    @staticmethod
    def _xf(centre, yaw=0.0, pitch=0.0):
        # Basis rows of R = Ry(yaw) * Rx(pitch), as the scene format writes them.
        cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
        rows = [[cy, sy * sp, sy * cp], [0.0, cp, -sp], [-sy, cy * sp, cy * cp]]
        vals = [v for r in rows for v in r] + list(centre)
        return 'Transform( %s )' % ', '.join('%.6g' % v for v in vals)

    def box(self, name, centre, size, yaw=0.0, pitch=0.0, kind="StaticBody", layer=3, script=None,
            props=None):
        sid, mid = self._box_resources(size)
        lines = ['[node name="%s" type="%s" parent="."]' % (name, kind),
                 'transform = %s' % self._xf(centre, yaw, pitch),
                 'collision_layer = %d' % layer, 'collision_mask = 0']
        if script:
            lines.append('script = ExtResource( %d )' % script)
        for k, v in (props or {}).items():
            lines.append('%s = %s' % (k, v))
        self.nodes.append('\n'.join(lines) + '\n')
        self.nodes.append('[node name="Shape" type="CollisionShape" parent="%s"]\nshape = SubResource( %d )\n'
                          % (name, sid))
        self.nodes.append('[node name="Mesh" type="MeshInstance" parent="%s"]\nmesh = SubResource( %d )\n'
                          % (name, mid))

    def write(self, start, waypoints, crates=()):
        ext = ['[ext_resource path="res://tests/target_driver.gd" type="Script" id=1]',
               '[ext_resource path="res://tests/crate_mover.gd" type="Script" id=2]']
        cap = len(self.subs) + 1
        self.subs.append((cap, '[sub_resource type="CapsuleShape" id=%d]\nradius = 0.35\nheight = 1.1\n' % cap))
        for i, (centre, size, axis, amplitude, period, phase) in enumerate(crates):
            self.box("Crate%d" % i, centre, size, kind="KinematicBody", layer=1, script=2,
                     props={"axis": "Vector3( %g, %g, %g )" % axis, "amplitude": "%g" % amplitude,
                            "period": "%g" % period, "phase": "%g" % phase})
        wp = ', '.join('%g, %g, %g' % (x, 0.0, z) for x, z in waypoints)
        target = ['[node name="Target" type="KinematicBody" parent="."]',
                  'transform = Transform( 1, 0, 0, 0, 1, 0, 0, 0, 1, %g, %g, %g )' % start,
                  'collision_layer = 0', 'collision_mask = 2', 'script = ExtResource( 1 )',
                  'waypoints = PoolVector3Array( %s )' % wp]
        self.nodes.append('\n'.join(target) + '\n')
        self.nodes.append('[node name="Shape" type="CollisionShape" parent="Target"]\n'
                          'transform = Transform( 1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0.9, 0 )\n'
                          'shape = SubResource( %d )\n' % cap)
        text = ['[gd_scene load_steps=%d format=2]\n' % (len(ext) + len(self.subs) + 1)]
        text += [e + '\n' for e in ext]
        text += [s for _, s in self.subs]
        text.append('[node name="%s" type="Spatial"]\n' % self.name)
        text += self.nodes
        with open(os.path.join(HERE, 'levels', self.name + '.tscn'), 'w') as f:
            f.write('\n'.join(text))


def corridor():
    """An L-shaped corridor 3 m wide under a 2.6 m ceiling, with two door walls (1.4 m
    wide, 2.1 m high openings) on each leg."""
    L = Level("corridor")
    h, w, t = 2.6, 3.0, 0.3
    L.box("Floor", (5, -0.25, -12), (24, 0.5, 36))
    # Leg 1 along -Z from z=2 to z=-22, x in [-1.5, 1.5].
    L.box("Leg1Left", (-w / 2 - t / 2, h / 2, -10), (t, h, 24))
    L.box("Leg1Right", (w / 2 + t / 2, h / 2, -8.5), (t, h, 21))
    L.box("Leg1Ceiling", (0, h + t / 2, -10), (w + 2 * t, t, 24))
    L.box("Leg1End", (0, h / 2, 2 + t / 2), (w, h, t))
    L.box("Far", (7.25, h / 2, -22 - t / 2), (18.1, h, t))
    # Leg 2 along +X from x=1.5 to x=16, z in [-22, -19].
    L.box("Leg2Near", (8.75 + 0.0, h / 2, -19 + t / 2), (14.5, h, t))
    L.box("Leg2Ceiling", (8.75, h + t / 2, -20.5), (14.5, t, w + 2 * t))
    L.box("Leg2End", (16 + t / 2, h / 2, -20.5), (t, h, w))
    for i, z in enumerate((-6.0, -14.0)):
        side = (w - 1.4) / 2
        L.box("Door%dLeft" % i, (-w / 2 + side / 2, h / 2, z), (side, h, t))
        L.box("Door%dRight" % i, (w / 2 - side / 2, h / 2, z), (side, h, t))
        L.box("Door%dLintel" % i, (0, 2.1 + (h - 2.1) / 2, z), (1.4, h - 2.1, t))
    for i, x in enumerate((6.0, 11.0)):
        side = (w - 1.4) / 2
        L.box("Door%dNear" % (i + 2), (x, h / 2, -19 - side / 2), (t, h, side))
        L.box("Door%dFar" % (i + 2), (x, h / 2, -22 + side / 2), (t, h, side))
        L.box("Door%dLintel" % (i + 2), (x, 2.1 + (h - 2.1) / 2, -20.5), (t, h - 2.1, 1.4))
    L.write((0, 0.1, 0), [(0, -20.5), (14.5, -20.5), (0, -20.5), (0, 0)])
    return L


def pillars():
    """A 28 x 28 m hall with a 4 m grid of pillars; four crates (KinematicBody) slide
    across the target's square path."""
    L = Level("pillars")
    L.box("Floor", (0, -0.25, 0), (30, 0.5, 30))
    for i, (cx, cz, sx, sz) in enumerate(((0, -14.15, 28.6, 0.3), (0, 14.15, 28.6, 0.3),
                                          (-14.15, 0, 0.3, 28), (14.15, 0, 0.3, 28))):
        L.box("Wall%d" % i, (cx, 2, cz), (sx, 4, sz))
    n = 0
    for x in (-10, -6, -2, 2, 6, 10):
        for z in (-10, -6, -2, 2, 6, 10):
            L.box("Pillar%d" % n, (x, 2, z), (0.8, 4, 0.8))
            n += 1
    size = (1.2, 1.6, 1.2)
    crates = [((0, 0.8, 8), size, (0, 0, 1), 2.5, 5.0, 0.0),
              ((8, 0.8, 0), size, (1, 0, 0), 2.5, 6.0, 0.25),
              ((0, 0.8, -8), size, (0, 0, 1), 2.5, 5.5, 0.5),
              ((-8, 0.8, 0), size, (1, 0, 0), 2.5, 4.5, 0.75)]
    L.write((-8, 0.1, 8), [(8, 8), (8, -8), (-8, -8), (-8, 8)], crates)
    return L


def bridge():
    """A ramp up to a 2 m platform, a 1.6 m wide bridge without rails over a gap with
    pillars under it, and a ramp down at the far end."""
    L = Level("bridge")
    L.box("Floor", (0, -0.25, -15), (24, 0.5, 50))
    rise, run = 2.0, 8.0
    pitch = math.atan2(rise, run)
    length = math.hypot(rise, run)
    # Up along -Z from z=0 to z=-8, the platform from -8 to -12, the bridge from -12 to
    # -22, a second platform -22 to -26, down from -26 to -34.
    L.box("RampUp", (0, rise / 2 - 0.1, -run / 2), (3, 0.2, length), pitch=pitch)
    L.box("PlatformA", (0, rise / 2, -10), (6, rise, 4))
    L.box("Bridge", (0, rise - 0.15, -17), (1.6, 0.3, 10))
    L.box("PlatformB", (0, rise / 2, -24), (6, rise, 4))
    L.box("RampDown", (0, rise / 2 - 0.1, -26 - run / 2), (3, 0.2, length), pitch=-pitch)
    for i, z in enumerate((-14.5, -17.0, -19.5)):
        L.box("Under%d" % i, (2.5, 1.0, z), (0.6, 2.0, 0.6))
        L.box("Under%db" % i, (-2.5, 1.0, z), (0.6, 2.0, 0.6))
    L.box("WallL", (-5, 2.0, -12), (0.3, 4, 12))
    L.box("WallR", (5, 2.0, -22), (0.3, 4, 12))
    L.box("Arch", (0, 4.2, -17), (4, 0.4, 1.0))
    L.write((0, 0.1, 3), [(0, -36), (6, -36), (6, 3), (0, 3)])
    return L


if __name__ == "__main__":
    os.makedirs(os.path.join(HERE, "levels"), exist_ok=True)
    for make in (corridor, pillars, bridge):
        make()
