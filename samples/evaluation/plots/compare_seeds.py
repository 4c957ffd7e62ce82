#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Compares configurations of one system over the same seeds, scene by scene.

    /usr/bin/python3 samples/evaluation/plots/compare_seeds.py NAME=DIR NAME=DIR [...]

Each DIR holds runs of the same scenes and seeds (cinetrack_evaluate --matrix ... --out
DIR, with its --set options). The first is the reference. Prints a Markdown table: per
scene and configuration the mean over seeds of each figure, +- one standard error, and in
brackets the difference from the reference in standard errors of the difference
(docs/RESULTS.md, "Pruned plans by default"). A difference under 2 is within noise.
"""

import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata as ed  # noqa: E402

# (metric, header, format, compared)
COLUMNS = [("visibility_mean", "vis. mean", "%.4f", True),
           ("fully_occluded_share", "fully occl.", "%.4f", True),
           ("partial_occlusion_mean_s", "episode mean s", "%.3f", True),
           ("occlusion_episodes", "episodes / run", "%.1f", True),
           ("inside_geometry_frames", "inside frames / run", "%.1f", True),
           ("jerk_p95", "jerk p95", "%.0f", True),
           ("in_range_share", "in range", "%.4f", True),
           ("plan_ms_mean", "plan ms, mean", "%.1f", False)]


def mean_and_error(values):
    values = np.asarray([v for v in values if v is not None], dtype=float)
    if len(values) == 0:
        return None, None, 0
    error = values.std(ddof=1) / math.sqrt(len(values)) if len(values) > 1 else 0.0
    return float(values.mean()), float(error), len(values)


def cell(fmt, stats, reference, compared):
    mean, error, n = stats
    if n == 0:
        return "-"
    text = (fmt + " ± " + fmt) % (mean, error)
    if reference is None or not compared:
        return text
    ref_mean, ref_error, _ = reference
    spread = math.hypot(error, ref_error)
    if spread > 0:
        text += " (%+.1f)" % ((mean - ref_mean) / spread)
    return text


def main(argv):
    pairs = [a.split("=", 1) for a in argv]
    if len(pairs) < 2 or any(len(p) != 2 for p in pairs):
        print(__doc__.strip(), file=sys.stderr)
        return 2
    configs = []
    for name, root in pairs:
        runs = ed.find_runs(root)
        if not runs:
            print("compare_seeds: no runs under %s" % root, file=sys.stderr)
            return 1
        configs.append((name, runs))
    scenes = sorted({r.scene for _, runs in configs for r in runs}, key=ed.scene_order)
    print("| scene | configuration (seeds) | " + " | ".join(c[1] for c in COLUMNS) + " |")
    print("|---|---|" + "---|" * len(COLUMNS))
    for scene in scenes:
        reference = None
        for index, (name, runs) in enumerate(configs):
            chosen = ed.select(runs, scene=scene)
            if not chosen:
                continue
            stats = [mean_and_error(r.metrics.get(c[0]) for r in chosen) for c in COLUMNS]
            cells = [cell(c[2], s, reference[i] if reference else None, c[3])
                     for i, (c, s) in enumerate(zip(COLUMNS, stats))]
            print("| %s | %s (%d) | %s |" % (scene, name, len(chosen), " | ".join(cells)))
            if index == 0:
                reference = stats
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
