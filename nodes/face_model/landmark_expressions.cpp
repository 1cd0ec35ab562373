#include "nodes/face_model/landmark_expressions.h"

namespace dde::face {

Eigen::VectorXd landmarkExpressionBounds(const FaceModel& model) {
  Eigen::VectorXd upper = Eigen::VectorXd::Ones(model.expressionCount());
  for (int j = 0; j < model.expressionCount(); ++j)
    if (model.expressionNames()[j].starts_with("eyeLook") || model.expressionNames()[j].starts_with("cheekPuff")) upper[j] = 0;
  return upper;
}

Eigen::VectorXd expressionLandmarkMotion(const FaceModel& model) {
  Eigen::VectorXd motion = Eigen::VectorXd::Zero(model.expressionCount());
  for (int vertex : model.landmarkVertices())
    for (int axis = 0; axis < 2; ++axis)
      motion += model.expressionBasis().row(3 * vertex + axis).transpose().cast<double>().cwiseAbs2();
  return motion.cwiseSqrt();
}

Eigen::VectorXd expressionSparsityWeights(const FaceModel& model, double faceSize, double sigma, double sparsity) {
  Eigen::Matrix2Xd frontal(2, kLandmarkCount);
  for (int k = 0; k < kLandmarkCount; ++k)
    frontal.col(k) = model.neutral().col(model.landmarkVertices()[k]).head<2>().cast<double>();
  const double pixelsPerCentimetre = faceSize / (frontal.rowwise().maxCoeff() - frontal.rowwise().minCoeff()).maxCoeff();
  return sparsity * sigma * pixelsPerCentimetre * expressionLandmarkMotion(model);
}

}  // namespace dde::face
