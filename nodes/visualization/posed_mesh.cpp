#include "nodes/visualization/posed_mesh.h"

namespace dde::visualization {

Eigen::Matrix3Xf meanIdentityMesh(const face::FaceModel& model, const Eigen::VectorXd& e) {
  Eigen::Matrix3Xf points = model.neutral();
  auto flat = points.reshaped();
  for (Eigen::Index j = 0; j < e.size(); ++j)
    if (e[j] != 0) flat += static_cast<float>(e[j]) * model.expressionBasis().col(j);
  return points;
}

Eigen::Matrix3Xf transformed(const Eigen::Matrix3Xf& points, const Eigen::Quaternionf& rotation,
                             const Eigen::Vector3f& translation) {
  return (rotation.toRotationMatrix() * points).colwise() + translation;
}

Eigen::Matrix3Xf vertexNormals(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xi& triangles) {
  Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Zero(3, points.cols());
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const Eigen::Vector3f a = points.col(triangles(0, t));
    const Eigen::Vector3f n = (points.col(triangles(1, t)) - a).cross(points.col(triangles(2, t)) - a);
    for (int k = 0; k < 3; ++k) normals.col(triangles(k, t)) += n;
  }
  for (Eigen::Index v = 0; v < normals.cols(); ++v) {
    const float length = normals.col(v).norm();
    if (length > 0) normals.col(v) /= length;
  }
  return normals;
}

}  // namespace dde::visualization
