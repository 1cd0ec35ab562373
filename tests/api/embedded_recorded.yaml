# graphs/embedded.yaml with graphs/video.yaml's JSON lines recorder, so tests/api compare the
# records of frames handed in with what dde run writes from the file.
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
  - {name: record, type: JsonlRecorder, params: {path: out/tracks.jsonl}}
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
  - smooth.TRACKS -> record.TRACKS
  - back: adapt.CALIBRATION -> sink.CALIBRATION
