#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the hard scenes (samples/scenes/hard/*.json) and the bus mesh (bus.gltf, bus.bin).

    python3 samples/scenes/hard/generate.py [--out DIR]

Every layout is drawn from a fixed seed with Python's own random.Random (its sequence for an
integer seed is stable across Python 3 versions), so running this again writes the same
files. The target's body (a 0.3 m x 1.8 m capsule) must stay clear of static geometry; the
placement rules below keep trunks, bushes, pillars and walls a margin away from the paths,
and tests/samples (ScenePaths.TargetNeverPassesThroughGeometry) checks the result exactly.
"""

import argparse
import json
import math
import os
import random
import struct

GROUND = [0.36, 0.38, 0.33]
WALL = [0.75, 0.72, 0.66]
CEILING = [0.62, 0.62, 0.66]


def box(name, centre, size, color=WALL, yaw=0.0):
    o = {"name": name, "shape": "box", "position": [round(c, 4) for c in centre],
         "size": [round(s, 4) for s in size], "color": color}
    if yaw:
        o["rotation_deg"] = [0, round(yaw, 3), 0]
    return o


def box_span(name, lo, hi, color=WALL):
    """An axis-aligned box from its two corners."""
    centre = [(a + b) / 2 for a, b in zip(lo, hi)]
    size = [b - a for a, b in zip(lo, hi)]
    return box(name, centre, size, color)


def cylinder(name, x, z, radius, height, color, y0=0.0, segments=12):
    return {"name": name, "shape": "cylinder", "position": [round(x, 4), round(y0 + height / 2, 4),
                                                            round(z, 4)],
            "radius": round(radius, 4), "height": round(height, 4), "color": color,
            "segments": segments}


def sphere(name, centre, radius, color, segments=12, rings=6):
    return {"name": name, "shape": "sphere", "position": [round(c, 4) for c in centre],
            "radius": round(radius, 4), "color": color, "segments": segments, "rings": rings}


def floor(x0, x1, z0, z1, color=GROUND):
    return box_span("floor", [x0, -0.2, z0], [x1, 0.0, z1], color)


def segment_distance(px, pz, ax, az, bx, bz):
    """Horizontal distance from (px, pz) to the segment a-b."""
    dx, dz = bx - ax, bz - az
    length2 = dx * dx + dz * dz
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((px - ax) * dx + (pz - az) * dz) / length2))
    return math.hypot(px - (ax + t * dx), pz - (az + t * dz))


def path_distance(px, pz, points):
    return min(segment_distance(px, pz, a[0], a[2], b[0], b[2]) for a, b in zip(points, points[1:]))


def path_length(points):
    return sum(math.dist(a, b) for a, b in zip(points, points[1:]))


def scene(name, description, duration, objects, target, dynamic=None):
    s = {"format": "cinetrack-scene", "version": 1, "name": name, "description": description,
         "duration_s": duration, "objects": objects, "target": target}
    if dynamic is not None:
        s["dynamic"] = dynamic
    return s


# ---- forest ---------------------------------------------------------------------------------

def forest():
    rng = random.Random(2701)
    path = [[-24, 0, -20], [-16, 0, -8], [-20, 0, 4], [-8, 0, 12], [2, 0, 4], [10, 0, 14],
            [20, 0, 6], [16, 0, -8]]
    objects = [floor(-32, 30, -28, 22)]
    trunks = 0
    while trunks < 2000:
        x, z = rng.uniform(-30, 28), rng.uniform(-26, 20)
        radius = rng.uniform(0.05, 0.2)
        height = rng.uniform(7, 14)
        # The body's radius, the rounded corners' cut and a hand's breadth.
        if path_distance(x, z, path) < radius + 0.4:
            continue
        objects.append(cylinder(f"trunk{trunks}", x, z, radius, height, [0.36, 0.26, 0.18]))
        trunks += 1
    bushes = 0
    while bushes < 520:
        x, z = rng.uniform(-30, 28), rng.uniform(-26, 20)
        radius = rng.uniform(0.45, 1.0)
        y = rng.uniform(1.9, 3.0)
        d = path_distance(x, z, path)
        # Over the path a bush must hang above the body's 1.8 m; beside it, keep clear.
        if y - radius < 1.95 and d < radius + 0.5:
            continue
        if d > 5:
            continue  # undergrowth where a camera behind the target would be
        objects.append(sphere(f"bush{bushes}", [x, y, z], radius, [0.2, 0.42, 0.16]))
        bushes += 1
    shrubs = 0
    while shrubs < 200:
        x, z = rng.uniform(-30, 28), rng.uniform(-26, 20)
        radius = rng.uniform(0.3, 0.6)
        if path_distance(x, z, path) < radius + 0.6:
            continue
        objects.append(sphere(f"shrub{shrubs}", [x, radius * 0.8, z], radius, [0.25, 0.5, 0.2]))
        shrubs += 1
    speed = 1.8
    duration = math.ceil(path_length(path) / speed + 4)
    return scene("forest", "Thin trunks (0.1 to 0.4 m) among undergrowth hanging at the camera's "
                 "height (1.9 to 3.2 m) over a winding path.", duration, objects,
                 {"speed": speed, "turn_radius": 1.0, "waypoints": path})


# ---- interiors ------------------------------------------------------------------------------

def wall_x(name, x, z0, z1, y0, y1, doors=(), t=0.2, door_top=2.1, color=WALL):
    """A wall at x (thickness t) from z0 to z1, y0 to y1, with doors as (z centre, width)."""
    out = []
    cuts = sorted(doors)
    z = z0
    for k, (zc, w) in enumerate(cuts):
        if zc - w / 2 > z + 1e-6:
            out.append(box_span(f"{name}.{k}", [x - t / 2, y0, z], [x + t / 2, y1, zc - w / 2], color))
        if y0 + door_top < y1:
            out.append(box_span(f"{name}.lintel{k}", [x - t / 2, y0 + door_top, zc - w / 2],
                                [x + t / 2, y1, zc + w / 2], color))
        z = zc + w / 2
    if z1 > z + 1e-6:
        out.append(box_span(f"{name}.end", [x - t / 2, y0, z], [x + t / 2, y1, z1], color))
    return out


def wall_z(name, z, x0, x1, y0, y1, doors=(), t=0.2, door_top=2.1, color=WALL):
    out = []
    x = x0
    for k, (xc, w) in enumerate(sorted(doors)):
        if xc - w / 2 > x + 1e-6:
            out.append(box_span(f"{name}.{k}", [x, y0, z - t / 2], [xc - w / 2, y1, z + t / 2], color))
        if y0 + door_top < y1:
            out.append(box_span(f"{name}.lintel{k}", [xc - w / 2, y0 + door_top, z - t / 2],
                                [xc + w / 2, y1, z + t / 2], color))
        x = xc + w / 2
    if x1 > x + 1e-6:
        out.append(box_span(f"{name}.end", [x, y0, z - t / 2], [x1, y1, z + t / 2], color))
    return out


def interiors():
    h = 2.4  # ceiling height
    door = 0.9
    hug = 0.4  # the target's distance from the wall on its right, m (its body is 0.3 m)
    o = [floor(-16, 20, -2, 16)]
    # Ground floor: 3 x 2 rooms of 6 x 6 m in [0, 18] x [0, 12] under a 2.4 m ceiling. The
    # target walks each room keeping the wall on its right 0.4 m away (turning left at the
    # corners, as one follows a wall), through 0.9 m doors set against the walls it follows.
    f = 0.1 + hug  # the route's distance from a wall's centre line
    o += wall_z("wall_south", 0, -0.1, 18.1, 0, h)
    o += wall_z("wall_north", 12, -0.1, 18.1, 0, h)
    o += wall_x("wall_east", 18, 0, 12, 0, h)
    sz0, sz1 = 6.1, 7.3  # the stair shaft's inside, against the z = 6 wall's line
    o += wall_x("wall_west", 0, 0, 12, 0, h, doors=[((sz0 + sz1) / 2, sz1 - sz0)])
    inner_doors = [(f, door), (6 - f, door), (6 + f, door), (12 - f, door)]
    for x in (6, 12):
        o += wall_x(f"wall_x{x}", x, 0.1, 11.9, 0, h, doors=[(z, door) for z in
                                                            (0.1 + door / 2, 5.9 - door / 2,
                                                             6.1 + door / 2, 11.9 - door / 2)])
    del inner_doors
    o += wall_z("wall_z6", 6, 0.1, 17.9, 0, h, doors=[(0.1 + door / 2, door)])
    o.append(box_span("ceiling", [-0.1, h, -0.1], [18.1, h + 0.2, 12.1], CEILING))
    # Furniture in the rooms' middles: what a camera behind the target swings into.
    wood = [0.5, 0.35, 0.25]
    o.append(box_span("shelf0", [8.0, 0, 2.4], [10.0, 2.0, 3.4], wood))
    o.append(box_span("table0", [13.6, 0, 2.2], [15.6, 0.8, 3.6], wood))
    o.append(box_span("shelf1", [8.0, 0, 8.6], [10.0, 2.0, 9.6], wood))
    o.append(box_span("table1", [2.2, 0, 8.4], [4.2, 0.8, 9.8], wood))
    o.append(box_span("table2", [2.2, 0, 2.4], [4.2, 0.8, 3.6], wood))
    o.append(box_span("shelf2", [14.0, 0, 8.4], [15.0, 2.0, 9.8], wood))
    # The stairwell: a 1.2 m shaft west of the building, climbing 2.6 m over 8 m along -x
    # to a landing with an upper room (its ceiling 2.4 m above its floor).
    o.append({"name": "stair", "shape": "ramp", "position": [-4.0, 1.3, (sz0 + sz1) / 2],
              "size": [sz1 - sz0, 2.6, 8.0], "rotation_deg": [0, -90, 0], "color": [0.55, 0.5, 0.45]})
    o.append(box_span("stair_wall_s", [-8, 0, sz0 - 0.2], [0, 5.0, sz0], WALL))
    o.append(box_span("stair_wall_n", [-8, 0, sz1], [0, 5.0, sz1 + 0.2], WALL))
    o.append(box_span("stair_ceiling", [-8, 5.0, sz0 - 0.2], [-0.1, 5.2, sz1 + 0.2], CEILING))
    o.append(box_span("landing", [-14, 0, 0.8], [-8, 2.6, 10.2], [0.55, 0.5, 0.45]))
    up0, up1 = 2.6, 5.0
    o += wall_x("upper_east", -8.1, 0.8, 10.2, up0, up1, doors=[((sz0 + sz1) / 2, sz1 - sz0)],
                door_top=up1 - up0)
    o += wall_x("upper_west", -14, 0.8, 10.2, up0, up1)
    o += wall_z("upper_south", 0.9, -14, -8, up0, up1)
    o += wall_z("upper_north", 10.1, -14, -8, up0, up1)
    o.append(box_span("upper_ceiling", [-14.1, up1, 0.8], [-8, up1 + 0.2, 10.2], CEILING))
    o.append(box_span("upper_shelf", [-13.8, up0, 3.0], [-12.6, up0 + 2.0, 5.0], wood))
    # Round the south rooms, round the north rooms, back along the middle wall, out of the
    # west door and up the stairs (the climb starts 0.6 m before the stair's foot, so the
    # feet never dip below its slope), then left into the upper room.
    path = [[1.5, 0, 6 - f], [18 - f, 0, 6 - f], [18 - f, 0, f], [f, 0, f], [f, 0, 12 - f],
            [18 - f, 0, 12 - f], [18 - f, 0, 6 + f], [0.6, 0, 6 + f], [-8.0, 2.6, 6 + f],
            [-8.0 - 0.1 - f, 2.6, 6 + f], [-8.0 - 0.1 - f, 2.6, 1.6]]
    speed = 1.6
    duration = math.ceil(path_length(path) / speed + 3)
    return scene("interiors", "Six rooms under a 2.4 m ceiling joined by 0.9 m doors, walked with "
                 "the wall 0.4 m to the target's right, furniture, and a 1.2 m stairwell up to a "
                 "low upper room.", duration, o,
                 {"speed": speed, "turn_radius": 0.3, "waypoints": path})


# ---- crowd ----------------------------------------------------------------------------------

def crowd():
    rng = random.Random(2703)
    path = [[-16, 0, -16], [-4, 0, -8], [-14, 0, 2], [0, 0, 8], [10, 0, -2], [16, 0, 10],
            [4, 0, 16]]
    o = [floor(-24, 24, -24, 24)]
    # Pillars of a square, every 5 m, where they leave the path 0.7 m of room.
    k = 0
    for x in range(-20, 21, 5):
        for z in range(-20, 21, 5):
            if path_distance(x, z, path) < 0.4 + 0.7:
                continue
            o.append(cylinder(f"pillar{k}", x, z, 0.4, 6.0, [0.7, 0.68, 0.62], segments=16))
            k += 1
    # People: 1.8 m tall cylinders walking a line through a point of the target's path,
    # back and forth, at 1.0 to 1.6 m/s, each starting at a time drawn from the seed.
    people = 40
    total = path_length(path)
    for i in range(people):
        s = (i + 0.5) / people * total
        for a, b in zip(path, path[1:]):
            seg = math.dist(a, b)
            if s <= seg:
                px, pz = a[0] + (b[0] - a[0]) * s / seg, a[2] + (b[2] - a[2]) * s / seg
                break
            s -= seg
        angle = rng.uniform(0, math.pi)
        half = rng.uniform(5, 9)
        dx, dz = math.cos(angle) * half, math.sin(angle) * half
        speed = rng.uniform(1.0, 1.6)
        o.append({"name": f"person{i}", "shape": "cylinder",
                  "position": [round(px, 3), 0.9, round(pz, 3)], "radius": 0.28, "height": 1.8,
                  "segments": 10, "color": [0.8, 0.3 + 0.4 * rng.random(), 0.3],
                  "path": {"speed": round(speed, 3), "mode": "ping_pong",
                           "start_s": [0, round(4 * half / speed, 3)],
                           "waypoints": [[round(-dx, 3), 0, round(-dz, 3)],
                                         {"position": [round(dx, 3), 0, round(dz, 3)],
                                          "wait_s": round(rng.uniform(0, 1.5), 2)}]}})
    # Crates on carts crossing the square at 2 m/s, looping round a rectangle.
    for i in range(6):
        cx, cz = rng.uniform(-12, 12), rng.uniform(-12, 12)
        w, d = rng.uniform(6, 12), rng.uniform(6, 12)
        o.append({"name": f"crate{i}", "shape": "box", "position": [round(cx, 3), 0.75, round(cz, 3)],
                  "size": [1.2, 1.5, 1.2], "color": [0.7, 0.5, 0.25],
                  "path": {"speed": 2.0, "mode": "loop", "start_s": [0, round(2 * (w + d) / 2.0, 3)],
                           "waypoints": [[round(-w / 2, 3), 0, round(-d / 2, 3)],
                                         [round(w / 2, 3), 0, round(-d / 2, 3)],
                                         [round(w / 2, 3), 0, round(d / 2, 3)],
                                         [round(-w / 2, 3), 0, round(d / 2, 3)]]}})
    speed = 1.4
    duration = math.ceil(path_length(path) / speed + 3)
    return scene("crowd", "A pillared square crossed by 40 walking people and 6 crates on carts, "
                 "all waypoint movers whose start the seed draws; they walk into the target "
                 "(the path is marked as passing through geometry).", duration, o,
                 {"speed": speed, "turn_radius": 0.8, "waypoints": path,
                  "passes_through_geometry": True},
                 {"seed": 27003})


# ---- chase ----------------------------------------------------------------------------------

def bus_mesh():
    """A closed bus body 2.5 m wide, 3.2 m high, 11 m long, its nose bevelled, origin at the
    middle of its floor, as (positions, triangles), counter-clockwise seen from outside."""
    w, h, l, bevel = 1.25, 3.2, 5.5, 0.8
    # Eight corners of the profile extruded along z: the front top edge bevelled.
    profile = [(0.0, -l), (0.0, l), (h - bevel, l), (h, l - bevel), (h, -l)]  # (y, z), in order
    verts = []
    for x in (-w, w):
        for y, z in profile:
            verts.append((x, y, z))
    n = len(profile)
    tris = []
    # Sides: the +x side faces +x, the -x side -x.
    for k in range(1, n - 1):
        tris.append((0, k + 1, k))            # -x side
        tris.append((n, n + k, n + k + 1))    # +x side
    for k in range(n):
        a, b = k, (k + 1) % n
        tris.append((a, b, n + b))
        tris.append((a, n + b, n + a))
    return verts, tris


def fix_winding(verts, tris):
    """Orients every triangle outward (the body is convex: away from its centroid)."""
    cx = sum(v[0] for v in verts) / len(verts)
    cy = sum(v[1] for v in verts) / len(verts)
    cz = sum(v[2] for v in verts) / len(verts)
    out = []
    for a, b, c in tris:
        pa, pb, pc = verts[a], verts[b], verts[c]
        u = [pb[i] - pa[i] for i in range(3)]
        v = [pc[i] - pa[i] for i in range(3)]
        nrm = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
        mid = [(pa[i] + pb[i] + pc[i]) / 3 - (cx, cy, cz)[i] for i in range(3)]
        out.append((a, b, c) if sum(nrm[i] * mid[i] for i in range(3)) > 0 else (a, c, b))
    return out


def write_gltf(directory, name, verts, tris):
    positions = b"".join(struct.pack("<3f", *v) for v in verts)
    indices = b"".join(struct.pack("<3I", *t) for t in tris)
    with open(os.path.join(directory, name + ".bin"), "wb") as f:
        f.write(positions + indices)
    lo = [min(v[i] for v in verts) for i in range(3)]
    hi = [max(v[i] for v in verts) for i in range(3)]
    gltf = {
        "asset": {"version": "2.0", "generator": "samples/scenes/hard/generate.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"uri": name + ".bin", "byteLength": len(positions) + len(indices)}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(positions), "target": 34962},
            {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices), "target": 34963}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": len(verts), "type": "VEC3",
             "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5125, "count": 3 * len(tris), "type": "SCALAR"}],
    }
    with open(os.path.join(directory, name + ".gltf"), "w") as f:
        json.dump(gltf, f, indent=1)
        f.write("\n")


def chase():
    rng = random.Random(2704)
    pitch, street = 24.0, 8.0  # block pitch and street width: blocks of 16 m
    nodes = 5  # intersections 0..4 along each axis, at i * pitch
    o = [floor(-pitch, nodes * pitch, -pitch, nodes * pitch, [0.3, 0.3, 0.32])]
    half_block = (pitch - street) / 2
    for i in range(-1, nodes):
        for j in range(-1, nodes):
            cx, cz = (i + 0.5) * pitch, (j + 0.5) * pitch
            hgt = rng.uniform(8, 22)
            o.append(box(f"block{i + 1}_{j + 1}", [cx, hgt / 2, cz],
                         [2 * half_block, hgt, 2 * half_block], [0.6 + 0.2 * rng.random(), 0.55, 0.5]))
    # The route: intersection to intersection, never back the way it came, at 12 m/s.
    route = [(0, 0)]
    prev = None
    while len(route) < 22:
        i, j = route[-1]
        options = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                   if 0 <= i + di < nodes and 0 <= j + dj < nodes and (i + di, j + dj) != prev]
        prev = route[-1]
        route.append(rng.choice(options))
    path = [[i * pitch, 0, j * pitch] for i, j in route]
    # Arcades: pillars 0.5 m across, every 4 m along every street, 1.2 m from the blocks'
    # faces; low walls (0.9 m) and parked buses along the kerbs, never in the lane.
    k = 0
    for a in range(nodes):
        for b in range(-1, nodes):
            for side in (-1, 1):
                for step in range(1, 4):
                    along = (b + 0.5) * pitch + (step - 2) * 4.0
                    across = a * pitch + side * (street / 2 - 0.6)
                    o.append(cylinder(f"pillar{k}", across, along, 0.25, 4.5, [0.8, 0.78, 0.7]))
                    o.append(cylinder(f"pillar{k + 1}", along, across, 0.25, 4.5, [0.8, 0.78, 0.7]))
                    k += 2
    walls = 0
    buses = 0
    for a in range(nodes):
        for b in range(-1, nodes):
            kind = rng.random()
            side = rng.choice((-1, 1))
            along_c = (b + 0.5) * pitch
            across = a * pitch + side * 2.4
            vertical = rng.random() < 0.5
            if kind < 0.35:
                lo_along, hi_along = along_c - 3.0, along_c + 3.0
                lo_across, hi_across = across - 0.15 + side * 0.2, across + 0.15 + side * 0.2
                if vertical:
                    o.append(box_span(f"lowwall{walls}", [lo_across, 0, lo_along],
                                      [hi_across, 0.9, hi_along], [0.6, 0.6, 0.6]))
                else:
                    o.append(box_span(f"lowwall{walls}", [lo_along, 0, lo_across],
                                      [hi_along, 0.9, hi_across], [0.6, 0.6, 0.6]))
                walls += 1
            elif kind < 0.7:
                bus = {"name": f"bus{buses}", "shape": "mesh", "file": "bus.gltf",
                       "color": [0.85, 0.7, 0.1]}
                if vertical:
                    bus["position"] = [round(across, 3), 0, round(along_c, 3)]
                    bus["rotation_deg"] = [0, 0 if side > 0 else 180, 0]
                else:
                    bus["position"] = [round(along_c, 3), 0, round(across, 3)]
                    bus["rotation_deg"] = [0, 90 if side > 0 else -90, 0]
                o.append(bus)
                buses += 1
    speed = 12.0
    duration = math.ceil(path_length(path) / speed + 3)
    return scene("chase", "A vehicle chase at 12 m/s with sharp turns through a grid of 8 m "
                 "streets lined by arcades, low walls and parked buses (a glTF mesh).", duration, o,
                 {"speed": speed, "turn_radius": 2.0, "waypoints": path})


# ---- vertical -------------------------------------------------------------------------------

def vertical():
    o = [floor(-20, 24, -6, 66)]
    deck, thick = 4.5, 0.5
    # Up a ramp along +z (0 to 4.5 m over 16 m), over a 20 m bridge, down a ramp.
    o.append({"name": "ramp_up", "shape": "ramp", "position": [0, deck / 2, 8], "size": [3, deck, 16],
              "color": [0.6, 0.58, 0.55]})
    o.append(box_span("bridge_deck", [-1.5, deck - thick, 16], [1.5, deck, 36], [0.6, 0.58, 0.55]))
    o.append({"name": "ramp_down", "shape": "ramp", "position": [0, deck / 2, 44],
              "size": [3, deck, 16], "rotation_deg": [0, 180, 0], "color": [0.6, 0.58, 0.55]})
    for side in (-1, 1):
        x = side * 1.6
        o.append(box_span(f"parapet{side}", [x - 0.1, deck, 16], [x + 0.1, deck + 1.0, 36],
                          [0.7, 0.7, 0.7]))
    for z in (20, 26, 32):
        o.append(box_span(f"pier{z}", [-1.2, 0, z - 0.4], [1.2, deck - thick, z + 0.4],
                          [0.55, 0.55, 0.55]))
    # A low tunnel (2.3 m inside, 2.2 m wide) along x under the bridge at z = 29.
    tz, tw, th, tl = 29.0, 2.2, 2.3, 20.0
    o.append(box_span("tunnel_s", [-10, 0, tz - tw / 2 - 0.3], [10, th, tz - tw / 2], [0.5, 0.5, 0.52]))
    o.append(box_span("tunnel_n", [-10, 0, tz + tw / 2], [10, th, tz + tw / 2 + 0.3], [0.5, 0.5, 0.52]))
    o.append(box_span("tunnel_roof", [-10, th, tz - tw / 2 - 0.3], [10, th + 0.5, tz + tw / 2 + 0.3],
                      [0.45, 0.45, 0.48]))
    del tl
    # A second level walkway crossing over the tunnel's west mouth, 3.2 m up on columns.
    o.append(box_span("walkway", [-16, 3.0, 25], [-12, 3.3, 33], [0.6, 0.58, 0.55]))
    for x in (-16, -12):
        for z in (25, 33):
            o.append(cylinder(f"walkway_col{x}_{z}", x + (0.2 if x < -14 else -0.2), z, 0.2, 3.0,
                              [0.7, 0.7, 0.7]))
    # The target walks the middle of the ramps and deck, and through the tunnel (going -x,
    # its right is -z) 0.4 m from the wall on its right.
    lane = tz - tw / 2 + 0.4
    path = [[0, 0, -3], [0, 0, 0], [0, deck, 16], [0, deck, 36], [0, 0, 52], [0, 0, 58],
            [12, 0, 58], [12, 0, lane], [-14, 0, lane], [-14, 0, 14]]
    speed = 2.0
    duration = math.ceil(path_length(path) / speed + 3)
    return scene("vertical", "Up a ramp, over a bridge with parapets, down again and back under "
                 "it through a low tunnel (2.3 m inside), and under a walkway: the target passes "
                 "above and below the camera.", duration, o,
                 {"speed": speed, "turn_radius": 0.8, "waypoints": path})


def dump_scene(s):
    """The scene as JSON with one object per line: readable, and small enough to diff."""
    lines = ["{"]
    for key, value in s.items():
        if key == "objects":
            lines.append(' "objects": [')
            lines.append(",\n".join("  " + json.dumps(o) for o in value))
            lines.append(" ],")
        else:
            lines.append(" %s: %s," % (json.dumps(key), json.dumps(value)))
    lines[-1] = lines[-1].rstrip(",")
    lines.append("}")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", default=os.path.dirname(os.path.abspath(__file__)))
    args = parser.parse_args()
    verts, tris = bus_mesh()
    write_gltf(args.out, "bus", verts, fix_winding(verts, tris))
    for make in (forest, interiors, crowd, chase, vertical):
        s = make()
        with open(os.path.join(args.out, s["name"] + ".json"), "w") as f:
            f.write(dump_scene(s))
        print(f"{s['name']}: {len(s['objects'])} objects, {s['duration_s']} s")


if __name__ == "__main__":
    main()
