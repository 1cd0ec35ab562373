// What the tracker's stage nodes pass each other about a face, beside the public FaceTrack:
// the user's identity, the shape vectors of this frame and the two before, and what track
// management remembers. TrackStart seeds it from the previous frame's TrackCheck output (a
// loop edge) with the frame's gray image, the regression and PostProcessing nodes set the
// shape, TrackCheck judges it; the stages after TrackStart read the image from here.
// Each stage copies the state it changes (packets are shared and never modified).
#pragma once

#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/face_model/arkit.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/types/shape_fit.h"
#include "nodes/types/face_track.h"
#include "nodes/types/shape_vector.h"

namespace dde::tracking {

struct TrackState {
  cv::Mat gray;                                              // the frame's gray levels (shared pixels)
  face::Camera camera;                                       // this frame's focal length and principal point
  int calibrationSteps = 0;                                  // adaptation steps behind the identity
  std::shared_ptr<const face::FaceModel> model;              // the evaluator's, kept while packets hold it
  std::shared_ptr<const face::LandmarkEvaluator> evaluator;  // B(u) of the user's identity
  std::optional<ShapeVector> previous, beforePrevious;       // the final P of the two frames before
  std::optional<fitting::ShapeFit> previousFit;              // Cpr2dRegression's warm start
  ShapeVector shape;                                         // this frame's P: regressed, then post-processed
  face::LandmarkBindings bindings;                           // the contour's vertices under the regressed P
  // Whether D is the DDE regression's (a new user shows as a spike in it) or a fit's residual,
  // which grows with the head's pose.
  bool regressedDisplacements = true;
  // Track management (TrackCheck):
  bool started = false;                    // past its first frame
  int doubtfulFrames = 0;                  // frames in a row below lost_confidence
  std::deque<double> displacementHistory;  // mean |D| / eye-corner distance per frame
  int spikeFrames = 0;                     // frames of a |D| spike so far
  double spikeBase = 0;                    // the median |D| before it
  bool newUser = false;                    // someone else sat down: TrackStart starts a new user next frame
};

// The face's state; throws, naming the face, when it comes from no TrackStart.
inline const TrackState& stateOf(const FaceTrack& face) {
  if (!face.state || !face.state->evaluator)
    throw std::invalid_argument("face " + std::to_string(face.id) +
                                " has no tracker state: the tracker's stages start with a TrackStart node");
  return *face.state;
}

// The face's state, for a stage to change: a copy of what it received.
inline std::shared_ptr<TrackState> editState(const FaceTrack& face) { return std::make_shared<TrackState>(stateOf(face)); }

// What a stage remembers per track (an Entry with a `user` field), for this frame's faces: a
// track's entry while the same user is on it, fresh(user) for a new track or a new user; the
// tracks that ended are forgotten.
template <class Entry, class Fresh>
std::map<int, Entry> keptPerUser(std::map<int, Entry>& known, const std::vector<FaceTrack>& faces, Fresh fresh) {
  std::map<int, Entry> kept;
  for (const FaceTrack& face : faces) {
    auto found = known.find(face.id);
    const bool same = found != known.end() && found->second.user == face.user;
    kept.emplace(face.id, same ? std::move(found->second) : fresh(face.user));
  }
  return kept;
}

// The median of a history the tracker keeps (the upper of the middle two for an even count).
inline double historyMedian(std::deque<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Sets the shape vector's pose and ARKit weights on the public face (landmarks stay as they are).
inline void publishShape(FaceTrack& face, const ShapeVector& shape, const face::ArkitMapping& arkit) {
  face.rotation = shape.pose.rotation;
  face.translation = shape.pose.translation;
  face.blendshapes = arkit.toArkit(shape.expression);
}

}  // namespace dde::tracking
