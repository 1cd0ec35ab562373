// The face-area mesh of a tracked face in camera space, in single precision, for drawing:
// B(0)·e posed as X = R·M + t (the mean identity: FaceTrack carries no identity). Only the
// expressions with a non-zero weight are added, so a typical frame costs a fraction of
// FaceModel::mesh()'s dense product.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "nodes/face_model/face_model.h"

namespace dde::visualization {

// Model-space vertices (3 x V) of the mean identity with expression weights e (size 53).
Eigen::Matrix3Xf meanIdentityMesh(const face::FaceModel& model, const Eigen::VectorXd& e);

// X = R·M + t for every column of M.
Eigen::Matrix3Xf transformed(const Eigen::Matrix3Xf& points, const Eigen::Quaternionf& rotation,
                             const Eigen::Vector3f& translation);

// Unit per-vertex normals (area-weighted; the model's outward orientation).
Eigen::Matrix3Xf vertexNormals(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xi& triangles);

}  // namespace dde::visualization
