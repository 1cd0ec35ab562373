#!/usr/bin/env python3
"""A clip's jawOpen, smile and blink curves over time, drawn into a PNG with matplotlib.

    PYTHONPATH=build/python python3 examples/python/plot_blendshapes.py clip.mp4 -o curves.png

Smile is the mean of mouthSmileLeft and mouthSmileRight, blink that of eyeBlinkLeft and
eyeBlinkRight. Frames without a face leave gaps in the curves. No screen is needed (the Agg
backend).
"""
import argparse
import math
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only: no window, no $DISPLAY
import matplotlib.pyplot as plt  # noqa: E402

import dde  # noqa: E402

CURVES = {
    "jawOpen": ("jawOpen",),
    "smile": ("mouthSmileLeft", "mouthSmileRight"),
    "blink": ("eyeBlinkLeft", "eyeBlinkRight"),
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("video", help="the video file")
    parser.add_argument("-o", "--output", default="blendshapes.png", help="the PNG to write (default: %(default)s)")
    parser.add_argument("--graph", help="a graph with an AppSource and an AppSink (default: graphs/embedded.yaml)")
    parser.add_argument("--max-frames", type=int, default=0, help="stop after this many frames (0: all)")
    args = parser.parse_args()

    params = {"source.max_frames": args.max_frames} if args.max_frames else {}
    seconds, curves = [], {name: [] for name in CURVES}
    try:
        for result in dde.track_video(args.video, graph=args.graph, **params):
            seconds.append(result.seconds)
            face = result.faces[0] if result.faces else None
            for name, shapes in CURVES.items():
                curves[name].append(sum(face.blendshapes[s] for s in shapes) / len(shapes) if face else math.nan)
    except dde.Error as error:
        sys.exit(f"plot_blendshapes: {error}")
    if not seconds:
        sys.exit(f"plot_blendshapes: {args.video} has no frames")

    figure, axes = plt.subplots(figsize=(10, 4), constrained_layout=True)
    for name, values in curves.items():
        axes.plot(seconds, values, label=name, linewidth=1)
    axes.set(xlabel="seconds", ylabel="weight", ylim=(0, 1), title=f"blendshapes of {pathlib.Path(args.video).name}")
    axes.legend(loc="upper right")
    axes.grid(alpha=0.3)
    figure.savefig(args.output, dpi=120)
    print(f"plot_blendshapes: {len(seconds)} frames -> {args.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
