// The DDE shape vector P = (e, R, t, D) of paper §3.1: expression weights, rigid pose and the
// 2D displacements that let the projected model reach the landmarks: S = Π(R·B(u)e + t) + D.
// Shared by regression, post-processing and adaptation.
#pragma once

#include <Eigen/Core>

#include "nodes/face_model/landmarks.h"

namespace dde::tracking {

struct ShapeVector {
  Eigen::VectorXd expression = Eigen::VectorXd::Zero(face::kExpressionCount);  // e, in [0,1]
  face::RigidPose pose;                                                          // R, t
  Eigen::Matrix2Xd displacements = Eigen::Matrix2Xd::Zero(2, face::kLandmarkCount);  // D, pixels
};

}  // namespace dde::tracking
