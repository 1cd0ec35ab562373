// What flows between the tracker and the asynchronous DEM adaptation node (paper Fig. 2):
// representative frames one way, the latest calibration (Q, u) back over a back edge.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "framework/packet.h"
#include "nodes/types/shape_fit.h"

namespace dde::adaptation {

struct Calibration {
  Eigen::VectorXd identity;  // u
  double focal = 0;          // f, pixels
  int steps = 0;             // adaptation steps that produced it (0: the initial guess)
};

// One representative frame of one user, as tracked under the calibration it names.
struct KeyframeSample {
  int track = 0;               // the tracker's track id (stable on screen)
  std::uint64_t user = 0;      // who is tracked: a new user on the same track gets a new number
  std::int64_t frame = 0;
  double focal = 0;            // the focal length the shape was tracked with
  fitting::Observation image;  // the tracked 2D landmarks and the principal point
  fitting::ShapeFit shape;     // (e, R, t, D) and the vertex choice
};

struct Keyframes {
  std::vector<KeyframeSample> samples;
};

struct UserCalibration {
  int track = 0;
  std::uint64_t user = 0;
  Calibration calibration;                     // u (and f, equal to Calibrations::focal)
  std::vector<Eigen::VectorXd> keyframeVectors;  // V = (R, e) of its re-fitted keyframes
};

// The latest calibration of every user adaptation has seen; the focal length is shared by
// all users of one camera.
struct Calibrations {
  double focal = 0;
  int focalSteps = 0;  // adaptation steps behind `focal` (0: not estimated yet)
  std::vector<UserCalibration> users;
};

}  // namespace dde::adaptation

DDE_PACKET_TYPE(dde::adaptation::Keyframes, "Keyframes");
DDE_PACKET_TYPE(dde::adaptation::Calibrations, "Calibrations");
