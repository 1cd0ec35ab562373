// A photo warped through its fitted 3D face, from the mesh as fitted to the same mesh moved
// (another expression or pose): every pixel the moved mesh covers reads the same surface point
// of the mesh as fitted (per-triangle barycentric, the nearest surface wins). Shared by
// expression transfer and 3D face profiling (expression_synthesis.h, pose_synthesis.h).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/fitting/fit_cache.h"

namespace dde::fitting {

// The mesh's vertices (model space, 3 x V) in the image of a fitted face (2 x V) and their
// camera depths, under `rotation` and `translation`.
void projectMesh(const Eigen::Matrix3Xd& mesh, const FittedFace& face, const Eigen::Quaterniond& rotation,
                 const Eigen::Vector3d& translation, Eigen::Matrix2Xd& image, Eigen::VectorXd& depth);

// The backward map of cv::remap (source position per pixel, CV_32F) and which pixels the
// moved mesh covers (CV_8U, 255); pixels it does not cover map to themselves.
struct FaceWarp {
  cv::Mat mapX, mapY, covered;
};
FaceWarp warpThroughMesh(const Eigen::Matrix2Xd& before, const Eigen::Matrix2Xd& after, const Eigen::VectorXd& depthAfter,
                         const Eigen::Matrix3Xi& triangles, cv::Size size);

// Moves the pixels the mesh does not cover smoothly with it: their displacement (source minus
// pixel) is the membrane between the covered pixels' and zero at the image border, so the
// background near the face follows its edge and the far background stays.
void smoothBackground(FaceWarp& warp);

}  // namespace dde::fitting
