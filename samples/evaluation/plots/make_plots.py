#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""PNG plots of cinetrack_evaluate's runs, in the manner of the paper's figures 8 to 17.

    /usr/bin/python3 samples/evaluation/plots/make_plots.py RESULTS_DIR OUT_DIR [--dpi 90]
        [--scenes-dir samples/scenes]

RESULTS_DIR holds run directories (<label>/<scene>/<system>/seed<S>/, see evaldata.py);
what is there decides what is drawn:

  visibility_<scene>.png    fig 13: visibility over time per system, degree of occlusion,
                            partial-occlusion episode durations
  distributions.png         fig 14: speed, acceleration and jerk distributions per system
  motion_<scene>.png        figs 15-17: speed, acceleration and jerk over time
  map_<scene>.png           top-down map (x-z; y is up) of the scene, target and camera paths
  adaptive_scale.png        fig 8: half-axis scales, fail ratios, mean cost of the five best
                            tracks, adaptive against naive (sweeps/adaptive_off)
  seeds.png                 fig 9: mean over seeds with a 95 % interval
  tracks.png                figs 10-12: 100 / 800 / 1600 / 2400 tracks (sweeps/tracks<N>)
  continuity.png            "blend" against "penalty" and "c1" (sweeps/penalty, sweeps/c1)
  distance_lambda.png       costs.distance_change_lambda_m2 values (sweeps/lambda<X>)

Prints each file it writes. Needs Debian's matplotlib and numpy (python3-matplotlib,
python3-numpy): run it with /usr/bin/python3.
"""

import argparse
import io
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaldata as ed  # noqa: E402

HALF_AXES = [("px", "+x"), ("nx", "-x"), ("py", "+y"), ("ny", "-y")]
HALF_AXIS_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd"]
REFERENCE_SCENE = "toy_maze"  # the paper's sweeps (figs 8 to 12) are on the toy example


class Plotter:
    def __init__(self, root, out, dpi, scenes_dir):
        self.root = root
        self.out = out
        self.dpi = dpi
        self.scenes_dir = scenes_dir
        self.runs = ed.find_runs(root)
        self.main = ed.main_label(self.runs)
        self.written = []

    def save(self, fig, name):
        path = os.path.join(self.out, name)
        save_small_png(fig, path, self.dpi)
        plt.close(fig)
        self.written.append(path)
        print(path)

    def main_runs(self, **kw):
        return ed.select(self.runs, label=self.main, **kw)

    def scenes(self):
        return sorted({r.scene for r in self.main_runs()}, key=ed.scene_order)

    def systems(self, scene):
        seen = [r.system for r in self.main_runs(scene=scene)]
        return [s for s in ed.SYSTEMS if s in seen] + sorted(set(seen) - set(ed.SYSTEMS))

    def first_seed(self, scene, system):
        runs = self.main_runs(scene=scene, system=system)
        return runs[0] if runs else None

    # --- fig 13 ---------------------------------------------------------------------------
    def visibility(self, scene):
        systems = self.systems(scene)
        fig = plt.figure(figsize=(11, 6.2), constrained_layout=True)
        grid = fig.add_gridspec(2, 2, height_ratios=[1.3, 1])
        over_time = fig.add_subplot(grid[0, :])
        for system in systems:
            run = self.first_seed(scene, system)
            s = run.series
            over_time.plot(s["time"], ed.rolling_mean(s["visibility"], 15), lw=1.0,
                           color=ed.SYSTEM_COLORS.get(system), label=ed.SYSTEM_LABELS.get(system, system))
        over_time.set_ylim(-0.03, 1.03)
        over_time.set_xlabel("time (s)")
        over_time.set_ylabel("visibility")
        over_time.set_title("(a) visibility over time, seed %d (0.25 s moving mean)" %
                            self.first_seed(scene, systems[0]).seed)
        over_time.legend(loc="lower left", fontsize=8, ncol=len(systems))
        over_time.grid(alpha=0.3)

        degree = fig.add_subplot(grid[1, 0])
        episodes = fig.add_subplot(grid[1, 1])
        degrees, durations, labels, colors = [], [], [], []
        for system in systems:
            vis = np.concatenate([r.series["visibility"] for r in self.main_runs(scene=scene, system=system)])
            occluded = 1.0 - vis[vis < 1.0]
            degrees.append(occluded if occluded.size else np.array([0.0]))
            durations.append(np.concatenate(
                [ed.occlusion_episodes(r.series["visibility"]) for r in self.main_runs(scene=scene, system=system)]
                + [np.array([])]))
            labels.append(system)
            colors.append(ed.SYSTEM_COLORS.get(system, "grey"))
        _boxes(degree, degrees, labels, colors)
        degree.set_ylabel("1 - visibility")
        degree.set_title("(b) degree of occlusion when not fully visible", fontsize=10)
        _boxes(episodes, [d if d.size else np.array([0.0]) for d in durations], labels, colors)
        episodes.set_ylabel("episode duration (s)")
        episodes.set_title("(c) partial-occlusion episodes (all seeds; n = %s)" %
                           ", ".join(str(d.size) for d in durations), fontsize=10)
        fig.suptitle("%s: visibility of the target" % scene)
        self.save(fig, "visibility_%s.png" % scene)

    # --- fig 14 ---------------------------------------------------------------------------
    def distributions(self):
        scenes = self.scenes()
        fig, axes = plt.subplots(len(scenes), 3, figsize=(11, 2.3 * len(scenes) + 0.6),
                                 squeeze=False, constrained_layout=True)
        for row, scene in enumerate(scenes):
            systems = self.systems(scene)
            for col, (column, unit) in enumerate([("speed", "m/s"), ("accel", "m/s²"), ("jerk", "m/s³")]):
                data = []
                for system in systems:
                    values = np.concatenate([r.series[column] for r in self.main_runs(scene=scene, system=system)])
                    values = values[np.isfinite(values)]
                    data.append(values if values.size else np.array([0.0]))
                ax = axes[row, col]
                _boxes(ax, data, systems, [ed.SYSTEM_COLORS.get(s, "grey") for s in systems])
                if column != "speed":
                    _symlog(ax, 1.0)
                ax.set_ylabel("%s (%s)" % (column, unit), fontsize=9)
                if row == 0:
                    ax.set_title({"speed": "(a) speed", "accel": "(b) acceleration", "jerk": "(c) jerk"}[column])
                if col == 0:
                    ax.annotate(scene, xy=(-0.32, 0.5), xycoords="axes fraction", rotation=90,
                                va="center", fontsize=10, fontweight="bold")
        fig.suptitle("Camera motion distributions (boxes: quartiles, whiskers: 5th-95th percentile, all seeds)")
        self.save(fig, "distributions.png")

    # --- figs 15 to 17 --------------------------------------------------------------------
    def motion(self, scene):
        systems = self.systems(scene)
        fig, axes = plt.subplots(3, 1, figsize=(11, 7), sharex=True, constrained_layout=True)
        for ax, (column, unit, title) in zip(axes, [("speed", "m/s", "speed"),
                                                    ("accel", "m/s²", "acceleration"),
                                                    ("jerk", "m/s³", "jerk")]):
            top = 0.0
            for system in systems:
                s = self.first_seed(scene, system).series
                ax.plot(s["time"], s[column], lw=0.7, alpha=0.85, color=ed.SYSTEM_COLORS.get(system),
                        label=ed.SYSTEM_LABELS.get(system, system))
                finite = s[column][np.isfinite(s[column])]
                if finite.size:
                    top = max(top, np.percentile(finite, 99.5))
            if column == "speed":
                ax.set_ylim(0, top * 1.05 if top > 0 else 1)
            else:
                _symlog(ax, 1.0)
            ax.set_ylabel("%s (%s)" % (title, unit))
            ax.grid(alpha=0.3)
        axes[0].legend(loc="upper right", fontsize=8, ncol=len(systems))
        axes[0].set_title("%s: camera speed, acceleration and jerk over time, seed %d "
                          "(speed cut at its 99.5th percentile; acceleration and jerk logarithmic above 1)" % (scene, self.first_seed(scene, systems[0]).seed))
        axes[-1].set_xlabel("time (s)")
        self.save(fig, "motion_%s.png" % scene)

    # --- map ------------------------------------------------------------------------------
    def scene_map(self, scene):
        scene_file = os.path.join(self.scenes_dir, scene + ".json")
        any_run = self.main_runs(scene=scene)[0]
        scene_file = any_run.summary.get("scene_file", scene_file)
        if not os.path.isfile(scene_file):
            scene_file = os.path.join(self.scenes_dir, scene + ".json")
        fig, ax = plt.subplots(figsize=(7.5, 7.5), constrained_layout=True)
        xs, zs = [], []
        if os.path.isfile(scene_file):
            _, footprints = ed.scene_footprints(scene_file)
            # Floors and ceilings would hide everything: a floor (top near 0) is the
            # background, anything starting above head height is drawn as an outline.
            for fp in sorted(footprints, key=lambda f: f["top"]):
                poly = fp["polygon"]
                if len(poly) < 3:
                    continue
                if fp["top"] <= 0.05:
                    ax.add_patch(Polygon(poly, closed=True, facecolor="#f2f0ea", edgecolor="#ccc", lw=0.5, zorder=0))
                    continue
                if fp["swept"] is not None:
                    ax.add_patch(Polygon(fp["swept"], closed=True, facecolor="none", edgecolor=fp["color"],
                                         hatch="//", lw=0.6, zorder=1))
                xs.append(poly[:, 0])
                zs.append(poly[:, 1])
                elevated = fp["bottom"] > 2.0
                ax.add_patch(Polygon(poly, closed=True, facecolor="none" if elevated else fp["color"],
                                     edgecolor="#555" if not elevated else fp["color"],
                                     lw=0.5, ls="--" if elevated else "-", alpha=0.9, zorder=2))
        target = any_run.series
        ax.plot(target["target_x"], target["target_z"], color="black", lw=1.6, ls="--", label="target", zorder=4)
        xs.append(target["target_x"])
        zs.append(target["target_z"])
        for system in self.systems(scene):
            s = self.first_seed(scene, system).series
            ax.plot(s["cam_x"], s["cam_z"], lw=1.0, color=ed.SYSTEM_COLORS.get(system),
                    label=ed.SYSTEM_LABELS.get(system, system), zorder=5)
            ax.plot(s["cam_x"][:1], s["cam_z"][:1], "o", ms=4, color=ed.SYSTEM_COLORS.get(system), zorder=6)
            xs.append(s["cam_x"])
            zs.append(s["cam_z"])
        # Every 10 s, the target's place, to read the paths against the time axes of the
        # other figures.
        t = target["time"]
        for mark in np.arange(10, t[-1] if t.size else 0, 10):
            i = int(np.searchsorted(t, mark))
            if i < t.size:
                ax.annotate("%d s" % mark, (target["target_x"][i], target["target_z"][i]), fontsize=7,
                            xytext=(3, 3), textcoords="offset points", zorder=7)
        allx, allz = np.concatenate(xs), np.concatenate(zs)
        pad = 3.0
        ax.set_xlim(np.nanmin(allx) - pad, np.nanmax(allx) + pad)
        ax.set_ylim(np.nanmax(allz) + pad, np.nanmin(allz) - pad)  # -z (forward) up the page
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.grid(alpha=0.25)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.07), fontsize=8, ncol=3)
        ax.set_title("%s from above (y up; dashed outlines: objects above 2 m, hatched: a slider's reach)"
                     % scene, fontsize=9)
        self.save(fig, "map_%s.png" % scene)

    # --- fig 8 ----------------------------------------------------------------------------
    def adaptive_scale(self):
        naive = ed.select(self.runs, label="sweeps/adaptive_off", scene=REFERENCE_SCENE, system="cinetrack")
        adaptive = ed.select(self.runs, label=self.main, scene=REFERENCE_SCENE, system="cinetrack")
        if not naive or not adaptive:
            return
        seed = naive[0].seed
        adaptive_run = next((r for r in adaptive if r.seed == seed), adaptive[0])
        a, n = adaptive_run.series, naive[0].series
        fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True, constrained_layout=True)
        for (key, name), color in zip(HALF_AXES, HALF_AXIS_COLORS):
            axes[0].plot(a["time"], a["scale_" + key], color=color, lw=1.1, label="adaptive " + name)
        axes[0].plot(n["time"], n["scale_px"], color="black", lw=1.0, ls=":", label="naive (all sides)")
        axes[0].set_ylabel("half-axis scale")
        axes[0].set_title("(a) scales of the four half-axes")
        axes[0].legend(fontsize=8, ncol=5, loc="lower left")
        for (key, name), color in zip(HALF_AXES, HALF_AXIS_COLORS):
            axes[1].plot(a["time"], a["fail_" + key], color=color, lw=1.0, label="adaptive " + name)
            axes[1].plot(n["time"], n["fail_" + key], color=color, lw=0.8, ls="--", alpha=0.7,
                         label="naive " + name)
        axes[1].set_ylabel("fail ratio")
        axes[1].set_ylim(-0.02, 1.02)
        axes[1].set_title("(b) share of failed rays per half-axis (solid: adaptive, dashed: naive)")
        axes[1].legend(fontsize=7, ncol=4, loc="upper right")
        axes[2].plot(a["time"], a["mean5_cost"], color=ed.SYSTEM_COLORS["cinetrack"], lw=1.1, label="adaptive")
        axes[2].plot(n["time"], n["mean5_cost"], color="#d62728", lw=1.0, label="naive")
        axes[2].set_ylabel("mean cost")
        axes[2].set_title("(c) mean cost of the five best tracks: adaptive %.3f, naive %.3f on average"
                          % (np.nanmean(a["mean5_cost"]), np.nanmean(n["mean5_cost"])))
        axes[2].legend(fontsize=8)
        axes[2].set_xlabel("time (s)")
        for ax in axes:
            ax.grid(alpha=0.3)
        fig.suptitle("%s, seed %d: adaptive against naive scale" % (REFERENCE_SCENE, seed))
        self.save(fig, "adaptive_scale.png")

    # --- fig 9 ----------------------------------------------------------------------------
    def seed_runs(self):
        """cinetrack on the reference scene at default settings, one run per seed: the
        matrix's seeds and sweeps/seeds."""
        by_seed = {}
        for label in (self.main, "sweeps/seeds"):
            for r in ed.select(self.runs, label=label, scene=REFERENCE_SCENE, system="cinetrack"):
                by_seed.setdefault(r.seed, r)
        return [by_seed[s] for s in sorted(by_seed)]

    def seeds(self):
        runs = self.seed_runs()
        if len(runs) < 3:
            return
        fig, axes = plt.subplots(3, 1, figsize=(11, 7.5), sharex=True, constrained_layout=True)
        for ax, (column, unit, window) in zip(axes, [("visibility", "", 15), ("speed", "m/s", 15),
                                                     ("jerk", "m/s³", 30)]):
            t, stack = _stack(runs, column, window)
            mean, half = ed.mean_interval(stack)
            ax.fill_between(t, mean - half, mean + half, color="#d62728", alpha=0.35, lw=0,
                            label="95 % interval of the mean")
            ax.plot(t, mean, color=ed.SYSTEM_COLORS["cinetrack"], lw=1.0, label="mean over seeds")
            ax.set_ylabel(column + (" (%s)" % unit if unit else ""))
            ax.grid(alpha=0.3)
        axes[0].set_ylim(-0.03, 1.03)
        axes[0].legend(fontsize=8, loc="lower left")
        axes[0].set_title("%s, cinetrack, %d track-sampling seeds (%s): moving means of %s"
                          % (REFERENCE_SCENE, len(runs), ",".join(str(r.seed) for r in runs),
                             "0.25 s (visibility, speed) and 0.5 s (jerk)"), fontsize=10)
        axes[-1].set_xlabel("time (s)")
        self.save(fig, "seeds.png")

    # --- figs 10 to 12 and the other sweeps -----------------------------------------------
    def sweep_figure(self, groups, name, title):
        """groups: [(legend, [runs])]; visibility, speed and jerk over time, each group the
        mean over its seeds, and a box plot of each group's per-frame values."""
        groups = [(legend, runs) for legend, runs in groups if runs]
        if len(groups) < 2:
            return
        colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(groups)))
        fig = plt.figure(figsize=(12, 7.5), constrained_layout=True)
        grid = fig.add_gridspec(3, 2, width_ratios=[3.2, 1])
        for row, (column, unit, window) in enumerate([("visibility", "", 30), ("speed", "m/s", 30),
                                                      ("jerk", "m/s³", 30)]):
            ax = fig.add_subplot(grid[row, 0])
            box = fig.add_subplot(grid[row, 1])
            data = []
            for (legend, runs), color in zip(groups, colors):
                t, stack = _stack(runs, column, window)
                ax.plot(t, np.nanmean(stack, axis=0), color=color, lw=1.0,
                        label="%s (%d run%s)" % (legend, len(runs), "s" if len(runs) > 1 else ""))
                values = np.concatenate([r.series[column] for r in runs])
                data.append(values[np.isfinite(values)])
            ax.set_ylabel(column + (" (%s)" % unit if unit else ""))
            ax.grid(alpha=0.3)
            if column == "visibility":
                ax.set_ylim(-0.03, 1.03)
                ax.legend(fontsize=8, loc="lower left", ncol=len(groups))
            if column == "visibility":
                # Mostly 1: a box would be a line; the mean says more.
                means = [float(np.mean(d)) if d.size else float("nan") for d in data]
                box.bar(range(1, len(means) + 1), means, color=colors, alpha=0.7)
                for x, m in enumerate(means, start=1):
                    box.annotate("%.3f" % m, (x, m), ha="center", va="bottom", fontsize=7)
                box.set_xticks(range(1, len(means) + 1))
                box.set_xticklabels([g[0] for g in groups], fontsize=8)
                box.set_ylim(max(0.0, min(means) - 0.05), 1.01)
                box.set_title("mean visibility", fontsize=8)
            else:
                _boxes(box, data, [g[0] for g in groups], colors)
            if column == "jerk":
                _symlog(box, 1.0)
            box.tick_params(axis="x", labelsize=7, rotation=20)
            if row == 2:
                ax.set_xlabel("time (s)")
        fig.suptitle(title + " (lines: mean over seeds of 0.5 s moving means; boxes: every frame)")
        self.save(fig, name)

    def sweep_runs(self, label, predicate=None):
        runs = ed.select(self.runs, label=label, scene=REFERENCE_SCENE, system="cinetrack")
        return [r for r in runs if predicate is None or predicate(r)]

    def default_runs(self):
        return ed.select(self.runs, label=self.main, scene=REFERENCE_SCENE, system="cinetrack")

    def tracks(self):
        groups = {}
        for label in sorted({r.label for r in self.runs if r.label.startswith("sweeps/tracks")}):
            for r in self.sweep_runs(label):
                groups.setdefault(int(r.config.get("tracks", {}).get("count", 2400)), []).append(r)
        if not groups:
            return
        groups.setdefault(2400, []).extend(self.default_runs())
        ordered = [("%d tracks" % k, groups[k]) for k in sorted(groups)]
        self.sweep_figure(ordered, "tracks.png", "%s: the number of sampled tracks" % REFERENCE_SCENE)

    def continuity(self):
        penalty = self.sweep_runs("sweeps/penalty")
        c1 = self.sweep_runs("sweeps/c1")
        if not penalty and not c1:
            return
        seeds = {r.seed for r in penalty + c1}
        blend = [r for r in self.default_runs() if r.seed in seeds]
        groups = [('"blend" (default)', blend), ('"penalty" (paper)', penalty), ('"c1"', c1)]
        self.sweep_figure([g for g in groups if g[1]], "continuity.png",
                          "%s: how a new track joins the played one" % REFERENCE_SCENE)

    def distance_lambda(self):
        groups = {}
        for label in sorted({r.label for r in self.runs if r.label.startswith("sweeps/lambda")}):
            for r in self.sweep_runs(label):
                groups.setdefault(float(r.config.get("costs", {}).get("distance_change_lambda_m2", 4e-3)),
                                   []).append(r)
        if not groups:
            return
        seeds = {r.seed for runs in groups.values() for r in runs}
        groups.setdefault(4e-3, []).extend(r for r in self.default_runs() if r.seed in seeds)
        ordered = [("λ = %g m²%s" % (k, " (default)" if k == 4e-3 else ""), groups[k]) for k in sorted(groups)]
        colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(ordered)))
        fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True,
                                 gridspec_kw={"width_ratios": [2.2, 1, 1]})
        for (legend, runs), color in zip(ordered, colors):
            t, stack = _stack(runs, "distance", 1)
            axes[0].plot(t, np.nanmean(stack, axis=0), color=color, lw=1.0, label=legend)
        axes[0].axhspan(2.0, 8.0, color="grey", alpha=0.1, label="costs.distance_range_m")
        axes[0].set_xlabel("time (s)")
        axes[0].set_ylabel("camera-target distance (m)")
        axes[0].legend(fontsize=7)
        axes[0].grid(alpha=0.3)
        changes, jerks = [], []
        for _, runs in ordered:
            c = np.concatenate([np.abs(np.diff(r.series["distance"])) * ed.FPS for r in runs])
            changes.append(c[np.isfinite(c)])
            j = np.concatenate([r.series["jerk"] for r in runs])
            jerks.append(j[np.isfinite(j)])
        labels = [legend.split(" (")[0] for legend, _ in ordered]
        _boxes(axes[1], changes, labels, colors)
        axes[1].set_ylabel("|d distance / dt| (m/s)")
        _symlog(axes[1], 0.1)
        _boxes(axes[2], jerks, labels, colors)
        axes[2].set_ylabel("jerk (m/s³)")
        _symlog(axes[2], 1.0)
        for ax in axes[1:]:
            ax.tick_params(axis="x", labelsize=7, rotation=20)
        fig.suptitle("%s: the distance-change cost's lambda" % REFERENCE_SCENE)
        self.save(fig, "distance_lambda.png")

    def all(self):
        if not self.runs:
            print("make_plots: no runs under %s" % self.root, file=sys.stderr)
            return 1
        for scene in self.scenes():
            self.visibility(scene)
            self.motion(scene)
            self.scene_map(scene)
        self.distributions()
        self.adaptive_scale()
        self.seeds()
        self.tracks()
        self.continuity()
        self.distance_lambda()
        return 0


def save_small_png(fig, path, dpi):
    """The figure as a PNG of at most 256 colours: plots have few, and the committed
    images stay small. Falls back to matplotlib's own PNG without Pillow."""
    try:
        from PIL import Image
    except ImportError:
        fig.savefig(path, dpi=dpi)
        return
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=dpi, format="png")
    buffer.seek(0)
    with Image.open(buffer) as image:
        # Pillow before 9.1 names the method by number (0 is median cut).
        median_cut = Image.Quantize.MEDIANCUT if hasattr(Image, "Quantize") else 0
        image.convert("RGB").quantize(colors=256, method=median_cut).save(path, optimize=True)


def _symlog(ax, linthresh):
    """Linear near zero, logarithmic beyond: jerk spans orders of magnitude."""
    ax.set_yscale("symlog", linthresh=linthresh)
    ax.set_ylim(bottom=0)


def _boxes(ax, data, labels, colors):
    parts = ax.boxplot(data, whis=(5, 95), showfliers=False, patch_artist=True, widths=0.6)
    for patch, color in zip(parts["boxes"], colors):
        patch.set_facecolor(color)
        patch.set_alpha(0.6)
    for median in parts["medians"]:
        median.set_color("black")
    ax.set_xticks(range(1, len(labels) + 1))
    ax.set_xticklabels(labels, fontsize=8)
    ax.grid(axis="y", alpha=0.3)


def _stack(runs, column, window):
    """The runs' column (moving mean over window frames) as rows cut to the shortest run,
    with the shortest run's time axis."""
    length = min(len(r.series[column]) for r in runs)
    stack = np.array([ed.rolling_mean(r.series[column][:length], window) for r in runs])
    shortest = min(runs, key=lambda r: len(r.series[column]))
    return shortest.series["time"][:length], stack


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", help="directory of cinetrack_evaluate runs")
    parser.add_argument("out", help="where the PNGs go")
    parser.add_argument("--dpi", type=int, default=90)
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--scenes-dir", default=os.path.normpath(os.path.join(here, "..", "..", "scenes")))
    args = parser.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    return Plotter(args.results, args.out, args.dpi, args.scenes_dir).all()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
