#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""One rendered frame of each of a few runs side by side, with the screen position each
run's framing asks for marked (cinetrack_evaluate --render-every N, docs/CONFIG.md
"Framing").

    /usr/bin/python3 samples/evaluation/plots/make_framing_strip.py OUT.png RUN_DIR [RUN_DIR ...]
        --frame N [--labels A,B,...] [--title TEXT] [--dpi 80]

Each RUN_DIR holds summary.json and frames/frame_<N>.png. The wanted position is read from
the run's config (`framing.screen_x`, `framing.screen_y`; 0 where absent) and drawn as a
small cross; a dead zone (`framing.dead_zone_width`, `_height`) as a dashed rectangle
around it. The frames are rendered with a 60 degree vertical field of view and the frame's
own aspect, so a run whose `framing.vertical_fov_deg` or `framing.aspect` differ from those
is refused: its cross would not be where its camera frames the target. Each panel's caption
is its label (else the run's directory name), the asked position and the dead zone's size. The PNG is reduced to
256 colours (make_plots.save_small_png). Prints what it wrote.
"""

import argparse
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_plots import save_small_png  # noqa: E402

# What samples/render draws with (RenderCamera's default field of view).
RENDER_VERTICAL_FOV_DEG = 60.0
CROSS_COLOUR = "#00e5ff"


def framing_of(run_dir):
    """The run's framing keys, with the library's defaults for those it does not set
    (aspect: None, to be taken from the frame)."""
    with open(os.path.join(run_dir, "summary.json")) as f:
        config = json.load(f).get("config", {})
    given = config.get("framing", {}) if isinstance(config, dict) else {}
    framing = {"screen_x": 0.0, "screen_y": 0.0, "dead_zone_width": 0.0, "dead_zone_height": 0.0,
               "vertical_fov_deg": RENDER_VERTICAL_FOV_DEG, "aspect": None}
    for key, value in given.items():
        if key in framing:
            framing[key] = float(value)
    return framing


def to_pixels(x, y, width, height):
    """Normalised device coordinates (x right, y up, -1 to 1 edge to edge) to image pixels
    (from the top left corner), as samples/render lays its pixels."""
    return (x + 1.0) * 0.5 * width, (1.0 - y) * 0.5 * height


def draw_panel(ax, image, framing, caption):
    height, width = image.shape[0], image.shape[1]
    ax.imshow(image, interpolation="nearest")
    ax.set_xlim(0, width)
    ax.set_ylim(height, 0)
    ax.axis("off")
    wanted = framing["screen_x"], framing["screen_y"]
    zone_w, zone_h = framing["dead_zone_width"], framing["dead_zone_height"]
    if zone_w > 0 or zone_h > 0:
        left, top = to_pixels(wanted[0] - zone_w / 2, wanted[1] + zone_h / 2, width, height)
        ax.add_patch(Rectangle((left, top), zone_w / 2 * width, zone_h / 2 * height, fill=False,
                               linestyle="--", linewidth=1, edgecolor=CROSS_COLOUR))
    px, py = to_pixels(wanted[0], wanted[1], width, height)
    arm = 0.035 * height
    ax.plot([px - arm, px + arm], [py, py], color=CROSS_COLOUR, linewidth=1.2)
    ax.plot([px, px], [py - arm, py + arm], color=CROSS_COLOUR, linewidth=1.2)
    ax.set_title(caption, fontsize=8)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", help="PNG to write")
    parser.add_argument("runs", nargs="+", help="run directories with summary.json and frames/")
    parser.add_argument("--frame", type=int, required=True, help="the frame index to show")
    parser.add_argument("--labels", help="comma-separated captions, one per run")
    parser.add_argument("--title")
    parser.add_argument("--dpi", type=int, default=80)
    args = parser.parse_args(argv[1:])
    labels = args.labels.split(",") if args.labels else [os.path.basename(os.path.normpath(r))
                                                         for r in args.runs]
    if len(labels) != len(args.runs):
        parser.error("--labels: %d labels for %d runs" % (len(labels), len(args.runs)))

    panels = []
    for run_dir, label in zip(args.runs, labels):
        path = os.path.join(run_dir, "frames", "frame_%05d.png" % args.frame)
        if not os.path.exists(path):
            parser.error("%s: no frame %d (run it with --render-every dividing %d)"
                         % (run_dir, args.frame, args.frame))
        image = mpimg.imread(path)
        framing = framing_of(run_dir)
        aspect = image.shape[1] / image.shape[0]
        if abs(framing["vertical_fov_deg"] - RENDER_VERTICAL_FOV_DEG) > 1e-9 or (
                framing["aspect"] is not None and abs(framing["aspect"] - aspect) > 1e-3 * aspect):
            parser.error("%s: framing.vertical_fov_deg and framing.aspect must match the frames "
                         "(%g degrees, %.4f)" % (run_dir, RENDER_VERTICAL_FOV_DEG, aspect))
        caption = "%s: (%.3g, %.3g)" % (label, framing["screen_x"], framing["screen_y"])
        if framing["dead_zone_width"] > 0 or framing["dead_zone_height"] > 0:
            caption += ", zone %.3g x %.3g" % (framing["dead_zone_width"], framing["dead_zone_height"])
        panels.append((image, framing, caption))

    first = panels[0][0]
    aspect = first.shape[0] / first.shape[1]
    columns = len(panels)
    fig, axes = plt.subplots(1, columns, figsize=(3.6 * columns, 3.6 * aspect + 0.45), squeeze=False,
                             constrained_layout=True)
    for ax, (image, framing, caption) in zip(axes.flat, panels):
        draw_panel(ax, image, framing, caption)
    if args.title:
        fig.suptitle(args.title, fontsize=9)
    save_small_png(fig, args.out, args.dpi)
    plt.close(fig)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
