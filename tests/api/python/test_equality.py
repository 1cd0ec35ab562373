# The same frames give the same results whichever way they go in (issue #30's target), with
# feedback_delay=4 so that the asynchronous adaptation's results arrive at fixed frames:
# frames decoded by dde.read_video and handed to Tracker.track(), the file tracked inside the
# graph by dde.track_video, dde.run on graphs/video.yaml and `dde run` itself. The records
# (tests/api/embedded_recorded.yaml: graphs/embedded.yaml plus video.yaml's JSON lines
# recorder) are compared byte for byte, the Python results array for array.
import os
import subprocess

import numpy as np
import pytest

import dde

COUNT = 30
DELAY = 4


def same_results(a, b):
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert (ra.index, ra.seconds, len(ra.faces)) == (rb.index, rb.seconds, len(rb.faces))
        for fa, fb in zip(ra.faces, rb.faces):
            for name in ("landmarks", "rotation", "translation", "blendshape_weights"):
                np.testing.assert_array_equal(getattr(fa, name), getattr(fb, name), err_msg=f"frame {ra.index} {name}")
            assert fa.blendshapes == fb.blendshapes
            for attr in ("id", "user", "focal", "confidence", "keyframe"):
                assert getattr(fa, attr) == getattr(fb, attr), f"frame {ra.index} {attr}"
            for ea, eb in ((fa.left_eye, fb.left_eye), (fa.right_eye, fb.right_eye)):
                assert (ea.found, ea.yaw, ea.pitch, ea.opening) == (eb.found, eb.yaw, eb.pitch, eb.opening)
                np.testing.assert_array_equal(ea.pupil, eb.pupil)


@pytest.fixture(scope="module")
def runs(root, clip, frames, tmp_path_factory):
    """The records and results of the four ways, keyed by way."""
    out = tmp_path_factory.mktemp("equality")
    graph = root / "tests" / "api" / "embedded_recorded.yaml"
    records, results = {}, {}

    records["track"] = out / "track.jsonl"
    with dde.Tracker(graph=graph, record__path=str(records["track"]), feedback_delay=DELAY) as t:
        results["track"] = [t.track(frame, seconds) for frame, seconds in frames[:COUNT]]

    records["track_video"] = out / "track_video.jsonl"
    results["track_video"] = list(dde.track_video(clip, graph=graph, record__path=str(records["track_video"]),
                                                  source__max_frames=COUNT, feedback_delay=DELAY))

    video_graph_params = {"source.path": clip, "source.max_frames": COUNT, "feedback_delay": DELAY,
                          "csv.path": str(out / "run.csv"), "overlay.path": str(out / "run.mp4")}
    records["run"] = out / "run.jsonl"
    dde.run(root / "graphs" / "video.yaml", **video_graph_params, **{"record.path": str(records["run"])})

    cli = os.environ.get("DDE_CLI") or str(root / "build" / "dde")
    if os.path.isfile(cli):
        records["dde run"] = out / "cli.jsonl"
        params = dict(video_graph_params, **{"record.path": str(records["dde run"])})
        command = [cli, "run", str(root / "graphs" / "video.yaml")]
        for key, value in params.items():
            command += ["--set", f"{key}={value}"]
        subprocess.run(command, check=True, cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=120)
    return records, results


def test_python_track_equals_track_video(runs):
    _, results = runs
    assert len(results["track"]) == COUNT and all(len(r.faces) == 1 for r in results["track"])
    same_results(results["track"], results["track_video"])


@pytest.mark.parametrize("way", ["track_video", "run", "dde run"])
def test_records_are_byte_identical(runs, way):
    records, _ = runs
    if way not in records:
        pytest.skip("the dde program is not built (set DDE_CLI)")
    expected = records["track"].read_bytes()
    assert expected.count(b"\n") == COUNT
    assert records[way].read_bytes() == expected, f"{way}'s records differ from Tracker.track()'s"
