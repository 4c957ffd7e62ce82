#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Plots the orbit scenario's yaw over time (cinetrack_evaluate --orbit).

    plot_orbit.py DIR/orbit/yaw.csv OUT.png

One panel per scene (the open, between two walls): for each case the turn the player asked
for (dashed) and the turn the shown camera made (solid), in degrees from its azimuth just
before the input, against the seconds since the input began; the run without input in grey.
"""

import csv
import sys

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    series = {}
    with open(argv[1]) as f:
        for row in csv.DictReader(f):
            s = series.setdefault(row["case"], {"t": [], "asked": [], "shown": [], "none": []})
            s["t"].append(float(row["t"]))
            s["asked"].append(float(row["requested_deg"]))
            s["shown"].append(float(row["shown_deg"]))
            s["none"].append(float(row["shown_without_input_deg"]))
    for s in series.values():
        # The azimuth wraps at +-180 degrees; a turn runs on past it.
        for key in ("shown", "none"):
            s[key] = list(np.degrees(np.unwrap(np.radians(s[key]))))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, scene, title in ((axes[0], "open", "in the open"), (axes[1], "wall", "between two walls")):
        cases = [c for c in series if c.startswith(scene + "_")]
        for i, case in enumerate(cases):
            s = series[case]
            colour = "C%d" % i
            ax.plot(s["t"], s["asked"], "--", color=colour, linewidth=1)
            ax.plot(s["t"], s["shown"], "-", color=colour, label=case[len(scene) + 1:])
        if cases:
            longest = max(cases, key=lambda c: len(series[c]["t"]))
            ax.plot(series[longest]["t"], series[longest]["none"], "-", color="0.6",
                    label="no input")
        ax.set_title(title)
        ax.set_xlabel("seconds since the input began")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("yaw turned (deg): asked dashed, shown solid")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)


if __name__ == "__main__":
    main(sys.argv)
