// What the outputs send never holds a non-finite number (issue 31): a value that could not be
// read on a frame (NaN, an infinity) holds the track's last finite value, or falls back to
// the neutral one where the track has none yet: 0 for a blendshape weight, the focal length,
// a landmark or the translation; the identity rotation; confidence 0 (never held). An eye
// with a non-finite pupil, yaw or pitch is not found (rest, as the outputs send an eye whose
// pupil was not found); a non-finite opening is not measured.
//
//   FiniteFaces finite;                         // one per output node: it remembers per track
//   FaceTracks safe = tracks;
//   std::vector<HeldValues> held = finite.apply(safe);   // what was replaced, per face
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "nodes/types/face_track.h"

namespace dde::tracking {

// The names of what was replaced on one face: ARKit names for weights, else "landmarks",
// "rotation", "translation", "focal", "confidence", "leftEye", "rightEye".
using HeldValues = std::vector<std::string>;

class FiniteFaces {
 public:
  // Replaces every non-finite number of every face in TRACKS (and a non-finite time by the
  // last finite one, else 0); tracks no longer in TRACKS are forgotten. One entry per face.
  std::vector<HeldValues> apply(FaceTracks& tracks);

  // Faces with something replaced so far, and the names replaced (for a warning at close).
  std::int64_t facesHeld() const { return facesHeld_; }
  std::string heldSummary() const;

 private:
  HeldValues replace(FaceTrack& face);

  std::map<int, FaceTrack> last_;  // by track id: the last value sent, all finite
  double lastSeconds_ = 0;
  std::int64_t facesHeld_ = 0;
  std::map<std::string, std::int64_t> counts_;
};

}  // namespace dde::tracking
