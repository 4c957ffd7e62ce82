#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The evaluation's plots and RESULTS.md generator on a small synthetic results tree:
every script runs, writes what it should (the hard scenes' and the real-time blocks kept
in place), and make_results.py judges the evaluation's
criteria from the numbers it is given (a case built to pass some and fail others).

Exit 77 (ctest's skip) when Debian's numpy or matplotlib is missing.
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
except ImportError as missing:
    print("SKIP: needs python3-numpy and python3-matplotlib (%s)" % missing)
    sys.exit(77)

PLOTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "samples",
                     "evaluation", "plots")
COLUMNS = ("frame,time,target_x,target_y,target_z,cam_x,cam_y,cam_z,look_x,look_y,look_z,"
           "visibility,inside_geometry,distance,in_range,speed,accel,jerk,update_us,plan_count,"
           "scale_px,scale_nx,scale_py,scale_ny,fail_px,fail_nx,fail_py,fail_ny,best_cost,"
           "mean5_cost,plan_ms,target_points_inside").split(",")
FRAMES = 180


def write_run(root, scene, system, seed, visibility, jerk_p95, episode_s, inside=0, config=None):
    """A run whose summary carries the given metrics and whose CSV is consistent enough to
    plot: the target walks along -z, the camera follows 4 m behind."""
    path = os.path.join(root, scene, system, "seed%d" % seed)
    os.makedirs(path)
    t = (np.arange(FRAMES) + 1) / 60.0
    rows = []
    for i in range(FRAMES):
        row = {c: "" for c in COLUMNS}
        row.update(frame=i, time=t[i], target_x=0, target_y=1.2, target_z=-1.4 * t[i], cam_x=0.5,
                   cam_y=2.5, cam_z=4 - 1.4 * t[i], look_x=0, look_y=1.2, look_z=-1.4 * t[i],
                   visibility=visibility if 60 <= i < 90 else 1.0, inside_geometry=0, distance=4.2,
                   in_range=1, update_us=100)
        if i >= 1:
            row["speed"] = 1.4
        if i >= 2:
            row["accel"] = 0.1
        if i >= 3:
            row["jerk"] = jerk_p95 if i % 15 == 0 else 1.0
        if system == "cinetrack":
            row.update(plan_count=i // 15, scale_px=1, scale_nx=0.8, scale_py=1, scale_ny=0.5,
                       fail_px=0.1, fail_nx=0.3, fail_py=0, fail_ny=0.2, best_cost=0.2,
                       mean5_cost=0.25, plan_ms=50)
        rows.append(",".join(str(row[c]) for c in COLUMNS))
    with open(os.path.join(path, "timeseries.csv"), "w") as f:
        f.write(",".join(COLUMNS) + "\n" + "\n".join(rows) + "\n")
    metrics = {
        "visibility_mean": 1.0 - (1.0 - visibility) * 30 / FRAMES, "fully_visible_share": 150 / FRAMES,
        "fully_occluded_share": 0.0, "partial_occlusion_mean_s": episode_s,
        "partial_occlusion_p95_s": episode_s, "partial_occlusion_max_s": episode_s,
        "partial_occlusion_total_s": episode_s, "occlusion_episodes": 1,
        "inside_geometry_frames": inside, "in_range_share": 1.0, "speed_median": 1.4,
        "speed_p95": 1.4, "speed_max": 1.4, "accel_median": 0.1, "accel_p95": 0.1, "accel_max": 0.1,
        "jerk_median": 1.0, "jerk_p95": jerk_p95, "jerk_max": jerk_p95, "update_us_p50": 100,
        "update_us_p99": 100, "update_us_max": 100,
        "plan_ms_mean": 50.0 if system == "cinetrack" else None,
        "plan_ms_max": 50.0 if system == "cinetrack" else None,
    }
    summary = {"scene": scene, "system": system, "seed": seed, "frames": FRAMES, "duration_s": 3.0,
               "config": config or {}, "metrics": metrics}
    with open(os.path.join(path, "summary.json"), "w") as f:
        json.dump(summary, f)
    return summary


def run(*args):
    result = subprocess.run([sys.executable] + list(args), capture_output=True, text=True)
    if result.returncode != 0:
        sys.stdout.write(result.stdout + result.stderr)
        raise SystemExit("FAIL: %s exited %d" % (" ".join(args[:1]), result.returncode))
    return result.stdout


def check(condition, message):
    if not condition:
        raise SystemExit("FAIL: " + message)


def main():
    work = tempfile.mkdtemp(prefix="cinetrack_plots_test_")
    try:
        results = os.path.join(work, "results")
        matrix = os.path.join(results, "matrix")
        summaries = []
        # toy_maze: cinetrack best visibility, smoothest. columns_gate: cinetrack 0.05 below
        # the deoccluder's visibility, jerkier than the local sampler, longer episodes and
        # inside geometry: every one of its checks fails.
        for seed in (1, 2):
            summaries.append(write_run(matrix, "toy_maze", "cinetrack", seed, 0.9, 50, 0.2))
            summaries.append(write_run(matrix, "toy_maze", "deoccluder", seed, 0.8, 80, 0.5))
            summaries.append(write_run(matrix, "toy_maze", "local_sampler", seed, 0.7, 90, 0.5))
            summaries.append(write_run(matrix, "columns_gate", "cinetrack", seed, 0.5, 200, 0.9, inside=3))
            summaries.append(write_run(matrix, "columns_gate", "deoccluder", seed, 0.9, 100, 0.3))
            summaries.append(write_run(matrix, "columns_gate", "local_sampler", seed, 0.6, 150, 0.4))
            write_run(os.path.join(results, "sweeps", "adaptive_off"), "toy_maze", "cinetrack", seed,
                      0.85, 60, 0.3, config={"adaptive_scale": {"enabled": False}})
            write_run(os.path.join(results, "sweeps", "tracks100"), "toy_maze", "cinetrack", seed,
                      0.6, 300, 0.8, config={"tracks": {"count": 100}})
            # Other draws of the tracks: 101 loses the visibility check, 102 the jerk check and,
            # inside geometry at seed 2, the walls check.
            write_run(os.path.join(results, "track_draws", "seed101"), "toy_maze", "cinetrack", seed,
                      0.6, 60, 0.2, config={"tracks": {"seed": 101}})
            write_run(os.path.join(results, "track_draws", "seed102"), "toy_maze", "cinetrack", seed,
                      0.9, 95, 0.3, inside=2 * (seed == 2), config={"tracks": {"seed": 102}})
        write_run(os.path.join(results, "sweeps", "seeds"), "toy_maze", "cinetrack", 3, 0.9, 50, 0.2)
        # A good third seed does not rescue columns_gate: its first two are inside geometry.
        write_run(os.path.join(results, "sweeps", "seeds"), "columns_gate", "cinetrack", 3, 0.95, 50,
                  0.1)
        # More seeds of every system, joined to the matrix's seeds 1 and 2.
        for system, episode_s in (("cinetrack", 0.4), ("deoccluder", 0.7)):
            write_run(os.path.join(results, "more_seeds"), "columns_gate", system, 3, 0.9, 50, episode_s)
        with open(os.path.join(matrix, "matrix.json"), "w") as f:
            json.dump({"commit": "test-commit", "date": "2000-01-01T00:00:00Z",
                       "machine": {"cpu": "test cpu", "cores": 2}, "runs": summaries}, f)

        figures = os.path.join(work, "figures")
        written = run(os.path.join(PLOTS, "make_plots.py"), results, figures, "--dpi", "40").split()
        for name in ("visibility_toy_maze.png", "motion_columns_gate.png", "map_toy_maze.png",
                     "distributions.png", "adaptive_scale.png", "seeds.png", "tracks.png"):
            check(os.path.join(figures, name) in written, "make_plots.py did not write " + name)
            check(os.path.getsize(os.path.join(figures, name)) > 1000, name + " is empty")
        check(not os.path.exists(os.path.join(figures, "continuity.png")),
              "continuity.png drawn without sweeps/penalty or sweeps/c1")

        out = os.path.join(work, "RESULTS.md")
        run(os.path.join(PLOTS, "make_results.py"), results, figures, out)
        text = open(out).read()
        check("`test-commit`" in text and "test cpu, 2 cores" in text, "header lacks commit or machine")
        check("## Discussion" in text, "no Discussion section")
        check("![visibility, toy_maze (fig. 13)](figures/visibility_toy_maze.png)" in text,
              "figures are not embedded by relative path")
        verdicts = {}
        for line in text.splitlines():
            cells = [c.strip() for c in line.strip("|").split("|")]
            if len(cells) == 4 and cells[3] in ("yes", "**no**"):
                verdicts[(cells[0].split()[0], cells[1])] = cells[3] == "yes"
        expected = {("mean", "toy_maze"): True, ("mean", "columns_gate"): False,
                    ("p95", "toy_maze"): True, ("p95", "columns_gate"): False,
                    ("no", "toy_maze"): True, ("no", "columns_gate"): False}
        for key, verdict in expected.items():
            check(verdicts.get(key) == verdict, "criterion %s: expected %s, got %s" % (key, verdict, verdicts.get(key)))
        # The occlusion-duration criterion covers columns_gate, spheres and dynamic only.
        check(verdicts.get(("mean", "columns_gate")) is False, "visibility criterion")
        check("mean partial-occlusion duration at most every other system's | columns_gate" in text,
              "occlusion criterion missing for columns_gate")
        check("mean partial-occlusion duration at most every other system's | toy_maze" not in text,
              "occlusion criterion applied to toy_maze")
        check("Met: 3 of 7 checks." in text, "wrong count of met checks")
        check("| sweeps/tracks100 | `tracks.count=100` | 1,2 |" in text, "sweep row missing")
        check("### columns_gate, seeds 1,2,3" in text, "more-seeds table missing")
        # cinetrack episodes: 0.9, 0.9 (matrix) and 0.4 (more_seeds); visibility 0.917, 0.917, 0.983.
        check("| cinetrack | 3 | 0.939 | 0.733 | 1.0 | 0.73 | 2.0 | 150 |" in text,
              "more-seeds row of cinetrack:\n" + text[text.find("## More seeds"):][:900])
        check("| 3 | 0.400 | 0.700 |" in text, "per-seed row of seed 3")
        # The static scenes' checks again over cinetrack's seeds 1, 2 (matrix) and 3
        # (sweeps/seeds) against the baselines' matrix runs.
        static = text[text.find("## The static scenes over more"):]
        check("| toy_maze | 1,2,3 | 0.983 / deoccluder 0.967 / 0.950 | 50 / 80 / 90 | (no check) "
              "| 0/0/0 | yes |" in static, "static-seeds row of toy_maze:\n" + static[:1200])
        check("| columns_gate | 1,2,3 | 0.942 / deoccluder 0.983 / 0.933 | 150 / 100 / 150 | "
              "0.633 / deoccluder 0.300 | 3/3/0 | **no** |" in static,
              "static-seeds row of columns_gate:\n" + static[:1200])

        draws = text[text.find("## Other draws of cinetrack's tracks"):]
        check("| the matrix's seed (matrix) | 1,2 | 0.9833 | 0.200 | 0.20 | 0.0 | 50 | yes | yes "
              "| yes |" in draws, "track-draws row of the matrix:\n" + draws[:1500])
        check("| seed 101 (`track_draws/seed101`) | 1,2 | 0.9333 | 0.200 | 0.20 | 0.0 | 60 | **no** "
              "| yes | yes |" in draws, "track-draws row of seed 101:\n" + draws[:1500])
        check("| seed 102 (`track_draws/seed102`) | 1,2 | 0.9833 | 0.300 | 0.30 | 1.0 | 95 | yes "
              "| **no** | **no** |" in draws, "track-draws row of seed 102:\n" + draws[:1500])
        check("checks met on visibility 1 of 2, jerk 1 of 2, walls 1 of 2." in draws,
              "track-draws summary:\n" + draws[:1500])
        check("Met: 3 of 7 checks." in text, "the other draws changed the criteria table")

        # The hard scenes' block: interiors makes two baselines fail (spring arm on
        # visibility, follow inside geometry), forest only one; the block goes before the
        # Discussion, and make_results.py keeps it when it rewrites the file.
        hard = os.path.join(work, "hard")
        for scene, spring in (("interiors", 0.0), ("forest", 1.0)):
            base = os.path.join(hard, "baselines", "static")
            write_run(base, scene, "deoccluder", 1, 0.95, 50, 0.2)
            write_run(base, scene, "spring_arm", 1, spring, 50, 0.2)
            write_run(base, scene, "local_sampler", 1, 1.0, 50, 0.0)
            write_run(base, scene, "follow", 1, 1.0, 50, 0.0, inside=40)
        write_run(os.path.join(hard, "cinetrack", "static"), "interiors", "cinetrack", 1, 1.0, 50, 0.0,
                  inside=3)
        hard_figures = os.path.join(work, "hard_figures")
        make_hard = os.path.join(PLOTS, "make_hard_results.py")
        checked = subprocess.run([sys.executable, make_hard, hard, hard_figures, out, "--check"],
                                 capture_output=True, text=True)
        check(checked.returncode == 1, "--check passed with forest failing one baseline only")
        text = open(out).read()
        block = text[text.find("<!-- hard-scenes:begin -->"):text.find("<!-- hard-scenes:end -->")]
        check(block and text.find("<!-- hard-scenes:end -->") < text.find("## Discussion"),
              "the hard block is missing or after the Discussion")
        check("| spring_arm | 1 | 0.833 |" in block and "visibility <= 0.9" in block, "spring arm row")
        check("| follow | 1 | 1.000 | 0.000 | 1.0 | 0.00 | 40.0 |" in block and
              "inside >= 30 frames" in block, "follow row:\n" + block)
        check("Baselines failing: 2 of 4 (the scene is hard enough)." in block, "interiors verdict")
        check("Baselines failing: 1 of 4 (NOT hard enough" in block, "forest verdict")
        check("## Hard scenes: cinetrack\n" in block, "cinetrack part")
        # interiors' criteria: cinetrack's visibility ties the local sampler's (met), its
        # jerk ties the others' 50 (missed: it must be below), 3 inside frames (missed), its
        # episodes of 0 s against the spring arm's 0.2 s (met); forest has no cinetrack run.
        for row in ("| visibility at least the best other's (local_sampler) | 1.0000 | 1.0000 | met |",
                    "| no frame inside geometry (per run, mean / worst run) | 3.0 / 3 | 0 | **missed** |",
                    "| p95 jerk below the deoccluder's and the local sampler's, m/s^3 | 50 | 50 | "
                    "**missed** |",
                    "| mean partial-occlusion episode no longer than the spring arm's, s | 0.00 | 0.20 "
                    "| met |"):
            check(row in block, "criteria row missing: %s\n%s" % (row, block))
        check(block.count("| criterion | cinetrack | held to | |") == 1, "criteria for a scene cinetrack did not run")
        check(os.path.isfile(os.path.join(hard_figures, "map_interiors.png")), "no hard map")
        run(os.path.join(PLOTS, "make_results.py"), results, figures, out)
        check(block in open(out).read(), "make_results.py dropped the hard block")

        # The real-time block: the same scene in sync and async mode side by side, the
        # update p99 judged against 100 us, the async plans' figures and the load; before
        # the Discussion, and kept by make_results.py.
        realtime = os.path.join(work, "realtime")
        for mode, p99, latency, late in (("deterministic", 48000.0, None, None),
                                         ("realtime", 35.5, 90.25, 2)):
            summary = dict(summaries[0])
            summary["metrics"] = dict(summary["metrics"], update_us_p50=0.5 if latency is None else 12.0,
                                      update_us_p99=p99, update_us_max=2 * p99,
                                      plans=40, dropped_plans=1, failed_plans=0,
                                      async_waits=0, expected_latency_ms=80.0,
                                      plan_latency_ms_mean=latency, plan_latency_ms_p50=latency,
                                      plan_latency_ms_p95=latency, plan_latency_ms_max=latency,
                                      late_frames=late, late_ms_max=None if late is None else 30.0,
                                      wall_s=3.0)
            os.makedirs(os.path.join(realtime, mode))
            with open(os.path.join(realtime, mode, "matrix.json"), "w") as f:
                json.dump({"commit": "rt-commit", "date": "2000-01-02T00:00:00Z",
                           "machine": {"cpu": "test cpu", "cores": 2}, "runs": [summary]}, f)
        with open(os.path.join(realtime, "load.txt"), "w") as f:
            f.write("before: load average: 1.00\nafter: load average: 2.00\n")
        run(os.path.join(PLOTS, "make_realtime_results.py"), realtime, out, "--command", "rt-command")
        text = open(out).read()
        start, end = text.find("<!-- realtime:begin"), text.find("<!-- realtime:end -->")
        check(0 <= start < end < text.find("## Discussion"), "the real-time block is missing or misplaced")
        rt_block = text[start:end]
        check("| toy_maze | 1 | sync | 0.983 |" in rt_block and "| 0.5 | 48000.0 | 96000 | no |" in rt_block,
              "sync row:\n" + rt_block)
        check("| toy_maze | 1 | async | 0.983 |" in rt_block and "| 12.0 | 35.5 | 71 | yes |" in rt_block,
              "async row:\n" + rt_block)
        check("| toy_maze | 1 | 40 | 1 | 0 | 0 | 50.0 / 50.0 | 90.2 / 90.2 / 90.2 / 90.2 | 80.0 | 2 | 30.0 | 3.0 |"
              in rt_block, "async plans row:\n" + rt_block)
        check("load before (`uptime`) | load average: 1.00" in rt_block and "`rt-command`" in rt_block,
              "load or command missing")
        run(os.path.join(PLOTS, "make_results.py"), results, figures, out)
        check(rt_block in open(out).read(), "make_results.py dropped the real-time block")

        # The synthetic cinetrack run's jerk peaks on every switch (frame i % 15 == 0, where
        # plan_count = i // 15 changes): each frame at the p95 sits at phase 0.
        jerks = run(os.path.join(PLOTS, "jerk_by_replan.py"),
                    os.path.join(matrix, "toy_maze", "cinetrack", "seed1"), "--window", "1")
        check("jerk p95 50.0" in jerks and "frames >= p95 by phase: 0:11 1:0" in jerks and
              "within 1 frames of a switch: 1.00" in jerks, "jerk_by_replan.py output:\n" + jerks)
        # The framing strip: a frame of each run with the run's asked screen position; a run
        # framed for another field of view than the renderer's is refused.
        framing_runs = []
        for name, framing in (("centre", {}), ("thirds", {"screen_x": -0.333, "screen_y": 0.333,
                                                         "dead_zone_width": 0.3}),
                              ("zoomed", {"vertical_fov_deg": 40})):
            run_dir = os.path.join(work, "framing", name)
            os.makedirs(os.path.join(run_dir, "frames"))
            matplotlib.pyplot.imsave(os.path.join(run_dir, "frames", "frame_00030.png"),
                                     np.full((36, 64, 3), 0.5))
            with open(os.path.join(run_dir, "summary.json"), "w") as f:
                json.dump({"config": {"framing": framing}}, f)
            framing_runs.append(run_dir)
        strip = os.path.join(work, "framing.png")
        make_strip = os.path.join(PLOTS, "make_framing_strip.py")
        run(make_strip, strip, framing_runs[0], framing_runs[1], "--frame", "30", "--labels", "a,b")
        check(os.path.getsize(strip) > 1000, "framing.png is empty")
        refused = subprocess.run([sys.executable, make_strip, strip, framing_runs[2], "--frame", "30"],
                                 capture_output=True, text=True)
        check(refused.returncode == 2 and "vertical_fov_deg" in refused.stderr,
              "a frame rendered for another field of view was not refused:\n" + refused.stderr)
        missing = subprocess.run([sys.executable, make_strip, strip, framing_runs[0], "--frame", "31"],
                                 capture_output=True, text=True)
        check(missing.returncode == 2, "a missing frame was not refused")
        sys.path.insert(0, PLOTS)
        from make_framing_strip import to_pixels
        check(to_pixels(0, 0, 640, 360) == (320, 180) and to_pixels(-1, 1, 640, 360) == (0, 0)
              and to_pixels(1, -1, 640, 360) == (640, 360), "screen to pixel mapping")

        table = run(os.path.join(PLOTS, "print_table.py"), results)
        check("columns_gate  cinetrack" in table and "0.917" in table, "print_table.py output:\n" + table)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("plots smoke test: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
