// How a regressed shape vector meets the image. The boosted regressor is generic: it only
// knows a vector of targets (the 2D landmarks for the first-frame regressor, the DDE shape
// vector later) and asks a ShapePlacement, made per image/frame by the caller, where the 2D
// anchor points of an estimate lie (the triangle-indexed features hang on them) and in what
// frame increments are learnt (ESR normalises 2D increments by the similarity to the mean
// shape; a parametric shape may leave them as they are).
#pragma once

#include <Eigen/Core>

namespace dde::regression {

using AnchorPoints = Eigen::MatrixX2d;  // row k = (x, y) in pixels

class ShapePlacement {
 public:
  virtual ~ShapePlacement() = default;
  // Anchor points of an estimate, in image pixels (always the same count).
  virtual AnchorPoints anchors(const Eigen::VectorXd& estimate) const = 0;
  // The increment `delta` (truth - estimate) expressed in the frame the ferns store it in.
  virtual Eigen::VectorXd toLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& delta) const {
    (void)estimate;
    return delta;
  }
  // The inverse of toLocal.
  virtual Eigen::VectorXd fromLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& local) const {
    (void)estimate;
    return local;
  }
};

}  // namespace dde::regression
