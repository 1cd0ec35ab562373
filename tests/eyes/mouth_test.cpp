// nodes/eyes/mouth.h: the opening of the landmarks, the crop, the model file, the jaw's
// one-parameter fit, and a reader trained on a few photos (when $DDE_DATA_DIR has them).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "framework/binary_io.h"
#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/eyes/mouth.h"

namespace dde::eyes {
namespace {

// A 2 x 68 landmark matrix with a mouth 40 px wide at (100, 100), its inner lips `gap` px apart.
Eigen::Matrix2Xd mouthPoints(double gap) {
  Eigen::Matrix2Xd points = Eigen::Matrix2Xd::Constant(2, 68, 100);
  for (int i = 0; i < 12; ++i) points.col(48 + i) = Eigen::Vector2d(80 + 40 * i / 12.0, 100);  // outer lips
  points.col(48) = Eigen::Vector2d(80, 100), points.col(54) = Eigen::Vector2d(120, 100);
  for (int i = 0; i < 3; ++i) {
    points.col(61 + i) = Eigen::Vector2d(92 + 8 * i, 100 - gap / 2);  // upper inner lip
    points.col(67 - i) = Eigen::Vector2d(92 + 8 * i, 100 + gap / 2);  // lower inner lip
  }
  return points;
}

TEST(MouthOpening, IsTheInnerLipGapOverTheCornerDistance) {
  EXPECT_NEAR(mouthOpening(mouthLandmarks(mouthPoints(10))), 0.25, 1e-12);
  EXPECT_NEAR(mouthOpening(mouthLandmarks(mouthPoints(0))), 0.0, 1e-12);
  EXPECT_EQ(mouthOpening(Eigen::Matrix<double, 2, 20>::Zero()), 0.0);
}

TEST(MouthFeatures, HaveTheLayoutsSizeAndNoneForATinyMouthOrOneOutsideTheFrame) {
  const cv::Mat gray(200, 200, CV_8UC1, cv::Scalar(120));
  EXPECT_EQ(mouthFeatures(gray, mouthLandmarks(mouthPoints(5))).size(), mouthFeatureCount());
  Eigen::Matrix2Xd tiny = mouthPoints(1);
  tiny.row(0) = (tiny.row(0).array() - 100) * 0.2 + 100;  // 8 px wide
  EXPECT_EQ(mouthFeatures(gray, mouthLandmarks(tiny)).size(), 0);
  Eigen::Matrix2Xd outside = mouthPoints(5);
  outside.row(1).array() += 80;  // the crop reaches 1.0 mouth widths below the corners
  EXPECT_EQ(mouthFeatures(gray, mouthLandmarks(outside)).size(), 0);
}

TEST(MouthModel, RoundTripsAndRejectsADamagedFile) {
  cv::Mat gray(200, 200, CV_8UC1);
  cv::randu(gray, 0, 255);
  const auto mouth = mouthLandmarks(mouthPoints(8));
  MouthModel model;
  model.weights = Eigen::VectorXf::LinSpaced(mouthFeatureCount(), -0.01f, 0.01f);
  model.bias = 0.3f, model.readingOffset = 0.05f, model.readingSlope = 0.7f;
  const auto file = std::filesystem::temp_directory_path() / "dde_mouth_test.bin";
  model.save(file);
  const MouthModel loaded = MouthModel::load(file);
  EXPECT_EQ(loaded.weights, model.weights);
  EXPECT_EQ(loaded.bias, model.bias);
  EXPECT_EQ(loaded.readingSlope, model.readingSlope);
  ASSERT_TRUE(loaded.opening(gray, mouth).has_value());
  EXPECT_NEAR(*loaded.opening(gray, mouth), *model.opening(gray, mouth), 1e-6);
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 3);
  EXPECT_THROW(MouthModel::load(file), BinaryFileError);
  std::filesystem::remove(file);
}

TEST(MouthModel, ReadsAWideMouthWiderThanAClosedOne) {
  const auto faces = dataDir() / "faces";
  if (!std::filesystem::exists(faces)) GTEST_SKIP() << "no labelled faces in " << dataDir();
  const auto train = dataset::select(dataset::loadFolder(faces).faces, dataset::Split::Train);
  // The 30 widest and 30 most closed mouths of the train split: a model trained on 20 of each
  // reads the other 10 of each.
  std::vector<std::pair<double, std::size_t>> byOpening;
  for (std::size_t i = 0; i < train.size(); ++i)
    byOpening.emplace_back(mouthOpening(mouthLandmarks(train[i].points.transpose())), i);
  std::sort(byOpening.begin(), byOpening.end());
  ASSERT_GT(byOpening.size(), 100u);
  std::mt19937 random(1);
  std::vector<EyelidSample> samples;
  std::uint32_t group = 0;  // one per photo: the reading's line is measured on two folds of them
  for (int k = 0; k < 20; ++k) {
    for (const std::size_t i : {byOpening[k].second, byOpening[byOpening.size() - 1 - k].second}) {
      const cv::Mat gray = cv::imread(train[i].image.string(), cv::IMREAD_GRAYSCALE);
      addMouthSamples(gray, train[i].points.transpose(), group++, 4, 0.04, random, samples);
    }
  }
  const MouthModel model = trainMouthModel(samples, MouthTrainingConfig{4, 0.04, 0.01, 1});
  EXPECT_EQ(model.weights.size(), mouthFeatureCount());
  std::array<double, 2> sum{};  // closed, wide
  std::array<int, 2> count{};
  for (int k = 20; k < 30; ++k) {
    for (const int wide : {0, 1}) {
      const auto& face = train[wide ? byOpening[byOpening.size() - 1 - k].second : byOpening[k].second];
      const auto reading =
          model.opening(cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE), mouthLandmarks(face.points.transpose()));
      if (reading) sum[wide] += *reading, ++count[wide];
    }
  }
  ASSERT_GE(count[0], 8);
  ASSERT_GE(count[1], 8);
  std::printf("held-out mouths: wide (labelled >= %.3f) read %.3f, closed (<= %.3f) %.3f\n",
              byOpening[byOpening.size() - 30].first, sum[1] / count[1], byOpening[29].first, sum[0] / count[0]);
  EXPECT_GT(sum[1] / count[1], sum[0] / count[0] + 0.1);
}

}  // namespace
}  // namespace dde::eyes
