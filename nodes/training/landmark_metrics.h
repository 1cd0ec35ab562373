// Landmark accuracy figures of `dde eval` (the 300-W conventions): NME = mean point-to-point
// error divided by the outer-eye-corner distance (points 36 and 45); the cumulative error
// distribution's area up to a threshold (AUC, normalised to 1) and the failure rate at it.
// Faces without a prediction (undetected) count as failures with infinite error.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

namespace dde::regression {

// Throws std::invalid_argument for mismatched shapes or fewer than 46 points.
double normalisedMeanError(const Eigen::MatrixX2d& predicted, const Eigen::MatrixX2d& truth);

struct ErrorSummary {
  int faces = 0;
  int detected = 0;          // faces with a prediction
  double meanNme = 0;        // over detected faces
  double medianNme = 0;      // over detected faces
  double auc = 0;            // over all faces, up to `threshold`
  double failureRate = 0;    // over all faces: NME > threshold or undetected
  double threshold = 0.08;
};

// `errors[i]` is face i's NME, or nothing when the face had no prediction.
ErrorSummary summariseErrors(const std::vector<std::optional<double>>& errors, double threshold = 0.08);

}  // namespace dde::regression
