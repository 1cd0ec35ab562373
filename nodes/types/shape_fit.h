// A face fitted in one image: the landmarks it was fitted to and its shape vector, as the
// fits of training photos, the tracker's representative frames and adaptation pass them.
#pragma once

#include <Eigen/Core>

#include "nodes/face_model/landmarks.h"
#include "nodes/types/face_track.h"
#include "nodes/types/shape_vector.h"

namespace dde::fitting {

// One image: its 68 labelled landmarks and its camera's principal point (pixels).
struct Observation {
  tracking::Landmarks2d points;
  Eigen::Vector2d principalPoint = Eigen::Vector2d::Zero();
};

// The per-image part of the fit: the DDE shape vector P = (e, R, t, D).
struct ShapeFit {
  Eigen::VectorXd expression;         // e, 53 weights in [0,1]
  face::RigidPose pose;               // R, t (model → camera, centimetres)
  tracking::Landmarks2d displacement;    // D: labelled minus projected landmarks, pixels
  face::LandmarkBindings bindings{};  // vertex choice used (contour for this pose)
  double meanResidual = 0;            // mean |d_k|, pixels
};

}  // namespace dde::fitting

namespace dde::tracking {

// A fit as the shape vector P = (e, R, t, D) the tracker carries, and back.
inline ShapeVector toShapeVector(const fitting::ShapeFit& fit) {
  return {fit.expression, fit.pose, fit.displacement.transpose()};
}
inline fitting::ShapeFit toShapeFit(const ShapeVector& shape, const face::LandmarkBindings& bindings) {
  fitting::ShapeFit fit;
  fit.expression = shape.expression;
  fit.pose = shape.pose;
  fit.displacement = shape.displacements.transpose();
  fit.bindings = bindings;
  fit.meanResidual = shape.displacements.colwise().norm().mean();
  return fit;
}

}  // namespace dde::tracking
