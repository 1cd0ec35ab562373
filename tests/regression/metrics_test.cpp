// NME, AUC and failure rate on hand-made inputs.
#include <gtest/gtest.h>

#include "nodes/training/landmark_metrics.h"

namespace dde::regression {
namespace {

Eigen::MatrixX2d eyesApart(double distance) {
  Eigen::MatrixX2d points = Eigen::MatrixX2d::Zero(68, 2);
  points(45, 0) = distance;
  return points;
}

TEST(LandmarkMetrics, NmeIsTheMeanPointErrorOverTheOuterEyeCornerDistance) {
  const auto truth = eyesApart(50);
  Eigen::MatrixX2d predicted = truth;
  predicted.col(1).array() += 3;  // every point 3 px off, eyes 50 px apart
  EXPECT_DOUBLE_EQ(normalisedMeanError(predicted, truth), 3.0 / 50);
  predicted = truth;
  predicted(0, 0) += 68 * 4;  // one point off by 272 px: mean error 4 px
  EXPECT_DOUBLE_EQ(normalisedMeanError(predicted, truth), 4.0 / 50);
  EXPECT_THROW(normalisedMeanError(predicted, eyesApart(0)), std::invalid_argument);
  EXPECT_THROW(normalisedMeanError(Eigen::MatrixX2d::Zero(10, 2), Eigen::MatrixX2d::Zero(10, 2)), std::invalid_argument);
}

TEST(LandmarkMetrics, SummaryCountsUndetectedFacesAsFailures) {
  const auto s = summariseErrors({0.02, 0.04, 0.10, std::nullopt}, 0.08);
  EXPECT_EQ(s.faces, 4);
  EXPECT_EQ(s.detected, 3);
  EXPECT_NEAR(s.meanNme, (0.02 + 0.04 + 0.10) / 3, 1e-12);
  EXPECT_NEAR(s.medianNme, 0.04, 1e-12);
  EXPECT_NEAR(s.failureRate, 0.5, 1e-12);  // 0.10 and the undetected face
  // CED area: (0.08-0.02) + (0.08-0.04) over 0.08 * 4 faces.
  EXPECT_NEAR(s.auc, (0.06 + 0.04) / (0.08 * 4), 1e-12);
}

TEST(LandmarkMetrics, PerfectPredictionsHaveAucOneAndNoFailures) {
  const auto s = summariseErrors({0.0, 0.0}, 0.08);
  EXPECT_DOUBLE_EQ(s.auc, 1.0);
  EXPECT_DOUBLE_EQ(s.failureRate, 0.0);
  EXPECT_DOUBLE_EQ(s.medianNme, 0.0);
  const auto none = summariseErrors({std::nullopt}, 0.08);
  EXPECT_DOUBLE_EQ(none.auc, 0.0);
  EXPECT_DOUBLE_EQ(none.failureRate, 1.0);
  EXPECT_EQ(none.detected, 0);
}

}  // namespace
}  // namespace dde::regression
