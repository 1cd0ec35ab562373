// The JSON-lines recording format: one object per frame, one line each.
//
//   {"frame": 12, "time": 0.48, "faces": [{"id": 0, "user": 0, "landmarks": [[x, y], ... 68],
//    "rotation": [w, x, y, z], "translation": [x, y, z], "focal": 612.5,
//    "blendshapes": {"eyeBlinkLeft": 0.02, ... 52 ARKit names}, "keyframe": false}]}
//
// "faces" is empty on frames where no face is tracked. "id" is the track's, "user" the identity's
// it is adapted for: a track whose person changes (Fig. 8) keeps its id and gets a new user.
#pragma once

#include <string>

#include "nodes/tracking/face_track.h"

namespace dde::recording {

// One frame as a JSON object on one line (no newline at the end). Numbers are written in
// their shortest round-trip form; NaN and infinities become null.
std::string toJsonLine(const tracking::FaceTracks& tracks);

}  // namespace dde::recording
