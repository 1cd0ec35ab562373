// Draws a frame's tracking result onto the camera image: per face the projected mesh
// wireframe (edges of camera-facing triangles, blended at half strength), the 68 landmarks,
// head axes at the nose tip (x: subject's left, red; y: down, green; forward out of the
// face, blue; 5 cm long) and the track id above the face; for the first face a bar chart of
// its 8 strongest ARKit blendshapes with names; the fps in the top-right corner.
//
// The mesh is the mean identity (FaceTrack carries no identity) posed with the track's
// rotation, translation and focal length; the principal point is the image centre, the same
// convention the tracker uses when it fits the pose.
#pragma once

#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "nodes/face_model/arkit.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/types/face_track.h"

namespace dde::visualization {

class OverlayDrawer {
 public:
  static constexpr int kBarCount = 8;

  // The model must outlive the drawer.
  explicit OverlayDrawer(const face::FaceModel& model);

  // Draws onto image (8-bit BGR). fps <= 0 draws no fps.
  void draw(cv::Mat& image, const tracking::FaceTracks& tracks, double fps) const;

  // The mesh vertices of a track projected into an image of this size (2 x V, pixels).
  Eigen::Matrix2Xf projectedMesh(const tracking::FaceTrack& track, cv::Size size) const;

 private:
  void drawWireframe(cv::Mat& image, const tracking::FaceTrack& track) const;
  void drawAxes(cv::Mat& image, const tracking::FaceTrack& track) const;
  void drawBlendshapeBars(cv::Mat& image, const tracking::FaceTrack& track) const;

  const face::FaceModel* model_;
  face::ArkitMapping arkit_;
  // Each mesh edge once, with the one or two triangles that share it (-1: none).
  struct Edge {
    int a, b;
    int triangles[2];
  };
  std::vector<Edge> edges_;
};

}  // namespace dde::visualization
