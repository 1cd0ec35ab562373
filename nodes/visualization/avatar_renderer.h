// Renders a tracked face as a 3D avatar: the ICT face area with the mean identity, the
// track's expression (ARKit weights mapped back to the model's 53 shapes) and head rotation,
// lit and depth-tested (rasterizer.h), with ICT's two eyeballs in its eye openings, each
// turned about its centre by the track's gaze (FaceTrack::leftEye / rightEye; an eye whose
// pupil was not found looks straight ahead). The eyeballs are coloured per vertex by the
// angle from their cornea's axis: a black pupil, a brown iris with a darker rim, white sclera.
//
// The head is framed by a virtual camera (focal = 2 x image height, about 28° vertical field
// of view) at a fixed distance so the whole face area fits at any rotation, and rotated
// about its own centre: the track's translation (where the face is in the camera image) is
// deliberately ignored so the avatar stays centred. Without mirroring the avatar is shown as
// the camera sees the person (same orientation as the camera frame beside it); with
// `mirror` the image is flipped left-right, like a mirror, which is what a person in front
// of a webcam usually expects.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "nodes/face_model/arkit.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/types/face_track.h"
#include "nodes/visualization/rasterizer.h"

namespace dde::visualization {

class AvatarRenderer {
 public:
  // The model must outlive the renderer.
  explicit AvatarRenderer(const face::FaceModel& model);

  // The virtual camera and camera-space mesh for a track at an image size (no mirroring).
  struct View {
    face::Camera camera;
    Eigen::Matrix3Xf points;  // 3 x V, camera space, centimetres
    std::array<Eigen::Matrix3Xf, 2> eyes;  // eyeball vertices, camera space, face::EyeSide order
  };
  View view(const tracking::FaceTrack& track, cv::Size size) const;

  // Draws the avatar into rasterizer (cleared first to background). No track: background only.
  void render(const tracking::FaceTrack* track, Rasterizer& rasterizer,
              const cv::Vec3b& background) const;

  const face::FaceModel& model() const { return *model_; }

 private:
  const face::FaceModel* model_;
  face::ArkitMapping arkit_;
  Eigen::Vector3f centre_;  // of the neutral's bounding box, model space
  float radius_ = 0;        // largest distance of a neutral vertex from centre_
  Material material_;
  std::array<Eigen::Matrix3Xf, 2> eyeColours_;  // per eyeball vertex, BGR
};

// Per-vertex colours of an eyeball (3 x n, BGR 0-255) from each vertex's angle to its axis.
Eigen::Matrix3Xf eyeballColours(const face::Eyeball& eye);

}  // namespace dde::visualization
