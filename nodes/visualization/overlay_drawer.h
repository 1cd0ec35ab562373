// Draws a frame's tracking result onto the camera image: per face the projected mesh
// wireframe (edges of camera-facing triangles, blended at half strength), the 68 landmarks,
// head axes at the nose tip (x: subject's left, red; y: down, green; forward out of the
// face, blue; 5 cm long) and the track id above the face; and a panel with the first face's
// 8 strongest ARKit blendshapes (names, bars, values) and the fps, scaled to the frame's size.
// The panel never covers a face: beside the frame (a strip on the right, a wider canvas), or
// inside it in a corner clear of every face's box (faceBox), shrunk to at most half its size
// to fit there, left out on a frame where no corner has room.
//
// The mesh is the mean identity (FaceTrack carries no identity) posed with the track's
// rotation, translation and focal length; the principal point is the image centre, the same
// convention the tracker uses when it fits the pose. Non-finite values are drawn as their
// neutral ones (nodes/types/finite_face.h).
#pragma once

#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "nodes/face_model/arkit.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/types/face_track.h"

namespace dde::visualization {

enum class PanelPlacement {
  Beside,  // a strip right of the frame: the canvas is wider (canvasSize)
  Away,    // inside the frame, in the corner (top-left, top-right, bottom-left, bottom-right) with most room beside the faces
};

class OverlayDrawer {
 public:
  static constexpr int kBarCount = 8;

  // The model must outlive the drawer.
  explicit OverlayDrawer(const face::FaceModel& model, PanelPlacement placement = PanelPlacement::Beside);

  // Draws onto IMAGE (8-bit BGR): the faces, then the panel. With the panel beside, IMAGE
  // becomes the wider canvas with the frame at its left. fps <= 0 draws no fps.
  void draw(cv::Mat& image, const tracking::FaceTracks& tracks, double fps) const;
  // The faces alone (wireframe, axes, landmarks, id), in place.
  void drawFaces(cv::Mat& image, const tracking::FaceTracks& tracks) const;

  // The canvas draw() makes of a frame of size FRAME.
  cv::Size canvasSize(cv::Size frame) const;
  // Where draw() puts the panel on the canvas for a frame of size FRAME with TRACKS; empty
  // where it is left out (Away, no corner clear of the faces).
  cv::Rect panelRect(cv::Size frame, const tracking::FaceTracks& tracks) const;
  // What the panel keeps clear of: the track's landmarks and mesh, with the id above, grown
  // by a tenth of its size.
  cv::Rect faceBox(const tracking::FaceTrack& track, cv::Size frame) const;

  // The mesh vertices of a track projected into an image of this size (2 x V, pixels).
  Eigen::Matrix2Xf projectedMesh(const tracking::FaceTrack& track, cv::Size size) const;

 private:
  void drawFace(cv::Mat& image, const tracking::FaceTrack& track) const;
  void drawWireframe(cv::Mat& image, const tracking::FaceTrack& track) const;
  void drawAxes(cv::Mat& image, const tracking::FaceTrack& track) const;
  void drawPanel(cv::Mat& image, cv::Rect panel, const tracking::FaceTrack* track, double fps) const;
  double panelScale(cv::Size frame) const;

  const face::FaceModel* model_;
  PanelPlacement placement_;
  face::ArkitMapping arkit_;
  // Each mesh edge once, with the one or two triangles that share it (-1: none).
  struct Edge {
    int a, b;
    int triangles[2];
  };
  std::vector<Edge> edges_;
};

}  // namespace dde::visualization
