#!/usr/bin/env python3
"""The webcam tracked and streamed to a VTuber app over VMC, with a status line per second.

    PYTHONPATH=build/python python3 examples/python/webcam_vmc.py --device /dev/video0 --port 39539

The graph (webcam_vmc.yaml beside this script: graphs/webcam.yaml's camera, tracker and VMC
sender, plus an AppSink) has its own source, so the tracker is iterated: each frame's faces
come back to Python while the VMC sender inside the graph streams them to HOST:PORT
(VSeeFace, VNyan, ... listening for VMC). Stop with Ctrl-C.
"""
import argparse
import pathlib
import sys
import time

import dde

GRAPH = pathlib.Path(__file__).resolve().with_name("webcam_vmc.yaml")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--device", default="/dev/video0", help="the V4L2 camera (default: %(default)s)")
    parser.add_argument("--host", default="127.0.0.1", help="the VMC receiver's address (default: %(default)s)")
    parser.add_argument("--port", type=int, default=39539, help="the VMC receiver's UDP port (default: %(default)s)")
    parser.add_argument("--graph", default=str(GRAPH),
                        help="a graph with its own source, a VmcSender `vmc` and an AppSink (default: webcam_vmc.yaml)")
    parser.add_argument("--seconds", type=float, default=0, help="stop after this long (0: until Ctrl-C)")
    args = parser.parse_args()

    params = {"vmc.host": args.host, "vmc.port": args.port}
    if args.graph == str(GRAPH):
        params["camera.device"] = args.device
    try:
        with dde.Tracker(graph=args.graph, **params) as tracker:
            source = args.device if args.graph == str(GRAPH) else args.graph
            print(f"webcam_vmc: tracking {source}, sending VMC to {args.host}:{args.port}; Ctrl-C stops",
                  file=sys.stderr)
            started = last = time.monotonic()
            frames = with_face = 0
            for result in tracker:
                frames += 1
                with_face += bool(result.faces)
                now = time.monotonic()
                if now - last >= 1:
                    last = now
                    face = result.faces[0] if result.faces else None
                    state = (f"jawOpen {face.blendshapes['jawOpen']:.2f}, blink "
                             f"{face.blendshapes['eyeBlinkLeft']:.2f}/{face.blendshapes['eyeBlinkRight']:.2f}, "
                             f"head z {face.translation[2]:.0f} cm" if face else "no face")
                    print(f"{result.seconds:8.2f} s  {tracker.frames_per_second:5.1f} fps  "
                          f"face on {with_face}/{frames} frames  {state}", flush=True)
                if args.seconds and now - started >= args.seconds:
                    break
    except KeyboardInterrupt:
        pass  # leaving the with block closed the tracker
    except dde.Error as error:
        sys.exit(f"webcam_vmc: {error}")


if __name__ == "__main__":
    main()
