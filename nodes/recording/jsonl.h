// The JSON-lines recording format: one object per frame, one line each.
//
//   {"frame": 12, "time": 0.48, "faces": [{"id": 0, "user": 1, "landmarks": [[x, y], ... 68],
//    "rotation": [w, x, y, z], "translation": [x, y, z], "focal": 612.5,
//    "blendshapes": {"eyeBlinkLeft": 0.02, ... 52 ARKit names}, "confidence": 0.99, "keyframe": false,
//    "leftEye": {"found": true, "pupil": [x, y], "yaw": 0.05, "pitch": -0.1, "opening": 0.31},
//    "rightEye": {"found": true, "pupil": [x, y], "yaw": 0.04, "pitch": -0.1, "opening": 0.29}}]}
//
// "faces" is empty on frames where no face is tracked. "id" is the track's, "user" the identity's
// it is adapted for (users count from 1): a track whose person changes (Fig. 8) keeps its id and gets a new user.
// "confidence" is how sure the tracker is that it is a face, in [0, 1] (FaceTrack::confidence).
// "leftEye" and "rightEye" are the subject's eyes (tracking::EyeGaze): the pupil in image
// pixels, yaw and pitch in radians relative to the head (yaw > 0 towards the subject's left,
// pitch > 0 up); with "found": false no pupil was located and the numbers are 0. "opening"
// is the lid opening read from the eye's pixels (EyeGaze::opening), null where not measured.
// A face whose values could not all be read on the frame (nodes/types/finite_face.h) ends with
// "held": the names of what holds its last value or the neutral one, e.g.
//   ..., "rightEye": {...}, "held": ["eyeBlinkLeft", "leftEye"]}
// (a name of a weight, or "landmarks", "rotation", "translation", "focal", "confidence",
// "leftEye", "rightEye"); faces with nothing held have no "held".
#pragma once

#include <string>
#include <vector>

#include "nodes/types/face_track.h"
#include "nodes/types/finite_face.h"

namespace dde::recording {

// One frame as a JSON object on one line (no newline at the end). Numbers are written in
// their shortest round-trip form; NaN and infinities become null (JsonlRecorder replaces them
// first: finite_face.h). HELD, when not empty, has one entry per face: its "held" names.
std::string toJsonLine(const tracking::FaceTracks& tracks, const std::vector<tracking::HeldValues>& held = {});

}  // namespace dde::recording
