# webcam.yaml: live tracking from a V4L2 webcam (/dev/video0), recorded as JSON lines,
# streamed to a VTuber app over the VMC protocol (VSeeFace, VNyan, ... listening on
# 127.0.0.1:39539) and shown with the overlay in a preview window. Stop by closing the window,
# Esc in it or Ctrl-C; unplugging the camera pauses tracking until it is back. Without a
# screen ($DISPLAY unset) the preview shows nothing and the rest runs.
#
#   build/dde run graphs/webcam.yaml
#   build/dde run graphs/webcam.yaml --set camera.device=/dev/video2 --set vmc.port=39540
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
  - {name: record, type: JsonlRecorder, params: {path: out/webcam.jsonl}}
  - {name: vmc, type: VmcSender, params: {host: 127.0.0.1, port: 39539}}
  - {name: overlay, type: Overlay}                              # the tracking drawn beside the frame
  - {name: preview, type: Preview, params: {title: dde webcam}} # close it or press Esc to stop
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
  - smooth.TRACKS -> record.TRACKS
  - smooth.TRACKS -> vmc.TRACKS
  - camera.FRAME -> overlay.FRAME
  - smooth.TRACKS -> overlay.TRACKS
  - overlay.FRAME -> preview.FRAME
