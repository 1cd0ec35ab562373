# webcam_vmc.yaml: graphs/webcam.yaml for examples/python/webcam_vmc.py: the webcam tracked
# and streamed over VMC inside the graph, with an AppSink handing every frame's faces to the
# Python program (graphs/webcam.yaml has none: a Tracker needs exactly one). No preview
# window and no recording; add them as in graphs/webcam.yaml.
max_in_flight: 2                # live input: keep latency low rather than queue frames
nodes:
  - {name: camera, type: V4L2Capture, params: {device: /dev/video0, width: 640, height: 480, fps: 30}}
  - {name: detect, type: FaceDetection, params: {max_faces: 1}}
  - {name: start, type: TrackStart, params: {max_faces: 1}}
  - {name: regress, type: DdeRegression}
  - {name: post, type: PostProcessing}
  - {name: check, type: TrackCheck}
  - {name: eyes, type: EyeReading}
  - {name: select, type: FrameSelection}
  - {name: adapt, type: DemAdaptation, async: true}
  - {name: smooth, type: OneEuroFilter}
  - {name: vmc, type: VmcSender, params: {host: 127.0.0.1, port: 39539}}
  - {name: sink, type: AppSink}
edges:
  - camera.FRAME -> detect.FRAME
  - camera.FRAME -> start.FRAME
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
  - smooth.TRACKS -> vmc.TRACKS
  - smooth.TRACKS -> sink.TRACKS
  - back: adapt.CALIBRATION -> sink.CALIBRATION
