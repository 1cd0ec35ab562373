// How a fit to the 68 landmarks treats the expressions: which it may use, and the sparsity
// prior that holds the others at 0 (fitting.h explains the prior). FaceModel derives both once
// (landmarkExpressionBounds(), expressionLandmarkMotion()).
//
// Which: ICT's eyeLook* shapes turn the eyeball and move the eyelids a little with it; the
// landmarks see only the lids, so a landmark fit used eyeLookDown to close an eye and
// eyeLookIn to narrow a face (measured on the training photos: docs/expressions.md) where
// the face blinked or smiled. cheekPuff moves only the contour, which annotators place loosely
// and which slides with the pose; it stood in for face width on ordinary faces. Gaze comes from
// the pupils (nodes/eyes), so every landmark fit — the training fits, post-processing,
// adaptation — holds these weights at 0 (FaceModel::landmarkExpressionBounds).
#pragma once

#include <Eigen/Core>

#include "nodes/face_model/face_model.h"

namespace dde::face {

// The sparsity prior λ_j = w_s·σ·|J_j| of a face whose landmark box's larger side is
// `faceSize` pixels, with landmark noise σ pixels: |J_j| is the model's
// expressionLandmarkMotion() times the face's pixels per centimetre (faceSize over the
// model's frontalLandmarkSize()).
Eigen::VectorXd expressionSparsityWeights(const FaceModel& model, double faceSize, double sigma, double sparsity);

}  // namespace dde::face
