#include "nodes/face_model/landmark_expressions.h"

namespace dde::face {

Eigen::VectorXd expressionSparsityWeights(const FaceModel& model, double faceSize, double sigma, double sparsity) {
  return sparsity * sigma * (faceSize / model.frontalLandmarkSize()) * model.expressionLandmarkMotion();
}

}  // namespace dde::face
