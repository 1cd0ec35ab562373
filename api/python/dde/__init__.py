"""dde: real-time single-camera 3D face tracking (DDE, Cao et al. 2014) on NumPy frames.

The same YAML graphs `dde run` runs, embedded: frames go in through the graph's AppSource,
each frame's faces (68 landmarks, head pose, the 52 ARKit blendshape weights, eyes) come
back from its AppSink; recorders, a VMC sender and adaptation inside the graph run unchanged.

    import dde
    with dde.Tracker() as tracker:                      # graphs/embedded.yaml
        for frame, seconds in dde.read_video("clip.mp4"):
            result = tracker.track(frame, seconds)      # frame: HxWx3 uint8 BGR
            for face in result.faces:
                print(result.index, face.blendshapes["jawOpen"], face.landmarks.shape)

    for result in dde.track_video("clip.mp4", feedback_delay=4):   # decoding inside the graph
        ...

    dde.run("graphs/video.yaml", source__max_frames=100)            # as `dde run`

Parameters are `dde run --set` overrides: **{"smooth.beta": 0.1}, smooth__beta=0.1 ("__"
stands for ".") or a graph key (feedback_delay=4, max_in_flight=2).

Errors: dde.Error, with GraphError, RunError, ClosedError, UsageError and
InvalidArgumentError (also a ValueError) below it; a frame that is not a uint8 array raises
TypeError.
"""

from ._dde import (
    BLENDSHAPE_COUNT,
    BLENDSHAPE_NAMES,
    LANDMARK_COUNT,
    Calibration,
    ClosedError,
    Error,
    Eye,
    Face,
    GraphError,
    InvalidArgumentError,
    RunError,
    RunSummary,
    TrackedFrame,
    Tracker,
    UsageError,
    UserCalibration,
    VideoReader,
    blendshape_index,
    run,
)

__all__ = [
    "BLENDSHAPE_COUNT",
    "BLENDSHAPE_NAMES",
    "LANDMARK_COUNT",
    "Calibration",
    "ClosedError",
    "Error",
    "Eye",
    "Face",
    "GraphError",
    "InvalidArgumentError",
    "RunError",
    "RunSummary",
    "TrackedFrame",
    "Tracker",
    "UsageError",
    "UserCalibration",
    "VideoReader",
    "blendshape_index",
    "read_video",
    "run",
    "track_video",
]

# help() and repr() name the classes after the package users import, not the extension.
for _name in ("Calibration", "Eye", "Face", "RunSummary", "TrackedFrame", "Tracker", "UserCalibration", "VideoReader"):
    globals()[_name].__module__ = __name__
run.__module__ = blendshape_index.__module__ = __name__
del _name


def read_video(path, max_frames=None, max_width=0):
    """read_video(path, max_frames=None, max_width=0) -> VideoReader

    The frames of a video file as (frame, seconds): frame an HxWx3 uint8 BGR array, seconds
    the frame's position over the file's frame rate. They are exactly the frames and times a
    graph's VideoFile node with the same path, max_frames and max_width emits, so tracking
    them with Tracker.track() gives what track_video() and `dde run` give. Decoded by OpenCV's
    FFmpeg backend, without the GIL.

    max_frames: stop after this many frames (None or 0: all). max_width: scale frames down to
    this width (0: keep the size). Raises FileNotFoundError for a missing file,
    InvalidArgumentError for one that does not decode. ${DDE_DATA_DIR} in a path is not
    expanded here (graph files do that): use os.path.expandvars.
    """
    return VideoReader(path, max_frames=max_frames or 0, max_width=max_width)


def track_video(path, graph=None, **params):
    """track_video(path, graph=None, **params) -> Iterator[TrackedFrame]

    Tracks a video file inside the graph (its AppSource becomes a VideoFile reading PATH, so
    decoding runs in the graph's threads too) and yields each frame's TrackedFrame in order.
    PARAMS are Tracker's: e.g. **{"source.max_frames": 20} (the VideoFile node keeps the
    AppSource's name, `source` in graphs/embedded.yaml), feedback_delay=4. The tracker is
    made (and the graph checked) at the call; it is closed when the generator ends or is
    closed.
    """
    tracker = Tracker(graph=graph, video=path, **params)

    def results():
        with tracker:
            yield from tracker

    return results()
