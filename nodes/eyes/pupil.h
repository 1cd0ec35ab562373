// The pupil (the iris centre) of one eye in a gray frame, from the six iBUG eye landmarks.
//
// Method. The eye is cut out and normalised: an affine warp turns the corner-to-corner line
// horizontal and scales the eye to kNormWidth pixels (upsampling the small faces of a webcam
// frame), over a crop of 1.5 x 0.9 eye widths around the eye. The eyelid polygon of the six
// landmarks (a little enlarged) is the mask. The iris is a dark disc of a known size (radius
// kIrisRadius eye widths: a human iris is ~11.7 mm across, the corner distance ~28-30 mm) in
// the brighter sclera: every candidate centre scores the mean brightness of a ring around the
// disc minus that of the disc, each counting only pixels inside the lid polygon, which is what
// takes out the lid bias: a lid that covers the top of the iris hides the top of the disc and
// of the ring alike, so the visible part still peaks at the true centre, where a centroid of
// dark pixels would slide away from the lid. Centres must lie inside the (enlarged) opening:
// allowed above it, a nearly shut eye put the centre on the dark lashes or lid crease. The
// best candidate is refined to sub-pixel precision by a parabola through its neighbours'
// scores and mapped back to the frame.
//
// Not found: an eye narrower than minWidthPixels, a nearly closed eye (mean lid distance below
// minOpening eye widths), an eye crop outside the frame, or no dark disc (contrast below
// minContrast gray levels).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace dde::eyes {

inline constexpr int kNormWidth = 32;          // eye width (corner to corner) in the crop, px
inline constexpr double kIrisRadius = 0.20;    // iris radius / eye width

struct PupilOptions {
  double minWidthPixels = 7;   // narrower eyes (in the frame) are not searched
  double minOpening = 0.12;    // (|p1 - p5| + |p2 - p4|) / 2 / width: below it the eye is closed
  double minContrast = 4;      // ring minus disc, gray levels
};

struct EyeObservation {
  bool found = false;
  Eigen::Vector2d pupil = Eigen::Vector2d::Zero();  // frame pixels
  double width = 0;       // corner distance, frame pixels
  double opening = 0;     // lid distance / width
  double contrast = 0;    // the winning score, gray levels
  // The pupil in the eye's frame: along the corner line from the corner midpoint (x, towards
  // the image's right) and across it (y, down), in eye widths.
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
};

// The six landmarks of one eye (2 x 6, iBUG order: 36-41 or 42-47, points 0 and 3 the
// corners, 1-2 upper lid, 4-5 lower lid) from the 68 (2 x 68).
Eigen::Matrix<double, 2, 6> eyeLandmarks(const Eigen::Matrix2Xd& landmarks, bool leftEye);

// The pupil of one eye. gray: CV_8UC1 frame; eye: the eye's six landmarks.
EyeObservation locatePupil(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye,
                           const PupilOptions& options = {});

}  // namespace dde::eyes
