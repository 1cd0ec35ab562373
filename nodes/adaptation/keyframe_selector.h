// Representative-frame selection (paper §5.1). Each frame is summarised by its
// expression-rotation vector V = (R, e) — R as a rotation vector in radians (continuous, no
// quaternion sign flips), e the 53 expression weights. The first L frames always enter the
// set; after that a frame enters only when it is far from the linear space of the set:
// its mean-removed PCA reconstruction error (Eq. 9), with the PCA keeping 95% of the energy,
// exceeds a threshold (paper: 0.1).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace dde::adaptation {

struct KeyframeSelectorOptions {
  int initialFrames = 5;          // L: the paper does not give it; 5 frames of a new user's
                                  // near-frontal "look at yourself" start
  double energyKept = 0.95;       // paper: the last 5% of eigenvectors by energy are dropped
  double acceptThreshold = 0.1;   // paper: 0.1
  int maxFrames = 60;             // bounds adaptation's cost; the paper saw < 50 in practice
};

class KeyframeSelector {
 public:
  explicit KeyframeSelector(KeyframeSelectorOptions options = {});

  // V = (rotation vector of R, e).
  static Eigen::VectorXd expressionRotationVector(const Eigen::Quaterniond& rotation,
                                                  const Eigen::VectorXd& expression);

  // Eq. 9 for V against the current set (|V − mean|² before the set has two frames).
  double reconstructionError(const Eigen::VectorXd& v) const;

  // Appends V when it qualifies and returns whether it did.
  bool consider(const Eigen::VectorXd& v);

  // Replaces the set's vectors (after adaptation re-fitted the keyframes) and updates the PCA.
  void replace(std::vector<Eigen::VectorXd> vectors);

  int size() const { return static_cast<int>(vectors_.size()); }
  const std::vector<Eigen::VectorXd>& vectors() const { return vectors_; }
  int pcaDimension() const { return static_cast<int>(basis_.cols()); }

 private:
  void updatePca();

  KeyframeSelectorOptions options_;
  std::vector<Eigen::VectorXd> vectors_;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd basis_;  // M: orthonormal columns
};

}  // namespace dde::adaptation
