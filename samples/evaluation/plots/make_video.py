#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""What the camera saw, from a run's rendered frames (cinetrack_evaluate --render-every N).

    /usr/bin/python3 samples/evaluation/plots/make_video.py RUN_DIR [--video OUT.mp4]
        [--strip OUT.png] [--strip-frames 6] [--fps F] [--dpi 90]

--video: an MP4 of frames/*.png through ffmpeg when it is installed (libx264 when ffmpeg
has it, else its own mpeg4 encoder); without ffmpeg the video is skipped with a message.
--strip: a contact strip of a few frames spread over the run, each captioned with its
time, as one small PNG (what docs/RESULTS.md embeds). Prints what it wrote.
"""

import argparse
import glob
import os
import re
import shutil
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

FPS = 60.0
_FRAME = re.compile(r"frame_(\d+)\.png$")


def frames_of(run_dir):
    frames = []
    for path in glob.glob(os.path.join(run_dir, "frames", "frame_*.png")):
        m = _FRAME.search(path)
        if m:
            frames.append((int(m.group(1)), path))
    return sorted(frames)


def ffmpeg_encoder():
    if not shutil.which("ffmpeg"):
        return None
    listing = subprocess.run(["ffmpeg", "-hide_banner", "-encoders"], capture_output=True, text=True)
    return "libx264" if re.search(r"\blibx264\b", listing.stdout) else "mpeg4"


def write_video(frames, out, fps):
    encoder = ffmpeg_encoder()
    if encoder is None:
        print("make_video: ffmpeg not found, no video (the strip still works)", file=sys.stderr)
        return False
    # The frames are numbered by the CSV's frame index, every N-th: hand ffmpeg a list so
    # the numbering needs no pattern.
    listing = out + ".frames.txt"
    with open(listing, "w") as f:
        for _, path in frames:
            f.write("file '%s'\nduration %f\n" % (os.path.abspath(path).replace("'", "'\\''"), 1.0 / fps))
    command = ["ffmpeg", "-hide_banner", "-loglevel", "error", "-y", "-f", "concat", "-safe", "0",
               "-i", listing, "-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2,format=yuv420p",
               "-r", "%g" % fps, "-c:v", encoder]
    command += ["-crf", "23", "-preset", "veryfast"] if encoder == "libx264" else ["-q:v", "4"]
    result = subprocess.run(command + [out])
    os.remove(listing)
    if result.returncode != 0:
        print("make_video: ffmpeg failed (exit %d)" % result.returncode, file=sys.stderr)
        return False
    print(out)
    return True


def write_strip(frames, out, count, dpi, title):
    count = max(1, min(count, len(frames)))
    picks = [frames[round(i * (len(frames) - 1) / max(count - 1, 1))] for i in range(count)]
    columns = min(count, 3)
    rows = (count + columns - 1) // columns
    first = mpimg.imread(picks[0][1])
    aspect = first.shape[0] / first.shape[1]
    fig, axes = plt.subplots(rows, columns, figsize=(3.6 * columns, 3.6 * columns * aspect * rows / columns + 0.5),
                             squeeze=False, constrained_layout=True)
    for ax in axes.flat:
        ax.axis("off")
    for ax, (index, path) in zip(axes.flat, picks):
        ax.imshow(mpimg.imread(path))
        ax.set_title("t = %.1f s" % ((index + 1) / FPS), fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    print(out)


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("run", help="a run directory with frames/")
    parser.add_argument("--video", help="MP4 to write")
    parser.add_argument("--strip", help="contact strip PNG to write")
    parser.add_argument("--strip-frames", type=int, default=6)
    parser.add_argument("--fps", type=float, default=0, help="video frame rate; default: real time")
    parser.add_argument("--dpi", type=int, default=90)
    parser.add_argument("--title", default="")
    args = parser.parse_args(argv)
    frames = frames_of(args.run)
    if not frames:
        print("make_video: no frames under %s/frames" % args.run, file=sys.stderr)
        return 1
    fps = args.fps
    if fps <= 0:
        step = frames[1][0] - frames[0][0] if len(frames) > 1 else 1
        fps = FPS / max(step, 1)
    ok = True
    if args.video:
        ok = write_video(frames, args.video, fps) and ok
    if args.strip:
        write_strip(frames, args.strip, args.strip_frames, args.dpi, args.title)
    return 0 if ok or args.strip else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
