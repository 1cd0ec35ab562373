#include "nodes/adaptation/keyframe_selector.h"

#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace dde::adaptation {

KeyframeSelector::KeyframeSelector(KeyframeSelectorOptions options) : options_(options) {}

Eigen::VectorXd KeyframeSelector::expressionRotationVector(const Eigen::Quaterniond& rotation,
                                                           const Eigen::VectorXd& expression) {
  const Eigen::Quaterniond q = rotation.w() < 0 ? Eigen::Quaterniond(-rotation.coeffs()) : rotation;
  const Eigen::AngleAxisd axisAngle(q.normalized());
  Eigen::VectorXd v(3 + expression.size());
  v.head<3>() = axisAngle.angle() * axisAngle.axis();
  v.tail(expression.size()) = expression;
  return v;
}

double KeyframeSelector::reconstructionError(const Eigen::VectorXd& v) const {
  if (vectors_.empty()) return std::numeric_limits<double>::infinity();
  if (v.size() != mean_.size())
    throw std::invalid_argument("expression-rotation vector has " + std::to_string(v.size()) +
                                " entries, the set's have " + std::to_string(mean_.size()));
  const Eigen::VectorXd centred = v - mean_;
  return (centred - basis_ * (basis_.transpose() * centred)).squaredNorm();
}

bool KeyframeSelector::consider(const Eigen::VectorXd& v) {
  if (size() >= options_.maxFrames) return false;
  if (size() >= options_.initialFrames && reconstructionError(v) <= options_.acceptThreshold) return false;
  if (!vectors_.empty() && v.size() != mean_.size())
    throw std::invalid_argument("expression-rotation vector has " + std::to_string(v.size()) +
                                " entries, the set's have " + std::to_string(mean_.size()));
  vectors_.push_back(v);
  updatePca();
  return true;
}

void KeyframeSelector::replace(std::vector<Eigen::VectorXd> vectors) {
  vectors_ = std::move(vectors);
  updatePca();
}

void KeyframeSelector::updatePca() {
  if (vectors_.empty()) {
    mean_.resize(0);
    basis_.resize(0, 0);
    return;
  }
  const Eigen::Index n = static_cast<Eigen::Index>(vectors_.size()), dimension = vectors_[0].size();
  Eigen::MatrixXd data(dimension, n);
  for (Eigen::Index i = 0; i < n; ++i) data.col(i) = vectors_[i];
  mean_ = data.rowwise().mean();
  data.colwise() -= mean_;
  // Eigen-decomposition of the (dimension x dimension) scatter: 56 x 56, cheap at any n.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(data * data.transpose());
  const Eigen::VectorXd energy = solver.eigenvalues().cwiseMax(0.0);  // ascending
  const double total = energy.sum();
  int kept = 0;
  if (total > 0) {
    double sum = 0;
    for (Eigen::Index i = dimension - 1; i >= 0 && sum < options_.energyKept * total; --i, ++kept) sum += energy[i];
  }
  basis_ = solver.eigenvectors().rightCols(kept);
}

}  // namespace dde::adaptation
