#!/usr/bin/env python3
"""The in-Godot figures of the engine runs: one row per level and camera from run.gd's
CSVs, with the evaluation runner's definitions (samples/evaluation/RunMetrics.cpp):

  visibility       mean share of the probe's 64 rays that reach the target sphere
  fully occluded   share of frames with no ray through
  episodes         occlusion episodes: runs of frames with visibility below 1
  inside           frames with the camera inside a solid of the scene
  in range         share of frames with the camera 2 to 8 m from the sphere's centre
                   (cinetrack's default distance_range)
  jerk p95         95th percentile of |d3x/dt3| of the camera position, backward finite
                   differences at the 60 Hz physics step, m/s^3
  update           CinetrackCamera's ct_tracker_update, mean and p95 wall ms

  summarize.py --results DIR [--markdown FILE]   DIR holds <level>.<camera>.csv
"""
import argparse
import csv
import math
import os
import sys

LEVELS = ["corridor", "pillars", "bridge"]
CAMERAS = [("cinetrack", "CinetrackCamera"), ("spring_arm", "SpringArm"), ("clipped", "ClippedCamera")]


def quantile(values, p):
    v = sorted(values)
    if not v:
        return 0.0
    k = (len(v) - 1) * p
    lo = math.floor(k)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def metrics(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    dt = float(rows[1]["time"]) - float(rows[0]["time"])
    pos = [(float(r["cam_x"]), float(r["cam_y"]), float(r["cam_z"])) for r in rows]
    vis = [float(r["visibility"]) for r in rows]
    episodes, run = 0, 0
    for v in vis:
        if v < 1.0:
            run += 1
        elif run:
            episodes, run = episodes + 1, 0
    episodes += 1 if run else 0
    jerks = []
    for i in range(3, len(pos)):
        j = [(pos[i][k] - 3 * pos[i - 1][k] + 3 * pos[i - 2][k] - pos[i - 3][k]) / dt ** 3 for k in range(3)]
        jerks.append(math.sqrt(sum(x * x for x in j)))
    upd = [float(r["update_ms"]) for r in rows if float(r["update_ms"]) >= 0]
    return {
        "frames": len(rows), "seconds": len(rows) * dt,
        "visibility": sum(vis) / len(vis),
        "fully_occluded": sum(1 for v in vis if v <= 0.0) / len(vis),
        "episodes": episodes,
        "inside": sum(int(r["inside"]) for r in rows),
        "in_range": sum(1 for r in rows if 2.0 <= float(r["distance"]) <= 8.0) / len(rows),
        "jerk_p95": quantile(jerks, 0.95),
        "update_mean_ms": sum(upd) / len(upd) if upd else None,
        "update_p95_ms": quantile(upd, 0.95) if upd else None,
    }


def table(results):
    lines = ["| level | camera | visibility | fully occluded | episodes | frames inside | in range | jerk p95 (m/s^3) | update (ms, mean / p95) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for level in LEVELS:
        for key, name in CAMERAS:
            path = os.path.join(results, "%s.%s.csv" % (level, key))
            if not os.path.exists(path):
                lines.append("| %s | %s | (no run) |||||||" % (level, name))
                continue
            m = metrics(path)
            upd = "-" if m["update_mean_ms"] is None else "%.2f / %.2f" % (m["update_mean_ms"], m["update_p95_ms"])
            lines.append("| %s | %s | %.3f | %.3f | %d | %d | %.3f | %.0f | %s |" % (
                level, name, m["visibility"], m["fully_occluded"], m["episodes"], m["inside"],
                m["in_range"], m["jerk_p95"], upd))
    return "\n".join(lines)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    results = ap.parse_args().results
    print(table(results))
