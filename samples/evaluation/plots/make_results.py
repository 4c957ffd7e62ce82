#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes docs/RESULTS.md from an evaluation's results (what scripts/evaluate.sh runs).

    /usr/bin/python3 samples/evaluation/plots/make_results.py RESULTS_DIR FIGURES_DIR OUT.md

RESULTS_DIR: the evaluation's root (matrix/matrix.json and its runs, sweeps/<name>/...,
frames/...). FIGURES_DIR: the PNGs to embed (make_plots.py's and make_video.py's output),
linked relative to OUT.md. Every number comes from the runs' summary.json files (means
over seeds) or their CSVs; the criteria are the evaluation issue's. The "Discussion"
section is a placeholder for a person to write; a Discussion already in OUT.md is kept.
"""

import argparse
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata as ed  # noqa: E402

STATIC_SCENES = ["toy_maze", "columns_gate", "spheres"]
OCCLUSION_SCENES = ["columns_gate", "spheres", "dynamic"]
VISIBILITY_TOLERANCE = 0.02
MORE_SEEDS_LABEL = "more_seeds"
# cinetrack alone on the static scenes, seeds 4..10: there the seed is only its track
# sampling, and the baselines, which draw no random numbers, would repeat their runs.
SEED_SWEEP_LABEL = "sweeps/seeds"
# cinetrack on the matrix's seeds with its tracks drawn from other seeds (--set tracks.seed=K):
# the matrix's own draw is the one its settings were chosen on.
TRACK_DRAWS_PREFIX = "track_draws/"

TABLE_COLUMNS = [
    ("visibility_mean", "vis. mean", "%.3f"),
    ("fully_visible_share", "fully vis.", "%.3f"),
    ("fully_occluded_share", "fully occl.", "%.3f"),
    ("partial_occlusion_mean_s", "occl. ep. mean s", "%.2f"),
    ("partial_occlusion_p95_s", "p95 s", "%.2f"),
    ("partial_occlusion_max_s", "max s", "%.2f"),
    ("occlusion_episodes", "episodes", "%.1f"),
    ("partial_occlusion_total_s", "occl. total s", "%.2f"),
    ("inside_geometry_frames", "inside frames", "%.1f"),
    ("target_inside_geometry_frames", "target buried frames", "%.1f"),
    ("in_range_share", "in range", "%.3f"),
    ("speed_p95", "speed p95", "%.2f"),
    ("accel_p95", "accel p95", "%.1f"),
    ("jerk_median", "jerk med.", "%.1f"),
    ("jerk_p95", "jerk p95", "%.0f"),
    ("update_us_p50", "update p50 µs", "%.1f"),
    ("update_us_p99", "update p99 µs", "%.0f"),
    ("plan_ms_mean", "plan ms mean", "%.1f"),
]


def mean_metric(runs, key):
    values = [r.metrics.get(key) for r in runs]
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def visibility_met(vis):
    """vis: system -> mean visibility, cinetrack among them."""
    local = vis.get("local_sampler")
    return (vis["cinetrack"] >= max(vis.values()) - VISIBILITY_TOLERANCE
            and (local is None or vis["cinetrack"] > local))


JERK_RIVALS = ("deoccluder", "local_sampler")


def jerk_met(jerk):
    return all(jerk["cinetrack"] < jerk[s] for s in JERK_RIVALS if s in jerk)


def duration_met(dur):
    return all(dur["cinetrack"] <= d for d in dur.values())


def fmt(value, pattern):
    return "-" if value is None else pattern % value



def _flat(config, prefix=""):
    """A nested cinetrack config as {dotted path: value}, the form --set takes."""
    flat = {}
    for key, value in config.items():
        if isinstance(value, dict):
            flat.update(_flat(value, prefix + key + "."))
        else:
            flat[prefix + key] = value
    return flat

class Report:
    def __init__(self, results, figures, out):
        self.results = results
        self.figures = figures
        self.out = out
        self.runs = ed.find_runs(results)
        self.main = ed.main_label(self.runs)
        self.matrix = ed.load_matrix(results) or {}
        self.lines = []

    def w(self, line=""):
        self.lines.append(line)

    def runs_of(self, scene, system, label=None):
        return ed.select(self.runs, label=self.main if label is None else label, scene=scene, system=system)

    def scenes(self):
        return sorted({r.scene for r in ed.select(self.runs, label=self.main)}, key=ed.scene_order)

    def systems(self, scene):
        seen = {r.system for r in ed.select(self.runs, label=self.main, scene=scene)}
        return [s for s in ed.SYSTEMS if s in seen]

    def metric(self, scene, system, key):
        return mean_metric(self.runs_of(scene, system), key)

    def figure(self, name, alt):
        path = os.path.join(self.figures, name)
        if os.path.isfile(path):
            rel = os.path.relpath(path, os.path.dirname(os.path.abspath(self.out)))
            self.w("![%s](%s)" % (alt, rel.replace(os.sep, "/")))
            self.w()

    # --- sections -------------------------------------------------------------------------
    def header(self):
        machine = self.matrix.get("machine", {})
        seeds = sorted({r.seed for r in ed.select(self.runs, label=self.main)})
        durations = sorted({r.summary.get("duration_s") for r in ed.select(self.runs, label=self.main)})
        self.w("# Evaluation results")
        self.w()
        self.w("Generated by `scripts/evaluate.sh` (`samples/evaluation/plots/make_results.py`); do not "
               "edit by hand except the Discussion section. The runs: `cinetrack_evaluate` "
               "(samples/evaluation/README.md), 60 Hz simulated time, plans inside the update "
               "call (`async` off), every metric from the runner's own probes (docs/DESIGN.md#evaluation).")
        self.w()
        self.w("| | |")
        self.w("|---|---|")
        self.w("| commit | `%s` |" % self.matrix.get("commit", "unknown"))
        self.w("| date (UTC) | %s |" % self.matrix.get("date", "unknown"))
        self.w("| machine | %s, %s cores |" % (machine.get("cpu", "unknown"), machine.get("cores", "?")))
        self.w("| matrix | %d runs: %s x %s, seeds %s, durations %s s (each scene's own) |" % (
            len(ed.select(self.runs, label=self.main)), ", ".join(self.scenes()),
            ", ".join(ed.SYSTEMS), ",".join(map(str, seeds)),
            ", ".join("%g" % d for d in durations if d is not None)))
        self.w()
        self.w("Every number below is the mean over the seeds of the per-run metric. For the "
               "dynamic scene the seed also picks the scene's motion (the same for every system "
               "at one seed); elsewhere it is cinetrack's track-sampling seed, and the baselines, "
               "which use no random numbers, repeat the same run.")
        self.w()

    def criteria(self):
        self.w("## Criteria of the evaluation issue")
        self.w()
        self.w("| criterion | scene | numbers | met |")
        self.w("|---|---|---|---|")
        checks = []

        def row(criterion, scene, numbers, ok):
            checks.append(ok)
            self.w("| %s | %s | %s | %s |" % (criterion, scene, numbers, "yes" if ok else "**no**"))

        for scene in self.scenes():
            systems = self.systems(scene)
            if "cinetrack" not in systems:
                continue
            vis = {s: self.metric(scene, s, "visibility_mean") for s in systems}
            best = max(vis, key=lambda s: vis[s])
            mine = vis["cinetrack"]
            local = vis.get("local_sampler")
            ok = visibility_met(vis)
            row("mean visibility within %.2f of the best and above the local sampler's" % VISIBILITY_TOLERANCE,
                scene, "cinetrack %.3f, best %s %.3f, local sampler %s" % (
                    mine, best, vis[best], fmt(local, "%.3f")), ok)
        for scene in self.scenes():
            systems = self.systems(scene)
            if "cinetrack" not in systems:
                continue
            jerk = {s: self.metric(scene, s, "jerk_p95") for s in systems}
            others = [s for s in JERK_RIVALS if s in jerk]
            ok = jerk_met(jerk)
            row("p95 jerk below the deoccluder's and the local sampler's", scene,
                "cinetrack %.0f, %s m/s³" % (jerk["cinetrack"], ", ".join(
                    "%s %.0f" % (s, jerk[s]) for s in others)), ok)
        for scene in [s for s in OCCLUSION_SCENES if s in self.scenes()]:
            systems = self.systems(scene)
            if "cinetrack" not in systems:
                continue
            dur = {s: self.metric(scene, s, "partial_occlusion_mean_s") for s in systems}
            ok = duration_met(dur)
            row("mean partial-occlusion duration at most every other system's", scene,
                ", ".join("%s %.3f s" % (s, dur[s]) for s in systems), ok)
        for scene in [s for s in STATIC_SCENES if s in self.scenes()]:
            runs = self.runs_of(scene, "cinetrack")
            if not runs:
                continue
            frames = [int(r.metrics.get("inside_geometry_frames", 0)) for r in runs]
            others = ", ".join("%s %d" % (s, sum(int(r.metrics.get("inside_geometry_frames", 0))
                                                  for r in self.runs_of(scene, s)))
                               for s in self.systems(scene) if s != "cinetrack")
            row("no camera frame inside geometry (cinetrack, every seed)", scene,
                "cinetrack %s per seed; others, all seeds: %s" % ("/".join(map(str, frames)), others),
                all(f == 0 for f in frames))
        self.w()
        self.w("Met: %d of %d checks." % (sum(checks), len(checks)))
        self.w()
        self.w("In-range share (camera within `costs.distance_range_m` = [2, 8] m of the target "
               "sphere's centre), reported for every system, no threshold:")
        self.w()
        systems = [s for s in ed.SYSTEMS if any(s in self.systems(sc) for sc in self.scenes())]
        self.w("| scene | " + " | ".join(systems) + " |")
        self.w("|---|" + "---|" * len(systems))
        for scene in self.scenes():
            self.w("| %s | %s |" % (scene, " | ".join(
                fmt(self.metric(scene, s, "in_range_share"), "%.3f") for s in systems)))
        self.w()

    def tables(self):
        self.w("## Scene x system")
        self.w()
        self.w("Occlusion episodes are maximal runs of frames with visibility < 1; speed, "
               "acceleration and jerk are finite differences of the camera position at 60 Hz; "
               "update times are the wall time of the system's update call (cinetrack's plans "
               "included, since they run inside it). Update and plan times are wall times on "
               "the machine above, which may have been shared with other work while the runs "
               "played: compare them within one evaluation only, and see docs/BENCHMARKS.md "
               "for timings.")
        self.w()
        for scene in self.scenes():
            self.w("### %s" % scene)
            self.w()
            self.w("| system | " + " | ".join(c[1] for c in TABLE_COLUMNS) + " |")
            self.w("|---|" + "---|" * len(TABLE_COLUMNS))
            for system in self.systems(scene):
                self.w("| %s | %s |" % (system, " | ".join(
                    fmt(self.metric(scene, system, key), pattern) for key, _, pattern in TABLE_COLUMNS)))
            self.w()

    def sweeps(self):
        labels = sorted({r.label for r in self.runs if r.label.startswith("sweeps/")}, key=_natural)
        if not labels:
            return
        sweep_runs = [r for r in self.runs if r.label in labels]
        scenes = sorted({r.scene for r in sweep_runs}, key=ed.scene_order)
        self.w("## Sweeps (cinetrack)")
        self.w()
        self.w("Each row changes one setting against the defaults (docs/CONFIG.md); the "
               "defaults row of each scene is the matrix's own cinetrack runs. Mean cost of the "
               "five best tracks: the mean over frames of the CSV's `mean5_cost`; mean scales: "
               "the four half-axis scales (+x, -x, +y, -y) averaged over frames, which shows "
               "whether a setting (the pruned evaluation's histogram subsample, say) moves the "
               "adaptive scale.")
        self.w()
        self.w("| scene | runs | setting | seeds | vis. mean | occl. ep. mean s | inside frames | "
               "in range | speed p95 | jerk p95 | mean5 cost | mean scales | plan ms mean |")
        self.w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for scene in scenes:
            rows = [(self.main, "defaults")] + [(l, self.setting(l)) for l in labels]
            for label, setting in rows:
                runs = ed.select(self.runs, label=label, scene=scene, system="cinetrack")
                if not runs:
                    continue
                cost = np.nanmean(np.concatenate([r.series["mean5_cost"] for r in runs]))
                scales = "/".join(
                    "%.2f" % np.nanmean(np.concatenate([r.series["scale_" + axis] for r in runs]))
                    for axis in ("px", "nx", "py", "ny"))
                self.w("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %.3f | %s | %s |" % (
                    scene, label, setting, ",".join(str(r.seed) for r in runs),
                    fmt(mean_metric(runs, "visibility_mean"), "%.3f"),
                    fmt(mean_metric(runs, "partial_occlusion_mean_s"), "%.2f"),
                    fmt(mean_metric(runs, "inside_geometry_frames"), "%.1f"),
                    fmt(mean_metric(runs, "in_range_share"), "%.3f"),
                    fmt(mean_metric(runs, "speed_p95"), "%.2f"),
                    fmt(mean_metric(runs, "jerk_p95"), "%.0f"), cost, scales,
                    fmt(mean_metric(runs, "plan_ms_mean"), "%.1f")))
        self.w()

    def more_seeds(self):
        """The dynamic scene over ten motions, every system: its seed picks the boxes'
        motion, so three seeds say little about a difference of a few hundredths of a second."""
        extra = [r for r in self.runs if r.label == MORE_SEEDS_LABEL]
        if not extra:
            return
        scenes = sorted({r.scene for r in extra}, key=ed.scene_order)
        self.w("## More seeds, every system")
        self.w()
        self.w("The matrix's seeds together with `%s` (the same runner, more seeds). In the "
               "dynamic scene the seed picks the boxes' motion, the same for every system. "
               "Episodes: per run; occl. total: seconds per run with visibility < 1, the "
               "episodes summed." % MORE_SEEDS_LABEL)
        self.w()
        for scene in scenes:
            def runs_of(system):
                runs = self.runs_of(scene, system) + ed.select(
                    self.runs, label=MORE_SEEDS_LABEL, scene=scene, system=system)
                return sorted(runs, key=lambda r: r.seed)
            systems = [s for s in ed.SYSTEMS if runs_of(s)]
            seeds = sorted({r.seed for s in systems for r in runs_of(s)})
            self.w("### %s, seeds %s" % (scene, ",".join(map(str, seeds))))
            self.w()
            self.w("| system | runs | vis. mean | occl. ep. mean s | episodes | occl. total s | "
                   "inside frames | jerk p95 |")
            self.w("|---|---|---|---|---|---|---|---|")
            for system in systems:
                runs = runs_of(system)
                self.w("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
                    system, len(runs), fmt(mean_metric(runs, "visibility_mean"), "%.3f"),
                    fmt(mean_metric(runs, "partial_occlusion_mean_s"), "%.3f"),
                    fmt(mean_metric(runs, "occlusion_episodes"), "%.1f"),
                    fmt(mean_metric(runs, "partial_occlusion_total_s"), "%.2f"),
                    fmt(mean_metric(runs, "inside_geometry_frames"), "%.1f"),
                    fmt(mean_metric(runs, "jerk_p95"), "%.0f")))
            self.w()
            self.w("Mean occlusion episode (s) per seed:")
            self.w()
            self.w("| seed | " + " | ".join(systems) + " |")
            self.w("|---|" + "---|" * len(systems))
            for seed in seeds:
                cells = []
                for system in systems:
                    run = [r for r in runs_of(system) if r.seed == seed]
                    cells.append(fmt(run[0].metrics.get("partial_occlusion_mean_s") if run else None,
                                     "%.3f"))
                self.w("| %d | %s |" % (seed, " | ".join(cells)))
            self.w()

    def static_seeds(self):
        """The checks of the static scenes again, with cinetrack over the matrix's seeds and
        sweeps/seeds: three track-sampling seeds are what its settings were picked on."""
        scenes = [s for s in STATIC_SCENES if s in self.scenes()
                  and ed.select(self.runs, label=SEED_SWEEP_LABEL, scene=s, system="cinetrack")]
        if not scenes:
            return
        self.w("## The static scenes over more track-sampling seeds")
        self.w()
        self.w("cinetrack's runs of the matrix and of `%s` together; each baseline's matrix "
               "runs, which are the same at every seed (they draw no random numbers). The "
               "checks of the criteria table, on these runs." % SEED_SWEEP_LABEL)
        self.w()
        self.w("| scene | cinetrack seeds | vis. mean: cinetrack / best other / local sampler | "
               "jerk p95: cinetrack / %s | occl. ep. mean s: cinetrack / shortest other | "
               "inside frames, every seed | all met |" % " / ".join(
                   s.replace("_", " ") for s in JERK_RIVALS))
        self.w("|---|---|---|---|---|---|---|")
        for scene in scenes:
            mine = sorted(self.runs_of(scene, "cinetrack") + ed.select(
                self.runs, label=SEED_SWEEP_LABEL, scene=scene, system="cinetrack"),
                key=lambda r: r.seed)
            others = [s for s in self.systems(scene) if s != "cinetrack"]

            def mean_of(system, key):
                return mean_metric(mine if system == "cinetrack" else self.runs_of(scene, system), key)

            def per_system(key):
                return {s: mean_of(s, key) for s in ["cinetrack"] + others}

            vis = per_system("visibility_mean")
            best = max(others, key=lambda s: vis[s])
            local = vis.get("local_sampler")
            jerk = per_system("jerk_p95")
            dur = per_system("partial_occlusion_mean_s")
            shortest = min(others, key=lambda s: dur[s])
            met = visibility_met(vis) and jerk_met(jerk) and (
                scene not in OCCLUSION_SCENES or duration_met(dur))
            inside = [int(r.metrics.get("inside_geometry_frames", 0)) for r in mine]
            self.w("| %s | %s | %.3f / %s %.3f / %s | %.0f / %s | %s | %s | %s |" % (
                scene, ",".join(str(r.seed) for r in mine), vis["cinetrack"], best, vis[best],
                fmt(local, "%.3f"), jerk["cinetrack"],
                " / ".join(fmt(jerk.get(s), "%.0f") for s in JERK_RIVALS),
                "%.3f / %s %.3f" % (dur["cinetrack"], shortest, dur[shortest])
                if scene in OCCLUSION_SCENES else "(no check)",
                "/".join(map(str, inside)),
                "yes" if met and not any(inside) else "**no**"))
        self.w()

    def track_draws(self):
        """The criteria of each scene that has track_draws/ runs, judged again with cinetrack's
        tracks drawn from other seeds, against the baselines' matrix runs."""
        labels = sorted({r.label for r in self.runs if r.label.startswith(TRACK_DRAWS_PREFIX)},
                        key=_natural)
        scenes = [s for s in self.scenes()
                  if any(ed.select(self.runs, label=l, scene=s, system="cinetrack") for l in labels)]
        if not scenes:
            return
        self.w("## Other draws of cinetrack's tracks")
        self.w()
        self.w("In the matrix cinetrack's seed is also the seed of its sampled tracks, and that "
               "draw is the one its settings were chosen on. These runs play the matrix's seeds "
               "again with the tracks drawn from other seeds (`--set tracks.seed=K`; in the dynamic "
               "scene the boxes' motion still follows the matrix's seed), and judge the scene's "
               "checks against the baselines' matrix runs.")
        self.w()
        for scene in scenes:
            others = [s for s in self.systems(scene) if s != "cinetrack"]
            theirs = {key: {s: self.metric(scene, s, key) for s in others}
                      for key in ("visibility_mean", "jerk_p95", "partial_occlusion_mean_s")}
            checked = (["visibility", "jerk"] + (["episodes"] if scene in OCCLUSION_SCENES else [])
                       + (["walls"] if scene in STATIC_SCENES else []))
            self.w("### %s" % scene)
            self.w()
            self.w("| tracks drawn from | seeds | vis. mean | occl. ep. mean s | occl. total s | "
                   "inside frames | jerk p95 | %s |" % " | ".join(c + " check" for c in checked))
            self.w("|---|---|---|---|---|---|---|" + "---|" * len(checked))
            met_counts = {c: 0 for c in checked}
            drawn = []
            for label in [self.main] + labels:
                runs = ed.select(self.runs, label=label, scene=scene, system="cinetrack")
                if not runs:
                    continue

                def mine(key):
                    return mean_metric(runs, key)

                met = {
                    "visibility": visibility_met(dict(theirs["visibility_mean"],
                                                      cinetrack=mine("visibility_mean"))),
                    "jerk": jerk_met(dict(theirs["jerk_p95"], cinetrack=mine("jerk_p95"))),
                    "episodes": duration_met(dict(theirs["partial_occlusion_mean_s"],
                                                  cinetrack=mine("partial_occlusion_mean_s"))),
                    "walls": not any(r.metrics.get("inside_geometry_frames", 0) for r in runs),
                }
                if label == self.main:
                    source = "the matrix's seed (matrix)"
                else:
                    source = "seed %s (`%s`)" % (
                        runs[0].config.get("tracks", {}).get("seed", "?"), label)
                    drawn.append((mine("visibility_mean"), mine("partial_occlusion_mean_s")))
                    for c in checked:
                        met_counts[c] += met[c]
                self.w("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
                    source, ",".join(str(r.seed) for r in runs),
                    fmt(mine("visibility_mean"), "%.4f"),
                    fmt(mine("partial_occlusion_mean_s"), "%.3f"),
                    fmt(mine("partial_occlusion_total_s"), "%.2f"),
                    fmt(mine("inside_geometry_frames"), "%.1f"), fmt(mine("jerk_p95"), "%.0f"),
                    " | ".join("yes" if met[c] else "**no**" for c in checked)))
            self.w()
            if drawn:
                vis = [v for v, _ in drawn]
                dur = [d for _, d in drawn]
                self.w("Over the %d other draws: visibility %.4f on average (%.4f to %.4f), mean "
                       "episode %.3f s (%.3f to %.3f s); checks met on %s." % (
                           len(drawn), np.mean(vis), min(vis), max(vis), np.mean(dur), min(dur),
                           max(dur), ", ".join("%s %d of %d" % (c, met_counts[c], len(drawn))
                                               for c in checked)))
                self.w()

    def setting(self, label):
        runs = ed.select(self.runs, label=label)
        config = _flat(runs[0].config) if runs else {}
        for key in ("threads.async", "tracks.seed"):
            config.pop(key, None)
        if not config:
            return "defaults, more seeds"
        return ", ".join("`%s=%s`" % (k, _json_text(v)) for k, v in sorted(config.items()))

    def figures_section(self):
        self.w("## Figures")
        self.w()
        self.w("In the manner of the paper's figures; generated by `make_plots.py`. Each "
               "per-scene figure shows seed 1, the distributions all seeds.")
        self.w()
        for scene in self.scenes():
            self.w("### %s" % scene)
            self.w()
            self.figure("visibility_%s.png" % scene, "visibility, %s (fig. 13)" % scene)
            self.figure("motion_%s.png" % scene, "speed, acceleration, jerk over time, %s (figs. 15-17)" % scene)
            self.figure("map_%s.png" % scene, "top-down map, %s" % scene)
        self.w("### Motion distributions (fig. 14)")
        self.w()
        self.figure("distributions.png", "speed, acceleration and jerk distributions")
        for name, title in [("adaptive_scale.png", "Adaptive against naive scale (fig. 8)"),
                            ("seeds.png", "Runs over seeds with a 95 % interval (fig. 9)"),
                            ("tracks.png", "Number of tracks (figs. 10-12)"),
                            ("continuity.png", "Continuity: blend against penalty and c1"),
                            ("distance_lambda.png", "Distance-change lambda")]:
            if os.path.isfile(os.path.join(self.figures, name)):
                self.w("### %s" % title)
                self.w()
                self.figure(name, title)
        strips = sorted(f for f in os.listdir(self.figures) if f.startswith("frames_") and f.endswith(".png")) \
            if os.path.isdir(self.figures) else []
        if strips:
            self.w("### What the camera saw")
            self.w()
            self.w("Frames from `samples/render` (the target is the red sphere; where the scene "
                   "hides it, a red tint and outline). Full-length videos are written next to the "
                   "results by `scripts/evaluate.sh` (not committed).")
            self.w()
            for strip in strips:
                self.figure(strip, strip[len("frames_"):-len(".png")].replace("_", " "))

    def previous_discussion(self):
        """The Discussion a person wrote into the file being replaced, if any."""
        try:
            with open(self.out) as f:
                text = f.read()
        except OSError:
            return None
        start = text.find("\n## Discussion\n")
        if start < 0:
            return None
        body = text[start + len("\n## Discussion\n"):]
        end = body.find("\n## ")
        body = (body if end < 0 else body[:end]).strip()
        body = "\n".join(l for l in body.splitlines() if not l.startswith("<!-- Discussion"))
        if not body.strip() or "_To be written" in body:
            return None
        return body.strip()

    def hard_scenes(self):
        """The hard scenes' sections, kept as make_hard_results.py wrote them (its own step
        of scripts/evaluate.sh writes them, from runs this report does not read)."""
        try:
            with open(self.out) as f:
                text = f.read()
        except OSError:
            return
        begin, end = "<!-- hard-scenes:begin -->", "<!-- hard-scenes:end -->"
        start, stop = text.find(begin), text.find(end)
        if start < 0 or stop < start:
            return
        self.w(text[start:stop + len(end)])
        self.w()

    def realtime(self):
        """The real-time section, kept as make_realtime_results.py wrote it (its own step of
        scripts/evaluate.sh writes it, from runs this report does not read)."""
        try:
            with open(self.out) as f:
                text = f.read()
        except OSError:
            return
        begin, end = "<!-- realtime:begin", "<!-- realtime:end -->"
        start, stop = text.find(begin), text.find(end)
        if start < 0 or stop < start:
            return
        self.w(text[start:stop + len(end)])
        self.w()

    def discussion(self):
        self.w("## Discussion")
        self.w()
        kept = self.previous_discussion()
        if kept:
            self.w("<!-- Discussion: kept from the RESULTS.md this run replaced; check it "
                   "against the numbers above. -->")
            self.w()
            self.w(kept)
            self.w()
            return
        self.w("<!-- Discussion: written by a person after reading the numbers above; "
               "make_results.py keeps this section as a placeholder. -->")
        self.w()
        self.w("_To be written: where cinetrack wins and loses against the baselines, and why._")
        self.w()

    def write(self):
        if not self.runs:
            print("make_results: no runs under %s" % self.results, file=sys.stderr)
            return 1
        self.header()
        self.criteria()
        self.tables()
        self.sweeps()
        self.more_seeds()
        self.static_seeds()
        self.track_draws()
        self.hard_scenes()
        self.realtime()
        self.discussion()
        self.figures_section()
        with open(self.out, "w") as f:
            f.write("\n".join(self.lines).rstrip() + "\n")
        print(self.out)
        return 0


def _natural(text):
    """Sort key that puts tracks100 before tracks800 before tracks1600."""
    return [int(part) if part.isdigit() else part for part in re.split(r"(\d+)", text)]


def _json_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, dict):
        return "{" + ", ".join("%s: %s" % (k, _json_text(v)) for k, v in value.items()) + "}"
    return str(value)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results")
    parser.add_argument("figures")
    parser.add_argument("out")
    args = parser.parse_args(argv)
    return Report(args.results, args.figures, args.out).write()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
