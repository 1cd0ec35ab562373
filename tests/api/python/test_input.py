# Bad input to the dde module: each case raises the exception it documents, naming what was
# expected, and the tracker keeps working after it. Also the ways a frame may be laid out
# (crops with a row stride, BGRA, gray, read-only) and the parameters' formatting.
import itertools
import re

import numpy as np
import pytest

import dde


@pytest.fixture(scope="module")
def tracker():
    with dde.Tracker(feedback_delay=4) as t:
        yield t


_clock = itertools.count(1)


def next_time():
    """Increasing times for the module's shared tracker."""
    return next(_clock) * 0.04


def test_exception_hierarchy():
    for cls in (dde.InvalidArgumentError, dde.GraphError, dde.RunError, dde.ClosedError, dde.UsageError):
        assert issubclass(cls, dde.Error)
    assert issubclass(dde.Error, Exception)
    assert issubclass(dde.InvalidArgumentError, ValueError)
    assert dde.Error.__module__ == "dde" and dde.GraphError.__name__ == "GraphError"


@pytest.mark.parametrize(
    "make, error, words",
    [
        (lambda f: f.astype(np.float32), TypeError, "dtype uint8, got float32"),
        (lambda f: f.astype(np.uint16), TypeError, "dtype uint8, got uint16"),
        (lambda f: f.tolist(), TypeError, "numpy.ndarray of uint8"),
        (lambda f: f[:, :, :2].copy(), dde.InvalidArgumentError, "channels, got an HxWx2"),
        (lambda f: f[:, :, 0].copy()[..., None, None], dde.InvalidArgumentError, "got a 4-D array"),
        (lambda f: f[0, :, 0].copy(), dde.InvalidArgumentError, "got a 1-D array"),
        (lambda f: f[:, ::2], dde.InvalidArgumentError, "contiguous"),
        (lambda f: f[::-1], dde.InvalidArgumentError, "contiguous"),
        (lambda f: np.asfortranarray(f), dde.InvalidArgumentError, "contiguous"),
        (lambda f: f[:, :, ::-1], dde.InvalidArgumentError, "contiguous"),
        (lambda f: np.zeros((0, 0, 3), np.uint8), dde.InvalidArgumentError, "empty 0x0"),
        (lambda f: np.zeros((480, 0), np.uint8), dde.InvalidArgumentError, "empty 480x0"),
    ],
    ids=["float32", "uint16", "list", "2-channels", "4-D", "1-D", "every-2nd-column", "rows-reversed",
         "fortran-order", "channels-reversed", "empty-0x0", "empty-480x0"],
)
def test_bad_frame(tracker, frames, make, error, words):
    bad = make(frames[0][0])
    with pytest.raises(error, match=re.escape(words)):
        tracker.track(bad, next_time())
    # The tracker is still usable.
    assert tracker.track(frames[0][0], next_time()).index >= 0


def test_invalid_argument_has_code(tracker, frames):
    with pytest.raises(dde.InvalidArgumentError) as caught:
        tracker.track(frames[0][0][:, ::2], next_time())
    assert caught.value.code == 1


def test_time_must_increase(tracker, frames):
    t = next_time()
    tracker.track(frames[1][0], t)
    with pytest.raises(dde.InvalidArgumentError, match="increase"):
        tracker.track(frames[1][0], t)
    with pytest.raises(dde.InvalidArgumentError, match="finite"):
        tracker.track(frames[1][0], float("nan"))
    with pytest.raises(TypeError):
        tracker.track(frames[1][0], "1.0")


def test_closed_tracker(frames):
    t = dde.Tracker()
    assert not t.closed and t.takes_frames
    t.track(frames[0][0], frames[0][1])
    t.close()
    t.close()  # idempotent
    assert t.closed
    with pytest.raises(dde.ClosedError, match="closed") as caught:
        t.track(frames[1][0], frames[1][1])
    assert caught.value.code == 4
    with pytest.raises(dde.ClosedError):
        next(t)
    assert isinstance(t.calibration(), dde.Calibration)  # still readable after close()
    assert "closed" in repr(t)


def test_context_manager_closes(frames):
    with dde.Tracker() as t:
        t.track(frames[0][0], 0.0)
    assert t.closed


def test_graph_without_app_nodes(root):
    # graphs/example.yaml counts numbers: no AppSink for results to leave through.
    with pytest.raises(dde.GraphError, match="0 AppSink") as caught:
        dde.Tracker(graph=root / "graphs" / "example.yaml")
    assert caught.value.code == 2


def test_missing_graph_file():
    with pytest.raises(dde.GraphError, match="no_such_graph.yaml"):
        dde.Tracker(graph="no_such_graph.yaml")


def test_bad_parameters():
    with pytest.raises(dde.GraphError, match="has no parameter 'nope'"):
        dde.Tracker(smooth__nope=1)
    with pytest.raises(dde.GraphError, match="no node named 'nobody'"):
        dde.Tracker(**{"nobody.size": 3})
    with pytest.raises(dde.GraphError, match="search_focal"):  # an int where a bool is declared
        dde.Tracker(adapt__search_focal=1)
    with pytest.raises(dde.GraphError, match="max_in_flight"):
        dde.Tracker(max_in_flight=0)
    with pytest.raises(TypeError, match="parameter smooth__beta: expected a bool, int, float or str, got list"):
        dde.Tracker(smooth__beta=[0.1])
    with pytest.raises(TypeError, match="graph"):
        dde.Tracker(graph=3)


def test_usage_errors(clip, frames):
    with dde.Tracker(video=clip, **{"source.max_frames": 2}) as pull:
        assert not pull.takes_frames
        with pytest.raises(dde.UsageError, match="no AppSource") as caught:
            pull.track(frames[0][0], 0.0)
        assert caught.value.code == 5
    with dde.Tracker() as push:
        with pytest.raises(dde.UsageError, match="takes its frames from track"):
            next(push)


def test_video_errors(root):
    with pytest.raises(FileNotFoundError, match="no_such.mp4"):
        dde.read_video("no_such.mp4")
    with pytest.raises(dde.InvalidArgumentError, match="cannot be decoded"):
        dde.read_video(root / "README.md")
    with pytest.raises(dde.RunError, match="no_such.mp4"):
        dde.Tracker(video="no_such.mp4")
    with pytest.raises(dde.GraphError, match="VideoFile .* has no parameter 'loop'"):
        dde.Tracker(video=root / "README.md", source__loop=2)


def _same(a, b):
    assert a.index == b.index and a.seconds == b.seconds and len(a.faces) == len(b.faces)
    for fa, fb in zip(a.faces, b.faces):
        for name in ("landmarks", "rotation", "translation", "blendshape_weights"):
            np.testing.assert_array_equal(getattr(fa, name), getattr(fb, name), err_msg=name)
        assert (fa.id, fa.user, fa.focal, fa.confidence, fa.keyframe) == (fb.id, fb.user, fb.focal, fb.confidence, fb.keyframe)


def test_layouts_give_the_same_result(frames):
    # One tracker per layout, the same pixels: a crop read in place with its row stride, its
    # contiguous copy, and BGRA with junk in alpha; read-only arrays are read too.
    count = 6
    crops = [f[10:290, 20:380] for f, _ in frames[:count]]
    assert not crops[0].flags.c_contiguous
    layouts = {
        "crop": crops,
        "copy": [np.ascontiguousarray(c) for c in crops],
        "bgra": [np.dstack([c, np.full(c.shape[:2], 7, np.uint8)]) for c in crops],
        "readonly": [np.ascontiguousarray(c) for c in crops],
    }
    for c in layouts["readonly"]:
        c.flags.writeable = False
    results = {}
    for name, images in layouts.items():
        with dde.Tracker(feedback_delay=4) as t:
            results[name] = [t.track(image, s) for image, (_, s) in zip(images, frames)]
    for name in ("copy", "bgra", "readonly"):
        for a, b in zip(results["crop"], results[name]):
            _same(a, b)


def test_gray_frames(frames):
    gray = (frames[0][0].astype(np.uint16).sum(axis=2) // 3).astype(np.uint8)
    with dde.Tracker() as t:
        assert t.track(gray, 0.0).index == 0
        assert t.track(gray[..., None], 0.04).index == 1  # HxWx1


def test_parameter_values_are_formatted(frames):
    # bool -> true/false, float via repr, "__" -> "."; each reaches the graph (an invalid
    # value would raise GraphError).
    with dde.Tracker(adapt__search_focal=False, **{"smooth.beta": 0.25}, max_in_flight=np.int64(2)) as t:
        assert t.track(frames[0][0], 0.0).index == 0
