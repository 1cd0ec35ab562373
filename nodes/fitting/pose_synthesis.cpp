#include "nodes/fitting/pose_synthesis.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>

#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/face_warp.h"

namespace dde::fitting {

namespace {

constexpr double kFrontal = 5 * 3.14159265358979323846 / 180;  // within it a face may turn either way

// The way the model's face looks, in model space: −z (its axes are the camera's for a face
// looking into it, as in nodes/eyes/gaze.h).
const Eigen::Vector3d kForward(0, 0, -1);

Eigen::Vector3d direction(const HeadAngles& a) {
  return {std::sin(a.yaw) * std::cos(a.pitch), -std::sin(a.pitch), -std::cos(a.yaw) * std::cos(a.pitch)};
}

}  // namespace

HeadAngles headAngles(const Eigen::Quaterniond& rotation) {
  const Eigen::Vector3d f = rotation.normalized() * kForward;
  return {std::atan2(f.x(), -f.z()), std::atan2(-f.y(), std::hypot(f.x(), f.z()))};
}

HeadAngles randomProfile(const FittedFace& face, std::mt19937& random, const ProfileRange& range) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const HeadAngles now = headAngles(face.rotation);
  const double side = std::abs(now.yaw) < kFrontal ? (unit(random) < 0.5 ? -1.0 : 1.0) : (now.yaw < 0 ? -1.0 : 1.0);
  const double from = std::min(std::abs(now.yaw), range.maxYaw);
  HeadAngles target;
  target.yaw = side * (from + (range.maxYaw - from) * unit(random));
  target.pitch = range.maxPitch * (2 * unit(random) - 1);
  return target;
}

SynthesizedFace rotateFace(const face::FaceModel& model, const FittedFace& face, const cv::Mat& gray,
                           const HeadAngles& target, int index) {
  if (gray.type() != CV_8UC1 || gray.cols != face.imageWidth || gray.rows != face.imageHeight)
    throw std::invalid_argument("rotateFace: " + face.name + ": the image is not the fitted one");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.identityCount());
  const Eigen::Index used = std::min<Eigen::Index>(face.identity.size(), u.size());
  u.head(used) = face.identity.head(used);
  const Eigen::Matrix3Xd mesh = model.mesh(u, face.expression);

  // The turn: the smallest rotation from the way the head faces to the target direction,
  // about the mesh's centre in the camera.
  const Eigen::Quaterniond turn =
      Eigen::Quaterniond::FromTwoVectors(direction(headAngles(face.rotation)), direction(target));
  const Eigen::Vector3d centre = face.rotation * mesh.rowwise().mean() + face.translation;
  const Eigen::Quaterniond rotation = (turn * face.rotation).normalized();
  const Eigen::Vector3d translation = turn * (face.translation - centre) + centre;

  Eigen::Matrix2Xd before, after;
  Eigen::VectorXd depthBefore, depth;
  projectMesh(mesh, face, face.rotation, face.translation, before, depthBefore);
  projectMesh(mesh, face, rotation, translation, after, depth);
  FaceWarp warp = warpThroughMesh(before, after, depth, model.triangles(), gray.size());
  smoothBackground(warp);
  SynthesizedFace result;
  cv::remap(gray, result.image, warp.mapX, warp.mapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);

  result.face = face;
  result.face.name = face.name + "#pose" + std::to_string(index);
  result.face.rotation = rotation;
  result.face.translation = translation;
  const face::LandmarkEvaluator evaluator(model, u);
  const face::Landmarks turned = evaluator.evaluate(face.expression, {rotation, translation}, {face.focal, face.principalPoint});
  result.face.bindings = turned.bindings;
  // The contour is the new silhouette's; the internal points keep the photo's displacements.
  result.face.displacement.topRows(face::kContourLandmarkCount).setZero();
  result.face.points = turned.image.transpose() + result.face.displacement;
  return result;
}

}  // namespace dde::fitting
