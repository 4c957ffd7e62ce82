#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Tables and plots from the benchmarks' JSON (scripts/benchmark.sh writes both).

    report.py DIR    reads DIR/*.json and DIR/machine.txt, prints Markdown tables,
                     writes DIR/plan_vs_tracks.png and DIR/plan_vs_triangles.png
"""
import json
import os
import sys


def load(directory, stem):
    path = os.path.join(directory, stem + ".json")
    if not os.path.exists(path):
        return []
    with open(path) as f:
        return json.load(f).get("benchmarks", [])


def rows(benchmarks, prefix):
    return [b for b in benchmarks if b["name"].startswith(prefix) and b.get("run_type") != "aggregate"]


def fmt(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, str):
        return value
    if abs(value) >= 100:
        return f"{value:,.0f}"
    return f"{value:.{digits}g}"


def table(headers, lines):
    out = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    out += ["| " + " | ".join(fmt(c) for c in line) + " |" for line in lines]
    return "\n".join(out)


def evaluation(b):
    return "pruned" if b.get("pruned") else "exhaustive"


def main():
    directory = sys.argv[1] if len(sys.argv) > 1 else "docs/benchmarks"
    machine = os.path.join(directory, "machine.txt")
    if os.path.exists(machine):
        print("```")
        print(open(machine).read().strip())
        print("```\n")

    plan = load(directory, "plan")
    full = rows(plan, "FullPlanVsFloor")
    if full:
        print("### One full plan against its floor (generated maze, 2400 x 100 x 20)\n")
        print(table(["evaluation", "plan threads", "plan ms", "floor ms", "plan / floor", "Mrays/s (rays / plan time)",
                     "rays cast", "fewer rays", "same track"],
                    [[evaluation(b), b["threads"], b["plan_ms"], b["floor_ms"], b["plan_over_floor"],
                      b["plan_Mrays_per_s"], b["rays_cast"], b["ray_reduction"], "yes" if b["same_choice"] else "NO"]
                     for b in full]))
        print()

    toy = [b for b in load(directory, "toy_maze") if b["name"].startswith("ToyMaze")]
    if toy:
        print("### Toy maze (samples/scenes/toy_maze.json), recorded plans, 2400 x 100 x 20\n")
        print(table(["evaluation", "plan threads", "triangles", "recorded plans", "same track", "fewer rays",
                     "next scales within 5 %", "evaluation ms", "floor ms", "evaluation / floor"],
                    [[evaluation(b), b["threads"], b["triangles"], b["recorded_plans"], b["identical_choices"],
                      b["ray_reduction"], b.get("scales_within_5pct", "-"), b["evaluation_ms"], b["floor_ms"],
                      b["evaluation_over_floor"]] for b in toy]))
        print()

    sweeps = {
        "PlanSweepTracks": ("tracks", "Sweep over tracks (100 steps, 2 threads)"),
        "PlanSweepSteps": ("steps", "Sweep over steps (2400 tracks, 2 threads)"),
        "PlanSweepTriangles": ("triangles", "Sweep over scene triangles (2400 x 100 x 20, 2 threads)"),
    }
    for prefix, (key, title) in sweeps.items():
        found = rows(plan, prefix)
        if not found:
            continue
        print(f"### {title}\n")
        print(table([key, "evaluation", "plan ms", "floor ms", "plan / floor", "fewer rays"],
                    [[b[key], evaluation(b), b["plan_ms"], b["floor_ms"], b["plan_over_floor"], b["ray_reduction"]]
                     for b in found]))
        print()

    update = rows(plan, "UpdateWhilePlanning")
    if update:
        print("### Host-thread update while plans run (10,000 frames, about 1 ms apart)\n")
        print(table(["plan worker nice", "evaluation", "plans", "dropped", "p50 us", "p99 us", "p99 us in flight",
                     "max us"],
                    [[b["nice"], evaluation(b), b["plans"], b["dropped"], b["p50_us"], b["p99_us"],
                      b["p99_us_while_planning"], b["max_us"]] for b in update]))
        print("\nThe same frames by what the update did, and the host thread's allocations after 1,000 frames:\n")
        print(table(["plan worker nice", "evaluation", "first launch us", "launching p99 / max us",
                     "accepting p99 / max us", "other p99 / max us", "allocs / update", "frames allocating",
                     "max allocs in a frame"],
                    [[b["nice"], evaluation(b), b.get("us_first_launch"),
                      f'{fmt(b.get("p99_us_launching"))} / {fmt(b["max_us_launching"])}',
                      f'{fmt(b.get("p99_us_accepting"))} / {fmt(b["max_us_accepting"])}',
                      f'{fmt(b["p99_us_other"])} / {fmt(b["max_us_other"])}',
                      b["allocs_per_update"], b["allocating_frames"], b["max_allocs_in_a_frame"]] for b in update]))
        print()

    memory = [b for b in load(directory, "peak_memory") if b["name"].startswith("PeakMemory")]
    if memory:
        print("### Peak memory, default configuration (maze scene, async off)\n")
        print(table(["evaluation", "plans", "peak RSS MiB", "process start MiB", "scene MiB", "tracker + plans MiB"],
                    [[evaluation(b), b["plans"], b["peak_MiB"], b["process_start_MiB"], b["scene_MiB"],
                      b["tracker_and_plans_MiB"]] for b in memory]))
        print()

    rays = load(directory, "ray_classification")
    moves = rows(rays, "MoveDynamicAndCommit")
    if moves:
        print("### Moving dynamic instances and committing (per frame)\n")
        print(table(["instances", "us per frame"], [[b["instances"], b["real_time"]] for b in moves]))
        print()
    classify = rows(rays, "Plan4.8M")
    if classify:
        print("### Ray classification, 4.8 M rays in one call\n")
        print(table(["benchmark", "threads", "triangles", "ms", "Mrays/s"],
                    [[b["name"].replace("/real_time", ""), b["threads"], b["triangles"], b["real_time"],
                      b["Mrays/s"]] for b in classify]))
        print()

    plot(directory, plan)


def plot(directory, plan):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("(no matplotlib: plots skipped; install python3-matplotlib)")
        return
    for prefix, key, stem, label, logx in [
        ("PlanSweepTracks", "tracks", "plan_vs_tracks", "tracks (100 steps x 20 samples)", False),
        ("PlanSweepTriangles", "triangles", "plan_vs_triangles", "scene triangles (2400 x 100 x 20)", True),
    ]:
        found = rows(plan, prefix)
        if not found:
            continue
        fig, ax = plt.subplots(figsize=(6, 4))
        for mode, style in (("exhaustive", "o-"), ("pruned", "s-")):
            points = sorted((b[key], b["plan_ms"]) for b in found if evaluation(b) == mode)
            if points:
                ax.plot([p[0] for p in points], [p[1] for p in points], style, label=f"plan, {mode}")
        floor = sorted({(b[key], b["floor_ms"]) for b in found if evaluation(b) == "exhaustive"})
        if floor:
            ax.plot([p[0] for p in floor], [p[1] for p in floor], "k--", label="floor (all rays, one call)")
        if logx:
            ax.set_xscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("ms, best of the iterations")
        ax.set_title("One plan on Embree, 2 threads")
        ax.grid(True, alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(os.path.join(directory, stem + ".png"), dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    main()
