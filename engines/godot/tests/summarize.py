#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The in-Godot figures of the engine runs: one row per level and camera from run.gd's
CSVs, with the evaluation runner's definitions (samples/evaluation/RunMetrics.cpp):

  visibility       mean share of the probe's 64 rays that reach the target sphere
  fully occluded   share of frames with no ray through
  episodes         occlusion episodes: runs of frames with visibility below 1
  inside           frames with the camera inside a solid of the scene
  in range         share of frames with the camera 2 to 8 m from the sphere's centre
                   (cinetrack's default costs.distance_range_m)
  jerk p95         95th percentile of |d3x/dt3| of the camera position, backward finite
                   differences at the 60 Hz physics step, m/s^3
  update           CinetrackCamera's ct_tracker_update, mean and p95 wall ms

  summarize.py --results DIR                 prints the table; DIR holds <level>.<camera>.csv
  summarize.py --results DIR --markdown FILE [--crosscheck FILE] [--commit C] [--seconds S]
               [--strips DIR]
      writes the "In Godot" section into FILE (docs/RESULTS.md): replaces the section
      between its markers, or appends it at the end
"""
import argparse
import csv
import datetime
import math
import os
import sys

LEVELS = ["corridor", "pillars", "bridge"]
CAMERAS = [("cinetrack", "CinetrackCamera"), ("cinetrack_close", "CinetrackCamera, close viewpoints"),
           ("spring_arm", "SpringArm"), ("clipped", "ClippedCamera")]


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
                continue
            m = metrics(path)
            upd = "-" if m["update_mean_ms"] is None else "%.2f / %.2f" % (m["update_mean_ms"], m["update_p95_ms"])
            lines.append("| %s | %s | %.3f | %.3f | %d | %d | %.3f | %.0f | %s |" % (
                level, name, m["visibility"], m["fully_occluded"], m["episodes"], m["inside"],
                m["in_range"], m["jerk_p95"], upd))
    return "\n".join(lines)


BEGIN = "<!-- in-godot:begin (engines/godot/tests/summarize.py writes this section) -->"
END = "<!-- in-godot:end -->"


def verdicts(results):
    out = []
    for level in LEVELS:
        m = {}
        for key, _ in CAMERAS:
            path = os.path.join(results, "%s.%s.csv" % (level, key))
            if os.path.exists(path):
                m[key] = metrics(path)
        if not all(k in m for k in ("cinetrack", "spring_arm", "clipped")):
            continue
        for key, name in CAMERAS[:2]:
            if key not in m:
                continue
            c = m[key]
            vis = all(c["visibility"] >= m[k]["visibility"] for k in ("spring_arm", "clipped"))
            jerk = all(c["jerk_p95"] < m[k]["jerk_p95"] for k in ("spring_arm", "clipped"))
            out.append("- %s, %s: visibility at or above both engine cameras: %s (%.3f vs %.3f and %.3f); "
                       "p95 jerk below both: %s (%.0f vs %.0f and %.0f); frames inside geometry: %d" % (
                           level, name, "yes" if vis else "no", c["visibility"], m["spring_arm"]["visibility"],
                           m["clipped"]["visibility"], "yes" if jerk else "no", c["jerk_p95"],
                           m["spring_arm"]["jerk_p95"], m["clipped"]["jerk_p95"], c["inside"]))
    return out


def section(results, crosscheck, commit, seconds, strips=None):
    lines = [BEGIN, "## In Godot", "",
             "Godot 3.2.3 (Debian 12's godot3-server), headless at a fixed 60 physics frames per "
             "second of simulated time, %s s per run, commit %s, run on %s. Each of the three levels of "
             "engines/godot/tests/levels is played with each camera on the same scripted target "
             "path: CinetrackCamera with its defaults and `\"threads\": {\"async\": false}` (plans run inside "
             "the update that falls due, so runs are reproducible; the update figures below are "
             "therefore the synchronous cost, a plan's frames included), the same with two "
             "viewpoints closer than the default 4 m added (engines/godot/tests/close_viewpoints.json, "
             "chosen after the defaults' runs, for the corridor whose end walls stand 2 m behind "
             "the target), SpringArm and "
             "ClippedCamera as third-person rigs at their engine defaults "
             "(engines/godot/README.md). The probe is Godot's own physics "
             "(engines/godot/tests/probe.gd); the definitions are the runner's "
             "(engines/godot/tests/summarize.py). Command: `scripts/evaluate.sh --godot`. Everything "
             "but the update times is reproducible run to run; those are wall times on a machine "
             "shared with other work, and two runs of this step on the same 2 cores gave means a "
             "factor of 2 apart: read them as an order of magnitude." % (
                 seconds, commit, datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d")),
             "", table(results), ""]
    lines += verdicts(results)
    if crosscheck and os.path.exists(crosscheck):
        with open(crosscheck) as f:
            text = f.read().strip()
        lines += ["", "The probe cross-check (the corridor's CinetrackCamera run replayed through the "
                  "evaluation runner's probe on the triangles the glue read, "
                  "engines/godot/tests/probe_crosscheck.cpp):", "", "```", text, "```", "",
                  "Rays disagree only where they graze an edge (the distances above): Godot 3's "
                  "Bullet shapes carry a collision margin (Shape.margin, 0.04 m by default) that "
                  "rounds a box's edges, while the glue gives cinetrack the sharp boxes, and the "
                  "two casters round differently at a ray that touches an edge."]
    if strips:
        shots = []
        for level in LEVELS:
            for key, name in CAMERAS:
                png = "strip_godot_%s_%s.png" % (level, key)
                if os.path.exists(os.path.join(strips, png)):
                    shots.append("![%s, %s](results/%s)" % (level, name, png))
        if shots:
            lines += ["", "What each camera saw: frames rendered by godot3 under Xvfb on Mesa's software "
                      "GL, 20 s of each run from its start, every 30th frame (the MP4s are under "
                      "results/evaluation/godot/).", ""] + shots
    lines.append(END)
    return "\n".join(lines) + "\n"


def write_markdown(path, text):
    old = open(path).read() if os.path.exists(path) else ""
    if BEGIN in old and END in old:
        head, rest = old.split(BEGIN, 1)
        tail = rest.split(END, 1)[1].lstrip("\n")
        new = head + text + ("\n" + tail if tail else "")
    else:
        new = old.rstrip("\n") + ("\n\n" if old else "") + text
    with open(path, "w") as f:
        f.write(new)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--markdown")
    ap.add_argument("--crosscheck")
    ap.add_argument("--commit", default="(unknown)")
    ap.add_argument("--seconds", default="?")
    ap.add_argument("--strips", help="folder of the rendered strips (docs/results)")
    a = ap.parse_args()
    if a.markdown:
        write_markdown(a.markdown, section(a.results, a.crosscheck, a.commit, a.seconds, a.strips))
    print(table(a.results))
    for v in verdicts(a.results):
        print(v)
