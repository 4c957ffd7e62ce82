#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Where a cinetrack run's jerk comes from: its frames by how many frames they follow the
last switch to a new plan (the frame whose `plan_count` changed is phase 0).

    jerk_by_replan.py RUN_DIR [RUN_DIR ...] [--phases N]

For each run (a directory holding timeseries.csv) it prints the run's jerk p95 and median,
the mean jerk at each phase 0..N-1 (phases of N and more pooled in the last), and where the
frames at or above the p95 fall: how many at each phase, and their share within the first
`--window` frames after a switch. A jerk that comes from the switches, as blend's fade of
the velocity change does (docs/RESULTS.md, "Smooth where nothing happens"), crowds into
the first frames after each; one from the target's own path spreads over every phase.
A frame's jerk is the third difference of four positions, so it reflects a switch up to
three frames later.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata  # noqa: E402


def phases_since_switch(plan_count):
    """Frames since plan_count last changed; -1 before the first plan."""
    phase = np.full(len(plan_count), -1, dtype=int)
    last = None
    previous = np.nan
    for i, count in enumerate(plan_count):
        if not np.isnan(count) and count != previous:
            last = i
            previous = count
        if last is not None:
            phase[i] = i - last
    return phase


def summarize(jerk, phase, phases, window):
    defined = ~np.isnan(jerk) & (phase >= 0)
    j, p = jerk[defined], np.minimum(phase[defined], phases - 1)
    p95 = float(np.quantile(j, 0.95))
    high = j >= p95
    counts = np.bincount(p[high], minlength=phases)
    return {
        "frames": int(len(j)),
        "p95": p95,
        "median": float(np.median(j)),
        "mean_by_phase": [float(j[p == k].mean()) if np.any(p == k) else float("nan")
                          for k in range(phases)],
        "high_by_phase": [int(c) for c in counts],
        "high_share_in_window": float(counts[:window].sum() / max(1, high.sum())),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", help="run directories holding timeseries.csv")
    parser.add_argument("--phases", type=int, default=16, help="phases shown (default 16)")
    parser.add_argument("--window", type=int, default=8,
                        help="frames after a switch counted as its window (default 8)")
    args = parser.parse_args()
    if args.phases < 1 or not 1 <= args.window <= args.phases:
        parser.error("--phases must be at least 1 and --window within 1..--phases")
    for run in args.runs:
        path = os.path.join(run, "timeseries.csv")
        if not os.path.isfile(path):
            sys.exit("jerk_by_replan: %s has no timeseries.csv" % run)
        series = evaldata.read_timeseries(path)
        if "plan_count" not in series or np.all(np.isnan(series["plan_count"])):
            sys.exit("jerk_by_replan: %s has no plans (not a cinetrack run?)" % run)
        s = summarize(series["jerk"], phases_since_switch(series["plan_count"]), args.phases,
                      args.window)
        print("%s: %d frames, jerk p95 %.1f, median %.1f m/s^3" % (run, s["frames"], s["p95"],
                                                                 s["median"]))
        print("  mean jerk by phase: " + " ".join("%d:%.0f" % (k, v)
                                                  for k, v in enumerate(s["mean_by_phase"])))
        print("  frames >= p95 by phase: " + " ".join("%d:%d" % (k, v)
                                                      for k, v in enumerate(s["high_by_phase"])))
        print("  share of frames >= p95 within %d frames of a switch: %.2f" %
              (args.window, s["high_share_in_window"]))


if __name__ == "__main__":
    main()
