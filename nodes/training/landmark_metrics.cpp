#include "nodes/training/landmark_metrics.h"

#include <algorithm>
#include <stdexcept>

namespace dde::regression {

double normalisedMeanError(const Eigen::MatrixX2d& predicted, const Eigen::MatrixX2d& truth) {
  if (predicted.rows() != truth.rows() || truth.rows() < 46)
    throw std::invalid_argument("NME needs two 68-point shapes of the same size");
  const double eyes = (truth.row(36) - truth.row(45)).norm();
  if (eyes <= 0) throw std::invalid_argument("NME undefined: the outer eye corners coincide");
  return (predicted - truth).rowwise().norm().mean() / eyes;
}

ErrorSummary summariseErrors(const std::vector<std::optional<double>>& errors, double threshold) {
  ErrorSummary summary;
  summary.threshold = threshold;
  summary.faces = static_cast<int>(errors.size());
  std::vector<double> found;
  for (const auto& e : errors)
    if (e) found.push_back(*e);
  summary.detected = static_cast<int>(found.size());
  if (summary.faces == 0) return summary;
  std::sort(found.begin(), found.end());
  if (!found.empty()) {
    double sum = 0;
    for (double e : found) sum += e;
    summary.meanNme = sum / static_cast<double>(found.size());
    const std::size_t n = found.size();
    summary.medianNme = n % 2 ? found[n / 2] : 0.5 * (found[n / 2 - 1] + found[n / 2]);
  }
  // The CED curve is a step function: face k contributes (threshold - e_k) to its area.
  double area = 0;
  int failures = summary.faces - summary.detected;
  for (double e : found) {
    if (e < threshold) area += threshold - e;
    if (e > threshold) ++failures;
  }
  summary.auc = area / (threshold * summary.faces);
  summary.failureRate = static_cast<double>(failures) / summary.faces;
  return summary;
}

}  // namespace dde::regression
