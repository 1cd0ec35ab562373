// Smoothing of the tracked faces without lag where they move: the One Euro filter (Casiez,
// Roussel and Vogel, CHI 2012), an exponential low-pass whose cutoff rises with the speed, so a
// still face is held steady and a moving one followed at once.
//   alpha(f, dt) = 1 / (1 + 1 / (2 pi f dt));   cutoff f = min_cutoff + beta * |speed|,
// the speed itself low-passed at derivative_cutoff.
// Each landmark has its own cutoff, set by its speed in eye-corner distances per second (so the
// settings mean the same for a face near or far, and a mouth that opens is not held back by a
// still head), and is first moved on by its smoothed velocity (low-passed at
// derivative_cutoff), so a face in steady motion is not trailed. The head pose (rotation
// slerped, translation) takes the alpha of the landmarks' mean speed. Blendshapes and eye
// angles are filtered each on its own with their own settings: a blink is fast and must pass.
// The defaults were chosen on the sample clips (README: jitter, lag and distance to dlib).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>

#include "nodes/types/face_track.h"

namespace dde::smoothing {

struct OneEuroSettings {
  double minCutoff = 1.0;         // Hz: the cutoff of a still signal (lower: steadier, more lag)
  double beta = 0.0;              // cutoff added per unit of speed (higher: less lag in motion)
  double derivativeCutoff = 1.0;  // Hz: the low-pass of the speed
};

// The exponential smoothing factor of a first-order low-pass at `cutoff` Hz over `dt` seconds.
double smoothingFactor(double cutoff, double dt);

// A One Euro filter of a vector, each element with its own speed and cutoff.
class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroSettings settings = {}) : settings_(settings) {}
  // The filtered value at `dt` seconds after the previous one (the value itself at the first).
  Eigen::VectorXd filter(const Eigen::VectorXd& value, double dt);

 private:
  OneEuroSettings settings_;
  Eigen::VectorXd value_, speed_;
};

struct FaceSmoothingOptions {
  OneEuroSettings landmarks{4.0, 4.0, 1.0};   // speed in eye-corner distances per second
  OneEuroSettings expression{2.0, 1.0, 1.0};  // blendshape weights and eye angles (radians) per second
  double restartGap = 0.5;                    // seconds without the face after which it starts afresh
};

// Smooths each tracked face (by track id) from frame to frame.
class FaceSmoother {
 public:
  explicit FaceSmoother(FaceSmoothingOptions options = {}) : options_(options) {}
  // The frame's faces smoothed; faces not in it are forgotten after restartGap.
  tracking::FaceTracks smooth(const tracking::FaceTracks& tracks);

 private:
  struct State {
    double seconds = 0;
    std::uint64_t user = 0;
    tracking::Landmarks2d landmarks;
    tracking::Landmarks2d velocity;  // of the smoothed landmarks, low-passed, px per second
    Eigen::VectorXd pointSpeed;  // each landmark's low-passed speed, eye distances per second
    Eigen::Quaterniond rotation;
    Eigen::Vector3d translation;
    OneEuroFilter expression;
  };
  FaceSmoothingOptions options_;
  std::map<int, State> faces_;
};

}  // namespace dde::smoothing
