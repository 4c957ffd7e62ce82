#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes the hard scenes' sections of docs/RESULTS.md from their runs, and their maps.

    make_hard_results.py RESULTS FIGURES OUT.md [--check]

RESULTS holds the runs of scripts/evaluate.sh's hard-scene step: `baselines/` (the four
baselines over the seeds) and, once run, `cinetrack/` (cinetrack at its defaults). With both,
each scene also gets the criteria table of the hard-scenes issue: cinetrack against the best
of the others, each criterion met or missed. The text between the markers
`<!-- hard-scenes:begin -->` and `<!-- hard-scenes:end -->` in OUT.md is replaced (put before
its Discussion, or at its end, when the file has none), so the step runs alone without
touching the rest; make_results.py keeps the block when it rewrites the file. FIGURES gets
map_<scene>.png for each scene, drawn with make_plots.py's map.

A baseline fails a scene (the issue's test of a hard scene) when, as means over its runs, its
visibility is 0.9 or less, or 1 % or more of its frames are fully occluded, or it is inside
geometry in 30 or more frames per run. Each hard scene must make two baselines fail; --check
exits 1 when one does not.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata as ed  # noqa: E402

HARD_SCENES = ["forest", "interiors", "crowd", "chase", "vertical"]
BASELINES = ["deoccluder", "spring_arm", "local_sampler", "follow"]
BEGIN = "<!-- hard-scenes:begin -->"
END = "<!-- hard-scenes:end -->"
DESCRIPTIONS = {
    "forest": "thin trunks (0.1 to 0.4 m) and undergrowth at the camera's height",
    "interiors": "six rooms under a 2.4 m ceiling, 0.9 m doors, the wall 0.4 m to the "
                 "target's right, a 1.2 m stairwell",
    "crowd": "a pillared square crossed by 40 people and 6 crates (path movers); marked as "
             "passing through geometry",
    "chase": "12 m/s with sharp turns through 8 m streets, arcades, low walls, parked buses "
             "(glTF)",
    "vertical": "ramps, a bridge, a low tunnel under it and a walkway",
}


def failures(m):
    """The criteria a run mean fails, as short words."""
    out = []
    if m["visibility_mean"] <= 0.9:
        out.append("visibility <= 0.9")
    if m["fully_occluded_share"] >= 0.01:
        out.append("fully occluded >= 1 %")
    if m["inside_geometry_frames"] >= 30:
        out.append("inside >= 30 frames")
    return out


def means(runs):
    keys = ["visibility_mean", "fully_occluded_share", "occlusion_episodes", "inside_geometry_frames",
            "in_range_share", "jerk_p95", "partial_occlusion_total_s", "partial_occlusion_mean_s"]
    out = {k: float(np.mean([r.metrics.get(k) or 0.0 for r in runs])) for k in keys}
    out["duration_s"] = float(np.mean([r.summary.get("duration_s") or 0.0 for r in runs]))
    out["inside_frames_max"] = float(max(r.metrics.get("inside_geometry_frames") or 0 for r in runs))
    return out


# The hard-scenes issue's criteria for cinetrack on each scene, against the baselines
# (follow, the floor with no knowledge of the geometry, is not one of the systems to beat):
# (what, cinetrack's figure, the figure it is held to, met).
RIVALS = ["deoccluder", "spring_arm", "local_sampler"]


def criteria(scene, ours, theirs):
    best_name = max(theirs, key=lambda s: theirs[s]["visibility_mean"])
    best_visibility = theirs[best_name]["visibility_mean"]
    jerk_bound = min(theirs[s]["jerk_p95"] for s in ("deoccluder", "local_sampler") if s in theirs)
    rows = [
        ("visibility at least the best other's (%s)" % best_name,
         "%.4f" % ours["visibility_mean"], "%.4f" % best_visibility,
         ours["visibility_mean"] >= best_visibility),
        ("no frame inside geometry (per run, mean / worst run)",
         "%.1f / %.0f" % (ours["inside_geometry_frames"], ours["inside_frames_max"]), "0",
         ours["inside_frames_max"] == 0),
        ("p95 jerk below the deoccluder's and the local sampler's, m/s^3",
         "%.0f" % ours["jerk_p95"], "%.0f" % jerk_bound, ours["jerk_p95"] < jerk_bound),
    ]
    if "spring_arm" in theirs:
        rows.append(("mean partial-occlusion episode no longer than the spring arm's, s",
                     "%.2f" % ours["partial_occlusion_mean_s"],
                     "%.2f" % theirs["spring_arm"]["partial_occlusion_mean_s"],
                     ours["partial_occlusion_mean_s"] <= theirs["spring_arm"]["partial_occlusion_mean_s"]))
    if scene == "chase":
        rows.append(("in range at 12 m/s: at least 0.95 of frames", "%.3f" % ours["in_range_share"],
                     "0.95", ours["in_range_share"] >= 0.95))
    return rows


class Report:
    def __init__(self, results, figures):
        self.results = results
        self.figures = figures
        # Labels "baselines/static", "baselines/dynamic", "cinetrack/static", ... are read
        # as their first part; the rendered runs ("frames") are for the strips only.
        self.runs = [r for r in ed.find_runs(results) if r.label.split("/")[0] in
                     ("baselines", "cinetrack")]
        for run in self.runs:
            run.label = run.label.split("/")[0]
        self.lines = []
        self.ok = True

    def w(self, text=""):
        self.lines.append(text)

    def select(self, label, scene, system):
        return ed.select(self.runs, label=label, scene=scene, system=system)

    def table(self, label, systems, judge, scenes=HARD_SCENES):
        for scene in scenes:
            rows = [(s, self.select(label, scene, s)) for s in systems]
            rows = [(s, r) for s, r in rows if r]
            if not rows:
                continue
            seeds = sorted({r.seed for _, rs in rows for r in rs})
            self.w("### %s" % scene)
            self.w()
            static = scene != "crowd"
            self.w("%s. Seed%s %s%s." % (
                DESCRIPTIONS[scene][0].upper() + DESCRIPTIONS[scene][1:],
                "s" if len(seeds) > 1 else "", ",".join(str(s) for s in seeds),
                " (a static scene: the seed is cinetrack's track draw only, the baselines do "
                "not depend on it)" if static else " (each seed another start of every mover)"))
            self.w()
            self.w("| system | runs | vis. mean | fully occl. | episodes | occl. total s | inside "
                   "frames | in range | jerk p95 | fails |")
            self.w("|---|---|---|---|---|---|---|---|---|---|")
            failed = 0
            for system, runs in rows:
                m = means(runs)
                f = failures(m)
                failed += bool(f) and system in BASELINES
                self.w("| %s | %d | %.3f | %.3f | %.1f | %.2f | %.1f | %.3f | %.0f | %s |" % (
                    system, len(runs), m["visibility_mean"], m["fully_occluded_share"],
                    m["occlusion_episodes"], m["partial_occlusion_total_s"],
                    m["inside_geometry_frames"], m["in_range_share"], m["jerk_p95"],
                    ", ".join(f) if f else "-"))
            self.w()
            if judge:
                held = failed >= 2
                self.ok = self.ok and held
                self.w("Baselines failing: %d of %d (%s)." % (
                    failed, len(rows), "the scene is hard enough" if held else
                    "NOT hard enough: fewer than two baselines fail"))
                self.w()
            if judge:
                for name, alt in (("map_%s.png", "%s from above"),
                                  ("frames_hard_%s.png", "what the spring arm saw in %s")):
                    if os.path.isfile(os.path.join(self.figures, name % scene)):
                        self.w("![%s](results/%s)" % (alt % scene, name % scene))
                        self.w()

    def criteria_table(self, scene):
        """cinetrack on a scene against each criterion, and its unseen time, reported."""
        ours = self.select("cinetrack", scene, "cinetrack")
        theirs = {s: means(self.select("baselines", scene, s)) for s in RIVALS
                  if self.select("baselines", scene, s)}
        if ours and theirs:
            m = means(ours)
            self.w("| criterion | cinetrack | held to | |")
            self.w("|---|---|---|---|")
            for what, value, bound, met in criteria(scene, m, theirs):
                self.w("| %s | %s | %s | %s |" % (what, value, bound, "met" if met else "**missed**"))
            duration = m["duration_s"] or 1.0
            self.w("| unseen: frames fully occluded, and time partly occluded, share of the run "
                   "(reported) | %.4f, %.4f | - | - |" % (
                       m["fully_occluded_share"], m["partial_occlusion_total_s"] / duration))
            self.w()

    def maps(self):
        """The top-down maps, with every system that ran, drawn by make_plots.py's code."""
        try:
            import make_plots
        except ImportError as error:  # matplotlib missing: tables only
            print("make_hard_results: no maps (%s)" % error, file=sys.stderr)
            return
        here = os.path.dirname(os.path.abspath(__file__))
        scenes_dir = os.path.normpath(os.path.join(here, "..", "..", "scenes", "hard"))
        plotter = make_plots.Plotter(self.results, self.figures, 80, scenes_dir)
        plotter.runs = self.runs  # baselines and cinetrack on one map
        plotter.main = None
        for scene in HARD_SCENES:
            if plotter.main_runs(scene=scene):
                plotter.scene_map(scene)

    def write(self):
        if not self.runs:
            print("make_hard_results: no runs under %s" % self.results, file=sys.stderr)
            return False
        os.makedirs(self.figures, exist_ok=True)
        self.maps()
        self.w(BEGIN)
        self.w("## Hard scenes: the baselines")
        self.w()
        self.w("Generated by `scripts/evaluate.sh --hard-only` (or its hard-scene step; "
               "`samples/evaluation/plots/make_hard_results.py`). The scenes are "
               "`samples/scenes/hard/` (their README says what each is for); the same runner "
               "and probes as above, each scene's own duration, the four baselines with their "
               "defaults (never tuned on these scenes) and `follow`, a camera held at the "
               "preferred offset with no knowledge of the geometry. A baseline fails a scene when "
               "its mean visibility is 0.9 or less, or 1 % or more of its frames are fully "
               "occluded, or it is inside geometry in 30 or more frames per run; every scene "
               "must make two fail. Means over the seeds; inside frames, episodes and occlusion "
               "totals per run. In the dynamic crowd the seed draws where along its route each "
               "mover starts.")
        self.w()
        self.table("baselines", BASELINES, judge=True)
        if any(r.label == "cinetrack" for r in self.runs):
            self.w("## Hard scenes: cinetrack")
            self.w()
            self.w("cinetrack with every default of docs/CONFIG.md, by the same runner and "
                   "probes. Then each scene's criteria from the hard-scenes issue, cinetrack "
                   "against the three baselines above (means over the same seeds' runs; `follow` "
                   "is the floor, not a camera to beat); a miss is marked, never left out. "
                   "The Discussion keeps the figures cinetrack had on these scenes before any "
                   "work on them.")
            self.w()
            for scene in HARD_SCENES:
                self.table("cinetrack", ["cinetrack"], judge=False, scenes=[scene])
                self.criteria_table(scene)
        self.w(END)
        return True


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results")
    parser.add_argument("figures")
    parser.add_argument("out")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 unless every scene makes two baselines fail")
    args = parser.parse_args(argv)
    report = Report(args.results, args.figures)
    if not report.write():
        return 1
    ed.replace_block(args.out, "\n".join(report.lines), BEGIN, END)
    print(args.out)
    return 0 if report.ok or not args.check else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
