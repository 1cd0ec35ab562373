#include "nodes/face_model/landmark_expressions.h"

namespace dde::face {

Eigen::VectorXd landmarkExpressionBounds(const FaceModel& model) {
  Eigen::VectorXd upper = Eigen::VectorXd::Ones(model.expressionCount());
  for (int j = 0; j < model.expressionCount(); ++j)
    if (model.expressionNames()[j].starts_with("eyeLook") || model.expressionNames()[j].starts_with("cheekPuff")) upper[j] = 0;
  return upper;
}

}  // namespace dde::face
