# Type stubs of the package dde (the extension dde._dde and dde/__init__.py).
import os
from typing import Iterator, Literal, Optional, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, os.PathLike[str]]
_Param = Union[bool, int, float, str]

LANDMARK_COUNT: int  # 68
BLENDSHAPE_COUNT: int  # 52
BLENDSHAPE_NAMES: tuple[str, ...]  # ARKit's, in Face.blendshape_weights order

def blendshape_index(name: str) -> int:
    """The index of NAME in BLENDSHAPE_NAMES, or -1."""

class Error(Exception):
    """What went wrong in the tracker; `code` is the C API's error code (1-5)."""
    code: int

class InvalidArgumentError(Error, ValueError):
    """A bad image, time, option or name (code 1)."""

class GraphError(Error):
    """The graph file cannot be read or is not valid; the message lists every mistake (code 2)."""

class RunError(Error):
    """A node failed while opening or running; the tracker is closed (code 3)."""

class ClosedError(Error):
    """The tracker was closed (code 4)."""

class UsageError(Error):
    """track() on a graph without an AppSource, or iterating one that has it (code 5)."""

class Eye:
    @property
    def found(self) -> bool: ...
    @property
    def pupil(self) -> npt.NDArray[np.float32]:
        """(x, y) in image pixels, shape (2,)."""
    @property
    def yaw(self) -> float:
        """Radians in the head's frame, > 0 towards the subject's left."""
    @property
    def pitch(self) -> float:
        """Radians in the head's frame, > 0 up."""
    @property
    def opening(self) -> Optional[float]:
        """Lid distance over corner distance (~0.3 open, ~0.05 shut), None when unknown."""

class Face:
    @property
    def id(self) -> int: ...
    @property
    def user(self) -> int: ...
    @property
    def landmarks(self) -> npt.NDArray[np.float32]:
        """Shape (68, 2), image pixels."""
    @property
    def rotation(self) -> npt.NDArray[np.float64]:
        """Unit quaternion (w, x, y, z), model to OpenCV camera space."""
    @property
    def translation(self) -> npt.NDArray[np.float64]:
        """(x, y, z) in centimetres, camera space."""
    @property
    def focal(self) -> float: ...
    @property
    def blendshapes(self) -> dict[str, float]:
        """The 52 ARKit weights in [0, 1] by name."""
    @property
    def blendshape_weights(self) -> npt.NDArray[np.float32]:
        """Shape (52,), in BLENDSHAPE_NAMES order."""
    @property
    def confidence(self) -> float: ...
    @property
    def left_eye(self) -> Eye: ...
    @property
    def right_eye(self) -> Eye: ...
    @property
    def keyframe(self) -> bool: ...

class TrackedFrame:
    @property
    def index(self) -> int: ...
    @property
    def seconds(self) -> float: ...
    @property
    def faces(self) -> list[Face]: ...

class UserCalibration:
    @property
    def track(self) -> int: ...
    @property
    def user(self) -> int: ...
    @property
    def identity(self) -> npt.NDArray[np.float64]: ...
    @property
    def steps(self) -> int: ...
    @property
    def keyframes(self) -> int: ...

class Calibration:
    @property
    def focal(self) -> float: ...
    @property
    def focal_steps(self) -> int: ...
    @property
    def users(self) -> list[UserCalibration]: ...

class RunSummary:
    @property
    def frames(self) -> int: ...
    @property
    def seconds(self) -> float: ...
    @property
    def stopped(self) -> bool: ...
    @property
    def frames_per_second(self) -> float: ...

class Tracker:
    """A YAML graph run embedded: frames in through track(), results out (see help(dde.Tracker))."""
    def __init__(self, graph: Optional[_Path] = None, video: Optional[_Path] = None, **params: _Param) -> None: ...
    def track(self, frame: npt.NDArray[np.uint8], seconds: float) -> TrackedFrame: ...
    def __iter__(self) -> Tracker: ...
    def __next__(self) -> TrackedFrame: ...
    def calibration(self) -> Calibration: ...
    @property
    def takes_frames(self) -> bool: ...
    @property
    def frames_per_second(self) -> float: ...
    @property
    def closed(self) -> bool: ...
    @property
    def graph(self) -> str: ...
    @property
    def video(self) -> str: ...
    def close(self) -> None: ...
    def __enter__(self) -> Tracker: ...
    def __exit__(self, *exc_info: object) -> Literal[False]: ...

class VideoReader:
    """(frame, seconds) pairs of a video file, as the VideoFile node emits them."""
    def __init__(self, path: _Path, max_frames: int = 0, max_width: int = 0) -> None: ...
    def __iter__(self) -> VideoReader: ...
    def __next__(self) -> tuple[npt.NDArray[np.uint8], float]: ...
    @property
    def fps(self) -> float: ...
    @property
    def frame_count(self) -> int: ...
    @property
    def path(self) -> str: ...
    def close(self) -> None: ...
    def __enter__(self) -> VideoReader: ...
    def __exit__(self, *exc_info: object) -> Literal[False]: ...

def read_video(path: _Path, max_frames: Optional[int] = None, max_width: int = 0) -> VideoReader: ...
def track_video(path: _Path, graph: Optional[_Path] = None, **params: _Param) -> Iterator[TrackedFrame]: ...
def run(graph: _Path, **overrides: _Param) -> RunSummary: ...
