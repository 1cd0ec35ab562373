// The tracker's result per frame: every tracked face with its 2D landmarks, head pose,
// camera focal length and ARKit blendshape weights. What flows between the tracker's stage
// nodes (TrackStart -> regression -> PostProcessing -> TrackCheck -> EyeReading ->
// FrameSelection) and what recorders, visualisation and streaming nodes consume, so the output
// of any stage can be recorded, drawn or smoothed.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "framework/packet.h"
#include "nodes/face_model/arkit.h"

namespace dde::tracking {

struct TrackState;  // the stages' own state of a face (track_state.h); outputs ignore it

inline constexpr int kLandmarkCount = 68;
using Landmarks2d = Eigen::Matrix<double, kLandmarkCount, 2>;  // row k = (x, y) pixels

// One eye's gaze: where its pupil was found in the image and the eyeball's rotation relative
// to the head. Yaw and pitch are in the head's (model) frame: yaw > 0 turns the eye towards
// the subject's left (model +x), pitch > 0 turns it up (model −y); (0, 0) looks straight out
// of the face. `found` is false when no pupil was located (a closed eye, a face too small):
// the angles are then 0.
struct EyeGaze {
  bool found = false;
  Eigen::Vector2d pupil = Eigen::Vector2d::Zero();  // image pixels
  double yaw = 0;                                    // radians
  double pitch = 0;                                  // radians
  // The lid opening read from the eye's pixels (nodes/eyes/eyelid.h): the mean distance of
  // the lids over the corner distance (~0.3 open, ~0.05 shut); none without an eyelid model
  // or where the eye is too small or outside the frame.
  std::optional<double> opening;
};

struct FaceTrack {
  int id = 0;                        // stable while the same person stays tracked
  std::uint64_t user = 0;            // whose identity: changes when a new user is detected
  Landmarks2d landmarks = Landmarks2d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // model → camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();          // centimetres, camera space
  double focal = 0;                  // pixels
  std::array<double, face::kArkitCount> blendshapes{};  // order of face::arkitNames()
  bool keyframe = false;             // chosen as a representative frame for adaptation
  // How sure the tracker is that this is a face, in [0, 1]: the face check's P(face) of the
  // crop the landmarks place (nodes/appearance/face_appearance.h). 0.5 is as likely a face as
  // a track's crop once it lost its face (background, a hand over it, slid off); real faces
  // read above 0.95 nine times in ten. A track below TrackCheck's lost_confidence for
  // lost_frames frames in a row ends.
  double confidence = 0;
  EyeGaze leftEye, rightEye;         // the subject's left (landmarks 42-47) and right (36-41) eye
  std::shared_ptr<const TrackState> state;  // set by the tracker's stages for the next one
};

struct FaceTracks {
  std::int64_t frame = 0;  // the source's frame index
  double seconds = 0;      // the frame's presentation time
  std::vector<FaceTrack> faces;  // empty when no face is tracked
};

}  // namespace dde::tracking

DDE_PACKET_TYPE(dde::tracking::FaceTracks, "FaceTracks");
