#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes the real-time section of docs/RESULTS.md: cinetrack played as a game plays it.

    make_realtime_results.py RESULTS OUT.md [--command TEXT]

RESULTS holds the runs of scripts/evaluate.sh's real-time step: `deterministic/matrix.json`
(cinetrack on the four scenes in simulated time, plans inside the update) and
`realtime/matrix.json` (the same runs with `--realtime`: frames paced at the wall clock,
async plans), and `load.txt`, the machine's `uptime` before and after (lines
`before: ...`, `after: ...`). The text between `<!-- realtime:begin -->` and
`<!-- realtime:end -->` in OUT.md is replaced (put before its Discussion, or at its end),
so the step runs alone without touching the rest; make_results.py keeps the block when
it rewrites the file. --command is the command line the section says reproduces it.
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata as ed  # noqa: E402
import numpy as np  # noqa: E402

BEGIN = "<!-- realtime:begin (samples/evaluation/plots/make_realtime_results.py writes this section) -->"
END = "<!-- realtime:end -->"
MARKER = "<!-- realtime:begin"
UPDATE_P99_GOAL_US = 100.0  # the goal for the host thread's update at p99


def load(path):
    with open(path) as f:
        return json.load(f)


def cinetrack_runs(matrix):
    runs = [r for r in matrix.get("runs", []) if r.get("system") == "cinetrack"]
    return {(r["scene"], r["seed"]): r for r in runs}


def number(value, digits):
    if value is None:
        return "-"
    return "%.*f" % (digits, value)


def update_split(results, scene, seed):
    """The async run's update times split into the updates that launched a plan (a plan in
    flight after it, none before or the last one came back in it) and the others, from its
    CSV: (launch p50, launch max, others p99, others max) in us, or None without the CSV."""
    path = os.path.join(results, "realtime", scene, "cinetrack", "seed%d" % seed, "timeseries.csv")
    if not os.path.isfile(path):
        return None
    series = ed.read_timeseries(path)
    update = series["update_us"]
    in_flight = series["plan_in_flight"] == 1
    resolved = series["plan_count"] + series["dropped_plans"] + series["failed_plans"]
    came_back = np.diff(resolved, prepend=0) != 0
    was_in_flight = np.concatenate([[False], in_flight[:-1]])
    launched = in_flight & (~was_in_flight | came_back)
    launches, others = update[launched], update[~launched]
    if not launches.size or not others.size:
        return None
    return (float(np.percentile(launches, 50)), float(launches.max()),
            float(np.percentile(others, 99)), float(others.max()))


def read_load(path):
    load = {}
    try:
        with open(path) as f:
            for line in f:
                key, _, text = line.partition(":")
                if text:
                    load[key.strip()] = text.strip()
    except OSError:
        pass
    return load


def section(results, command):
    deterministic = load(os.path.join(results, "deterministic", "matrix.json"))
    realtime = load(os.path.join(results, "realtime", "matrix.json"))
    machine_load = read_load(os.path.join(results, "load.txt"))
    sync_runs, rt_runs = cinetrack_runs(deterministic), cinetrack_runs(realtime)
    keys = sorted(rt_runs, key=lambda k: (ed.scene_order(k[0]), k[0], k[1]))
    lines = [BEGIN, "## Real time: the evaluation as a game plays it", ""]
    machine = realtime.get("machine", {})
    lines.append(
        "cinetrack on the four scenes in two modes of `cinetrack_evaluate`, back to back on one "
        "build. Every column says which mode it comes from:")
    lines.append("")
    lines.append(
        "- **sync** (deterministic): frames one after another in simulated time, "
        "`threads.async` false, each plan inside the update call that falls due, so the update's p99 and max "
        "are a plan's time: the matrix's runs at the seed below, played again on this build "
        "just before the real-time ones.")
    lines.append(
        "- **async** (real time, `--realtime`): frame f starts f/60 s of wall time after the "
        "first, with the same fixed 1/60 s step and the same target and scene motion (a late "
        "frame is followed by the next at once, as a fixed-step game loop catches up), "
        "`threads.async` true: plans run on the context's plan thread (`worker_threads` at its "
        "default), launched ahead of their start by the tracker's expected latency, and the "
        "update only launches and adopts them. Not reproducible: plan timing depends on the "
        "machine and its load, and it moves the camera.")
    lines.append("")
    lines.append("| | |")
    lines.append("|---|---|")
    lines.append("| commit | `%s` |" % realtime.get("commit", "unknown"))
    lines.append("| date (UTC) | %s |" % realtime.get("date", "unknown"))
    lines.append("| machine | %s, %s cores |" % (machine.get("cpu", "unknown"), machine.get("cores", "?")))
    for key in ("before", "after"):
        if key in machine_load:
            lines.append("| load %s (`uptime`) | %s |" % (key, machine_load[key]))
    lines.append("| seeds | %s (the dynamic scene's motion too) |" %
                 ", ".join(str(s) for s in sorted({k[1] for k in keys})))
    if command:
        lines.append("| command | `%s` |" % command)
    lines.append("")
    lines.append(
        "Wall times (update, plan, latency) are measured on a machine that other work may "
        "share (the load above); the other figures come from the runner's own probes, as in "
        "the tables above.")
    lines.append("")
    lines.append("### The camera and the host thread, sync against async")
    lines.append("")
    lines.append("| scene | seed | mode | vis. mean | fully occl. | episodes | occl. total s | "
                 "inside frames | in range | jerk p95 | update p50 µs | update p99 µs | "
                 "update max µs | p99 < %d µs |" % UPDATE_P99_GOAL_US)
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for key in keys:
        for mode, run in (("sync", sync_runs.get(key)), ("async", rt_runs[key])):
            if run is None:
                continue
            m = run["metrics"]
            lines.append("| %s | %d | %s | %s | %s | %d | %s | %d | %s | %s | %s | %s | %s | %s |" % (
                key[0], key[1], mode, number(m["visibility_mean"], 3),
                number(m["fully_occluded_share"], 3), m["occlusion_episodes"],
                number(m["partial_occlusion_total_s"], 2), m["inside_geometry_frames"],
                number(m["in_range_share"], 3), number(m["jerk_p95"], 0),
                number(m["update_us_p50"], 1), number(m["update_us_p99"], 1),
                number(m["update_us_max"], 0),
                "yes" if m["update_us_p99"] < UPDATE_P99_GOAL_US else "no"))
    lines.append("")
    lines.append("### The async plans (real-time runs)")
    lines.append("")
    lines.append(
        "Plan time is the plan's own work (`last_plan_ms` of each played plan, prediction "
        "included); launch to use is the wall time from the update after which the tracker "
        "reported the plan in flight to the update that adopted it, to the frame (a plan "
        "that finished just after an update waits for the next). Dropped plans finished "
        "after their start time had passed; async waits are updates that blocked on a plan "
        "(only when the tracker's clock runs more than twice as fast as the wall clock); "
        "late frames started more than a frame period after their time. The update times "
        "are split into the updates that launched a plan (they fill the plan's job: the "
        "prediction's inputs, and on a scene with moving instances their motion slices) and "
        "the others (they play the track, and adopt finished plans).")
    lines.append("")
    lines.append("| scene | seed | plans | dropped | failed | async waits | plan ms mean / max | "
                 "launch to use ms mean / p50 / p95 / max | expected latency ms (end) | "
                 "late frames | latest frame ms | wall s | launching update µs p50 / max | "
                 "other updates µs p99 / max |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for key in keys:
        run = rt_runs[key]
        m = run["metrics"]
        split = update_split(results, key[0], key[1])
        split_cells = ("%.1f / %.0f" % split[:2], "%.1f / %.0f" % split[2:]) if split else ("-", "-")
        lines.append("| %s | %d | %d | %d | %d | %d | %s / %s | %s / %s / %s / %s | %s | %d | %s | %s | %s | %s |" % (
            key[0], key[1], m["plans"], m["dropped_plans"], m["failed_plans"], m["async_waits"],
            number(m["plan_ms_mean"], 1), number(m["plan_ms_max"], 1),
            number(m["plan_latency_ms_mean"], 1), number(m["plan_latency_ms_p50"], 1),
            number(m["plan_latency_ms_p95"], 1), number(m["plan_latency_ms_max"], 1),
            number(m["expected_latency_ms"], 1), m["late_frames"], number(m["late_ms_max"], 1),
            number(m["wall_s"], 1), split_cells[0], split_cells[1]))
    lines.append("")
    lines.append(END)
    return "\n".join(lines)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results")
    parser.add_argument("out")
    parser.add_argument("--command", default="scripts/evaluate.sh --realtime")
    args = parser.parse_args(argv)
    ed.replace_block(args.out, section(args.results, args.command), MARKER, END)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
