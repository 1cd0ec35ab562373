# embedded.yaml: the main job's tracker for programs (include/dde/tracker.h, the Python
# module dde): the frames a program hands to Tracker::track() enter at `source` (AppSource),
# each frame's faces leave at `sink` (AppSink), with adaptation's latest calibration. The
# nodes in between are graphs/video.yaml's; add recorders or a VMC sender as in any graph:
#
#   - {name: record, type: JsonlRecorder, params: {path: out/tracks.jsonl}}
#   - smooth.TRACKS -> record.TRACKS
#
# With TrackerOptions::video (Python: dde.track_video) `source` becomes a VideoFile.
max_in_flight: 4
nodes:
  - {name: source, type: AppSource}
  - {name: detect, type: FaceDetection, params: {max_faces: 1}}
  - {name: start, type: TrackStart, params: {max_faces: 1}}
  - {name: regress, type: DdeRegression}
  - {name: post, type: PostProcessing}
  - {name: check, type: TrackCheck}
  - {name: eyes, type: EyeReading}
  - {name: select, type: FrameSelection}
  - {name: adapt, type: DemAdaptation, async: true}
  - {name: smooth, type: OneEuroFilter}
  - {name: sink, type: AppSink}
edges:
  - source.FRAME -> detect.FRAME
  - source.FRAME -> start.FRAME
  - detect.FACES -> start.FACES
  - loop: check.TRACKS -> start.PREVIOUS
  - back: adapt.CALIBRATION -> start.CALIBRATION
  - start.TRACKS -> regress.TRACKS
  - regress.TRACKS -> post.TRACKS
  - post.TRACKS -> check.TRACKS
  - loop: check.SEARCH -> detect.SEARCH
  - check.TRACKS -> eyes.TRACKS
  - eyes.TRACKS -> select.TRACKS
  - select.KEYFRAMES -> adapt.KEYFRAMES
  - back: adapt.CALIBRATION -> select.CALIBRATION
  - select.TRACKS -> smooth.TRACKS
  - smooth.TRACKS -> sink.TRACKS
  - back: adapt.CALIBRATION -> sink.CALIBRATION
