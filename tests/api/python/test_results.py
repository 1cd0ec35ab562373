# What the dde module hands back: a real frame's face, read_video's frames and times,
# track_video, calibration, dde.run, the GIL released while tracking, and the docs help() shows.
import threading

import numpy as np
import pytest

import dde


def test_constants():
    assert dde.LANDMARK_COUNT == 68 and dde.BLENDSHAPE_COUNT == 52
    names = dde.BLENDSHAPE_NAMES
    assert isinstance(names, tuple) and len(names) == 52 and len(set(names)) == 52
    assert names[dde.blendshape_index("jawOpen")] == "jawOpen"
    assert dde.blendshape_index("noSuchShape") == -1


def test_read_video(clip, frames):
    reader = dde.read_video(clip, max_frames=3)
    assert 24 <= reader.fps <= 60 and reader.frame_count > 100
    got = list(reader)
    assert len(got) == 3 and list(reader) == []  # ended, and stays ended
    for k, (frame, seconds) in enumerate(got):
        assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
        assert seconds == k * (1.0 / reader.fps)
        np.testing.assert_array_equal(frame, frames[k][0])
    with dde.read_video(clip, max_width=320) as small:
        frame, _ = next(small)
        assert frame.shape[1] == 320
    assert list(small) == []  # closed by the with block


def test_a_real_frame(frames):
    with dde.Tracker() as t:
        for frame, seconds in frames[:5]:
            result = t.track(frame, seconds)
    height, width = frames[0][0].shape[:2]
    assert isinstance(result, dde.TrackedFrame)
    assert result.index == 4 and result.seconds == frames[4][1]
    assert len(result.faces) == 1
    face = result.faces[0]
    assert face.landmarks.dtype == np.float32 and face.landmarks.shape == (68, 2)
    assert (face.landmarks[:, 0] > 0).all() and (face.landmarks[:, 0] < width).all()
    assert (face.landmarks[:, 1] > 0).all() and (face.landmarks[:, 1] < height).all()
    assert list(face.blendshapes) == list(dde.BLENDSHAPE_NAMES)
    weights = face.blendshape_weights
    assert weights.dtype == np.float32 and weights.shape == (52,)
    assert ((weights >= 0) & (weights <= 1)).all()
    assert [face.blendshapes[n] for n in dde.BLENDSHAPE_NAMES] == weights.tolist()
    assert face.rotation.dtype == np.float64 and face.rotation.shape == (4,)
    assert abs(np.linalg.norm(face.rotation) - 1) < 1e-6
    assert face.translation.shape == (3,) and face.translation[2] > 0  # in front of the camera
    assert face.focal > 0 and 0 <= face.confidence <= 1 and face.id >= 0 and face.user >= 1
    for eye in (face.left_eye, face.right_eye):
        assert isinstance(eye.found, bool) and eye.pupil.shape == (2,)
        assert eye.opening is None or 0 <= eye.opening < 1
    # The subject's left eye (landmarks 42-47) is on the image's right.
    if face.left_eye.found and face.right_eye.found:
        assert face.left_eye.pupil[0] > face.right_eye.pupil[0]
    assert "Face(id=" in repr(face) and "TrackedFrame(index=4" in repr(result)


def test_track_video(clip, frames):
    results = list(dde.track_video(clip, **{"source.max_frames": 20}))
    assert [r.index for r in results] == list(range(20))
    assert [r.seconds for r in results] == [s for _, s in frames[:20]]
    assert all(len(r.faces) == 1 for r in results)


def test_pull_tracker_iterates_to_the_end(clip):
    with dde.Tracker(video=clip, source__max_frames=3) as t:
        assert len(list(t)) == 3
        assert list(t) == []  # StopIteration again, not an error
        assert t.frames_per_second > 0


def test_calibration(clip):
    with dde.Tracker(video=clip, source__max_frames=40, feedback_delay=4) as t:
        results = list(t)
        calibration = t.calibration()
    # With feedback_delay the calibration of frame k - 4 reaches frame k's AppSink: after 40
    # frames the focal length and the one user's identity have been adapted.
    assert isinstance(calibration, dde.Calibration)
    assert calibration.focal > 0 and calibration.focal_steps > 0
    assert len(calibration.users) == 1
    user = calibration.users[0]
    assert user.identity.dtype == np.float64 and user.identity.ndim == 1 and user.identity.size > 0
    assert user.steps > 0 and user.keyframes > 0
    assert (user.track, user.user) == (results[-1].faces[0].id, results[-1].faces[0].user)


def test_run(root, tmp_path, clip):
    summary = dde.run(root / "graphs" / "video.yaml", source__path=clip, source__max_frames=5,
                      record__path=str(tmp_path / "t.jsonl"), csv__path=str(tmp_path / "t.csv"),
                      overlay__path=str(tmp_path / "t.mp4"))
    assert isinstance(summary, dde.RunSummary)
    assert summary.frames == 5 and not summary.stopped and summary.seconds > 0
    assert len((tmp_path / "t.jsonl").read_text().splitlines()) == 5
    with pytest.raises(dde.GraphError):
        dde.run(root / "graphs" / "video.yaml", source__nope=1)
    with pytest.raises(dde.RunError, match="no_such.mp4"):
        dde.run(root / "graphs" / "video.yaml", source__path="no_such.mp4")


def test_gil_released_while_tracking(frames):
    # A Python thread tracks frames; this thread counts loop turns meanwhile. With the GIL
    # held through track() it would barely run (a few turns per frame).
    with dde.Tracker() as t:
        t.track(frames[0][0], frames[0][1])
        started, done = threading.Event(), threading.Event()

        def work():
            started.set()
            for frame, seconds in frames[1:6]:
                t.track(frame, seconds)
            done.set()

        worker = threading.Thread(target=work)
        worker.start()
        started.wait()
        turns = 0
        while not done.is_set():
            turns += 1
        worker.join()
    assert turns > 10000


def test_help_tells_the_truth():
    doc = dde.Tracker.__doc__
    assert "Tracker(graph=None, video=None, **params)" in doc and "AppSink" in doc
    assert dde.Tracker.track.__doc__.startswith("track(self, frame: numpy.ndarray, seconds: float) -> TrackedFrame")
    assert "without the GIL" in dde.read_video.__doc__
    assert dde.Tracker.__module__ == "dde"
