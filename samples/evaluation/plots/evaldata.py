# SPDX-License-Identifier: MIT
"""Reading what cinetrack_evaluate writes, for the plots and docs/RESULTS.md.

A run directory is <label>/<scene>/<system>/seed<S>/ holding timeseries.csv and
summary.json (samples/evaluation/README.md is the contract). The label is the path
between the results root and the scene: "matrix" for the comparison matrix,
"sweeps/<name>" for a sweep, "" when the runs sit straight under the root.

Also a small reader of the scene files (samples/scenes/README.md), enough to draw each
object's footprint on the ground plane for the top-down maps.
"""

import json
import math
import os
import re

import numpy as np

FPS = 60.0
SYSTEMS = ["cinetrack", "deoccluder", "spring_arm", "local_sampler"]
SCENES = ["toy_maze", "columns_gate", "spheres", "dynamic"]
SYSTEM_COLORS = {
    "cinetrack": "#1f5fbf",
    "deoccluder": "#d62728",
    "spring_arm": "#2ca02c",
    "local_sampler": "#ff7f0e",
    "follow": "#7f7f7f",
}
SYSTEM_LABELS = {
    "cinetrack": "cinetrack",
    "deoccluder": "deoccluder (Cinemachine)",
    "spring_arm": "spring arm (Unreal)",
    "local_sampler": "local sampler",
    "follow": "follow (fixed offset, no geometry)",
}

_SEED_DIR = re.compile(r"^seed(\d+)$")


class Run:
    """One run: its place in the results tree, its summary and (loaded on demand) its CSV."""

    def __init__(self, path, label, scene, system, seed):
        self.path = path
        self.label = label
        self.scene = scene
        self.system = system
        self.seed = seed
        with open(os.path.join(path, "summary.json")) as f:
            self.summary = json.load(f)
        self._series = None

    @property
    def metrics(self):
        return self.summary.get("metrics", {})

    @property
    def config(self):
        return self.summary.get("config", {})

    @property
    def series(self):
        """The time series as a dict of float arrays, NaN where a cell is empty."""
        if self._series is None:
            self._series = read_timeseries(os.path.join(self.path, "timeseries.csv"))
        return self._series

    def frames_dir(self):
        frames = os.path.join(self.path, "frames")
        return frames if os.path.isdir(frames) else None


def read_timeseries(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    table = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=float,
                          filling_values=np.nan, invalid_raise=False)
    if table.ndim == 1:
        table = table.reshape(1, -1) if table.size else np.empty((0, len(header)))
    return {name: table[:, i] for i, name in enumerate(header)}


def find_runs(root):
    """Every run under root, sorted by label, scene, system and seed."""
    runs = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames.sort()
        if "summary.json" not in filenames or "timeseries.csv" not in filenames:
            continue
        seed_match = _SEED_DIR.match(os.path.basename(dirpath))
        rel = os.path.relpath(dirpath, root).split(os.sep)
        if not seed_match or len(rel) < 3:
            continue
        label = "/".join(rel[:-3])
        runs.append(Run(dirpath, label, rel[-3], rel[-2], int(seed_match.group(1))))
    order = {s: i for i, s in enumerate(SYSTEMS)}
    runs.sort(key=lambda r: (r.label, scene_order(r.scene), order.get(r.system, 99), r.system,
                             r.seed))
    return runs


def scene_order(scene):
    return SCENES.index(scene) if scene in SCENES else len(SCENES)


def select(runs, label=None, scene=None, system=None, seed=None):
    return [r for r in runs
            if (label is None or r.label == label) and (scene is None or r.scene == scene)
            and (system is None or r.system == system) and (seed is None or r.seed == seed)]


def main_label(runs):
    """The label whose runs compare the systems: "matrix" when present, else the label with
    the most systems (the demo's runs sit straight under its root)."""
    labels = sorted({r.label for r in runs})
    if "matrix" in labels:
        return "matrix"
    if not labels:
        return None
    return max(labels, key=lambda l: (len({r.system for r in runs if r.label == l}), l == ""))


def load_matrix(root):
    for candidate in (os.path.join(root, "matrix", "matrix.json"), os.path.join(root, "matrix.json")):
        if os.path.isfile(candidate):
            with open(candidate) as f:
                return json.load(f)
    return None


def occlusion_episodes(visibility):
    """Durations in seconds of the maximal runs of frames with visibility < 1 (the runner's
    own definition of a partial-occlusion episode)."""
    below = np.asarray(visibility) < 1.0
    durations = []
    length = 0
    for b in below:
        if b:
            length += 1
        elif length:
            durations.append(length / FPS)
            length = 0
    if length:
        durations.append(length / FPS)
    return np.array(durations)


def rolling_mean(values, window):
    values = np.asarray(values, dtype=float)
    if window <= 1 or values.size == 0:
        return values
    valid = np.isfinite(values)
    filled = np.where(valid, values, 0.0)
    kernel = np.ones(window)
    sums = np.convolve(filled, kernel, mode="same")
    counts = np.convolve(valid.astype(float), kernel, mode="same")
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(counts > 0, sums / counts, np.nan)


# Two-sided 95 % quantiles of Student's t by degrees of freedom (numpy has no t
# distribution and scipy is not a dependency).
_T95 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306,
        9: 2.262, 10: 2.228, 11: 2.201, 12: 2.179, 13: 2.160, 14: 2.145, 15: 2.131,
        16: 2.120, 17: 2.110, 18: 2.101, 19: 2.093, 20: 2.086, 25: 2.060, 30: 2.042}


def t95(dof):
    if dof <= 0:
        return float("nan")
    if dof in _T95:
        return _T95[dof]
    lower = [d for d in _T95 if d < dof]
    return _T95[max(lower)] if dof <= 30 else 1.96


def mean_interval(stack):
    """Mean over runs (rows) and the half-width of its 95 % confidence interval, per column."""
    stack = np.asarray(stack, dtype=float)
    n = np.sum(np.isfinite(stack), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.nanmean(stack, axis=0)
        sd = np.nanstd(stack, axis=0, ddof=1) if stack.shape[0] > 1 else np.zeros(stack.shape[1])
        half = np.array([t95(int(k) - 1) for k in n]) * sd / np.sqrt(np.maximum(n, 1))
    return mean, half


# --- Scene footprints -------------------------------------------------------------------

def _rotation(deg):
    """World from object rotation, Z applied first, then X, then Y (the scene format's order)."""
    x, y, z = (math.radians(v) for v in deg)
    rx = np.array([[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]])
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    rz = np.array([[math.cos(z), -math.sin(z), 0], [math.sin(z), math.cos(z), 0], [0, 0, 1]])
    return ry @ rx @ rz


def _unit_points(shape):
    """Points whose convex hull is the unit shape (in [-0.5, 0.5]^3)."""
    if shape in ("box", "ramp", "wedge", "mesh"):
        return np.array([[sx, sy, sz] for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)
                         for sz in (-0.5, 0.5)])
    angles = np.linspace(0, 2 * math.pi, 32, endpoint=False)
    ring = np.stack([0.5 * np.cos(angles), np.zeros_like(angles), 0.5 * np.sin(angles)], axis=1)
    if shape in ("cylinder", "column"):
        return np.concatenate([ring + [0, -0.5, 0], ring + [0, 0.5, 0]])
    # A sphere: rings at several latitudes, so a rotated ellipsoid projects right.
    points = []
    for lat in np.linspace(-math.pi / 2, math.pi / 2, 9):
        points.append(np.stack([0.5 * math.cos(lat) * np.cos(angles),
                                np.full_like(angles, 0.5 * math.sin(lat)),
                                0.5 * math.cos(lat) * np.sin(angles)], axis=1))
    return np.concatenate(points)


def _size_of(obj):
    shape = obj.get("shape", "box")
    if "size" in obj:
        size = obj["size"]
        return np.array(size if isinstance(size, list) else [size] * 3, dtype=float)
    radius = float(obj.get("radius", 0.5))
    height = float(obj.get("height", 2 * radius))
    if shape in ("cylinder", "column"):
        return np.array([2 * radius, height, 2 * radius])
    return np.array([2 * radius] * 3)


def _hull(points):
    """Convex hull of 2-d points (monotone chain), counter-clockwise."""
    pts = sorted(set(map(tuple, np.round(points, 6))))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def scene_footprints(scene_file):
    """Each object of a scene file as a footprint on the ground plane: a dict with the
    polygon's x and z corners, the object's bottom and top heights, colour and name, and
    for a sliding object the polygon swept over its whole range. Meshes (OBJ files) are
    drawn as the box of their scale around their origin, as a hint only."""
    with open(scene_file) as f:
        scene = json.load(f)
    footprints = []
    for i, obj in enumerate(scene.get("objects", [])):
        shape = obj.get("shape", "box")
        rot = _rotation(obj.get("rotation_deg", [0, 0, 0]))
        size = _size_of(obj) if shape != "mesh" else np.array(
            obj.get("scale", [1, 1, 1]) if isinstance(obj.get("scale", 1), list)
            else [obj.get("scale", 1)] * 3, dtype=float)
        local = _unit_points(shape) * size
        world = local @ rot.T + np.array(obj["position"], dtype=float)
        entry = {
            "name": obj.get("name", "objects[%d]" % i),
            "polygon": _hull(world[:, [0, 2]]),
            "bottom": float(world[:, 1].min()),
            "top": float(world[:, 1].max()),
            "color": obj.get("color", [0.7, 0.7, 0.7]),
            "swept": None,
        }
        slide = obj.get("slide")
        if slide:
            axis = np.array(slide["axis"], dtype=float)
            axis /= np.linalg.norm(axis)
            lo, hi = slide["range"]
            swept = np.concatenate([world + axis * lo, world + axis * hi])
            entry["swept"] = _hull(swept[:, [0, 2]])
        footprints.append(entry)
    return scene, footprints


def replace_block(path, block, begin, end):
    """Writes block (which starts with begin and ends with end) into the file at path in
    place of the text between those markers; where the file has none yet, before its
    "## Discussion" section, or else at its end."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        text = ""
    start, stop = text.find(begin), text.find(end)
    if start >= 0 and stop > start:
        text = text[:start] + block + text[stop + len(end):]
    elif "\n## Discussion\n" in text:  # where make_results.py keeps it
        at = text.find("\n## Discussion\n") + 1
        text = text[:at] + block + "\n\n" + text[at:]
    else:
        text = text.rstrip() + "\n\n" + block + "\n"
    with open(path, "w") as f:
        f.write(text)
