// nodes/eyes/eyelid.h: the blink weight from an opening, the model file, and (when
// $DDE_DATA_DIR has the labelled faces) the shipped model on the validation split's eyes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "framework/binary_io.h"
#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/eyes/eyelid.h"

namespace dde::eyes {
namespace {

TEST(WeightBetween, IsTheFractionOfTheWayFromOpenToShut) {
  EXPECT_DOUBLE_EQ(weightBetween(0.30, 0.30, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(weightBetween(0.05, 0.30, 0.05), 1.0);
  EXPECT_NEAR(weightBetween(0.175, 0.30, 0.05), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(weightBetween(0.40, 0.30, 0.05), 0.0);  // wider than open
  EXPECT_DOUBLE_EQ(weightBetween(0.00, 0.30, 0.05), 1.0);
  EXPECT_DOUBLE_EQ(weightBetween(0.10, 0.05, 0.30), 0.0);  // no range: no blink
  // A reading of 0 over an eye balance of 0 was 0 / 0 (issue 31): NaN is no blink, never NaN.
  EXPECT_DOUBLE_EQ(weightBetween(std::nan(""), 0.30, 0.05), 0.0);
  EXPECT_DOUBLE_EQ(weightBetween(std::numeric_limits<double>::infinity(), 0.30, 0.05), 0.0);
}

TEST(EyelidFeatures, NoneForATinyEyeOrOneOutsideTheFrame) {
  const cv::Mat gray(100, 100, CV_8UC1, cv::Scalar(120));
  Eigen::Matrix<double, 2, 6> eye;
  eye << 40, 44, 48, 52, 48, 44,  //
      50, 48, 48, 50, 52, 52;
  EXPECT_GT(eyelidFeatures(gray, eye, false).size(), 0);
  Eigen::Matrix<double, 2, 6> tiny = eye;
  tiny.row(0) = (eye.row(0).array() - 40) * 0.3 + 40;  // 3.6 px wide
  EXPECT_EQ(eyelidFeatures(gray, tiny, false).size(), 0);
  Eigen::Matrix<double, 2, 6> outside = eye;
  outside.row(0).array() += 55;
  EXPECT_EQ(eyelidFeatures(gray, outside, false).size(), 0);
}

TEST(EyelidModel, RoundTripsAndRejectsADamagedFile) {
  EyelidModel model;
  const cv::Mat gray(100, 100, CV_8UC1, cv::Scalar(120));
  Eigen::Matrix<double, 2, 6> eye;
  eye << 40, 44, 48, 52, 48, 44, 50, 48, 48, 50, 52, 52;
  const auto features = eyelidFeatures(gray, eye, true).size();
  model.opening.weights = Eigen::VectorXf::LinSpaced(features, -0.01f, 0.01f);
  model.opening.bias = 0.3f;
  model.lowerLid.weights = Eigen::VectorXf::LinSpaced(features, 0.01f, -0.01f);
  model.lowerLid.bias = 0.1f;
  model.lowerLid.readingSlope = 0.5f;
  const auto file = std::filesystem::temp_directory_path() / "dde_eyelid_test.bin";
  model.save(file);
  const EyelidModel loaded = EyelidModel::load(file);
  EXPECT_EQ(loaded.opening.weights, model.opening.weights);
  EXPECT_EQ(loaded.lowerLid.weights, model.lowerLid.weights);
  EXPECT_EQ(loaded.lowerLid.readingSlope, 0.5f);
  const auto read = loaded.read(gray, eye, true), original = model.read(gray, eye, true);
  ASSERT_TRUE(read.has_value() && original.has_value());
  EXPECT_NEAR(read->opening, original->opening, 1e-6);
  EXPECT_NEAR(read->lowerLid, original->lowerLid, 1e-6);
  EXPECT_GT(std::abs(read->opening - read->lowerLid), 0.01);  // two readings, not one twice

  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 3);
  try {
    EyelidModel::load(file);
    FAIL() << "a truncated file loaded";
  } catch (const BinaryFileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(EyelidModel, TheShippedModelReadsTheValidationEyes) {
  const auto faces = dataDir() / "faces";
  if (!std::filesystem::exists(faces)) GTEST_SKIP() << "no labelled faces in " << dataDir();
  const EyelidModel model = EyelidModel::load(std::filesystem::path(DDE_SOURCE_DIR) / "models/eyelids.bin");
  const auto validation = dataset::select(dataset::loadFolder(faces).faces, dataset::Split::Validation);
  std::vector<double> predicted, labelled, lowerRead, lowerLabelled;
  double shutSum = 0, openSum = 0;
  int shut = 0, open = 0;
  for (const auto& face : validation) {
    const cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
    const Eigen::Matrix2Xd points = face.points.transpose();
    for (const bool left : {true, false}) {
      const Eigen::Matrix<double, 2, 6> eye = points.middleCols<6>(left ? 42 : 36);
      const auto reading = model.read(gray, eye, left);
      if (!reading) continue;
      predicted.push_back(reading->opening);
      labelled.push_back(landmarkOpening(eye));
      lowerRead.push_back(reading->lowerLid);
      lowerLabelled.push_back(lowerLidDepth(eye));
      if (labelled.back() < 0.1) shutSum += reading->opening, ++shut;
      if (labelled.back() > 0.25) openSum += reading->opening, ++open;
    }
  }
  ASSERT_GT(predicted.size(), 400u);
  auto correlation = [](const std::vector<double>& a, const std::vector<double>& b) {
    const Eigen::Map<const Eigen::ArrayXd> x(a.data(), static_cast<Eigen::Index>(a.size())),
        y(b.data(), static_cast<Eigen::Index>(b.size()));
    return ((x - x.mean()) * (y - y.mean())).mean() /
           std::sqrt((x - x.mean()).square().mean() * (y - y.mean()).square().mean());
  };
  const double corr = correlation(predicted, labelled), lowerCorr = correlation(lowerRead, lowerLabelled);
  std::printf("validation eyes: %zu, opening correlation %.3f, shut (< 0.1) %d read %.3f, open (> 0.25) %d read %.3f; "
              "lower lid correlation %.3f\n",
              predicted.size(), corr, shut, shutSum / shut, open, openSum / open, lowerCorr);
  // Measured: opening correlation 0.84; 15 shut eyes read 0.10 on average through the reading's
  // line (0.15 without it), open ones 0.35; lower lid correlation 0.75.
  EXPECT_GT(corr, 0.75);
  ASSERT_GT(shut, 5);
  EXPECT_LT(shutSum / shut, openSum / open - 0.15);
  EXPECT_LT(shutSum / shut, 0.12);
  EXPECT_GT(lowerCorr, 0.65);
}

TEST(LowerLidDepth, IsTheLowerLidsDepthBelowTheCornerLineInEyeWidths) {
  Eigen::Matrix<double, 2, 6> eye;  // 20 px wide, lower lid 3 and 1 px below the corners
  eye << 10, 16, 24, 30, 24, 16,  //
      50, 46, 46, 50, 51, 53;
  EXPECT_NEAR(lowerLidDepth(eye), 2.0 / 20, 1e-12);
  // Turned with the head by 90°: the same depth.
  Eigen::Matrix<double, 2, 6> turned;
  turned.row(0) = -eye.row(1);
  turned.row(1) = eye.row(0);
  EXPECT_NEAR(lowerLidDepth(turned), 2.0 / 20, 1e-12);
  EXPECT_DOUBLE_EQ(lowerLidDepth(Eigen::Matrix<double, 2, 6>::Zero()), 0.0);
}

}  // namespace
}  // namespace dde::eyes
