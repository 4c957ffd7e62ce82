#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Prints a scene x system table of the runs under a directory (any layout evaldata reads).

    /usr/bin/python3 samples/evaluation/plots/print_table.py RESULTS_DIR

Means over seeds of: mean visibility, share of frames fully occluded, mean partial-
occlusion episode, p95 jerk, frames inside geometry, in-range share, p99 update time.
"""

import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata as ed  # noqa: E402

COLUMNS = [("visibility_mean", "vis", "%.3f"), ("fully_occluded_share", "occluded", "%.3f"),
           ("partial_occlusion_mean_s", "episode s", "%.2f"), ("jerk_p95", "jerk p95", "%.0f"),
           ("inside_geometry_frames", "inside", "%.0f"), ("in_range_share", "in range", "%.3f"),
           ("update_us_p99", "update p99 us", "%.0f")]


def main(argv):
    if len(argv) != 1:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    runs = ed.find_runs(argv[0])
    if not runs:
        print("print_table: no runs under %s" % argv[0], file=sys.stderr)
        return 1
    label = ed.main_label(runs)
    runs = ed.select(runs, label=label)
    keys = []
    for r in runs:
        if (r.scene, r.system) not in keys:
            keys.append((r.scene, r.system))
    header = ["scene", "system", "seeds"] + [c[1] for c in COLUMNS]
    rows = []
    for scene, system in keys:
        group = ed.select(runs, scene=scene, system=system)
        cells = [scene, system, ",".join(str(r.seed) for r in group)]
        for key, _, pattern in COLUMNS:
            values = [r.metrics.get(key) for r in group if r.metrics.get(key) is not None]
            cells.append(pattern % np.mean(values) if values else "-")
        rows.append(cells)
    widths = [max(len(row[i]) for row in rows + [header]) for i in range(len(header))]
    for row in [header] + rows:
        print("  ".join(cell.ljust(w) if i < 3 else cell.rjust(w) for i, (cell, w) in enumerate(zip(row, widths))))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
