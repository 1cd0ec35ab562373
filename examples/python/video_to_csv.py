#!/usr/bin/env python3
"""A video's 52 ARKit blendshape weights to a CSV file, one row per frame (and per face).

    PYTHONPATH=build/python python3 examples/python/video_to_csv.py clip.mp4 -o clip.csv

Columns: frame, seconds, face (the track id; empty on a frame without a face), confidence,
then the 52 weights in dde.BLENDSHAPE_NAMES order. The video is decoded and tracked inside
the graph (dde.track_video); only the csv module is needed, no pandas.
"""
import argparse
import csv
import sys

import dde


def parse_set(text):
    """KEY=VALUE as a Tracker parameter (the value stays a string, as `dde run --set` reads it)."""
    key, equals, value = text.partition("=")
    if not equals or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    return key, value


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("video", help="the video file (anything FFmpeg decodes)")
    parser.add_argument("-o", "--output", default="-", help="the CSV file to write (default: standard output)")
    parser.add_argument("--graph", help="a graph with an AppSource and an AppSink (default: graphs/embedded.yaml)")
    parser.add_argument("--max-frames", type=int, default=0, help="stop after this many frames (0: all)")
    parser.add_argument("--set", type=parse_set, action="append", default=[], metavar="KEY=VALUE",
                        help="a graph parameter, as dde run --set (e.g. smooth.beta=0.1, feedback_delay=4)")
    args = parser.parse_args()

    params = dict(args.set)
    if args.max_frames:
        params["source.max_frames"] = args.max_frames  # `source`: the AppSource, a VideoFile now
    output = sys.stdout if args.output == "-" else open(args.output, "w", newline="")
    frames = 0
    try:
        writer = csv.writer(output)
        writer.writerow(["frame", "seconds", "face", "confidence", *dde.BLENDSHAPE_NAMES])
        for result in dde.track_video(args.video, graph=args.graph, **params):
            if not result.faces:
                writer.writerow([result.index, f"{result.seconds:.3f}", "", "", *[""] * dde.BLENDSHAPE_COUNT])
            for face in result.faces:
                weights = (f"{w:.4f}" for w in face.blendshape_weights.tolist())
                writer.writerow([result.index, f"{result.seconds:.3f}", face.id, f"{face.confidence:.3f}", *weights])
            frames += 1
    except dde.Error as error:
        sys.exit(f"video_to_csv: {error}")
    finally:
        if output is not sys.stdout:
            output.close()
    print(f"video_to_csv: {frames} frames -> {args.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
