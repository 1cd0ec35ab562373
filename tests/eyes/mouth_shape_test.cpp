// nodes/eyes/mouth_shape.h: the corner frame, the model file, and a reader trained on a few
// photos (when $DDE_DATA_DIR has them) that reads held-out mouths closer than the mean shape.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "framework/binary_io.h"
#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/eyes/mouth_shape.h"

namespace dde::eyes {
namespace {

MouthPoints someMouth() {
  MouthPoints mouth;
  for (int i = 0; i < 20; ++i) mouth.col(i) = Eigen::Vector2d(90 + 3.0 * i, 100 + 5 * std::sin(i));
  mouth.col(0) = Eigen::Vector2d(80, 102), mouth.col(6) = Eigen::Vector2d(121, 96);
  return mouth;
}

TEST(MouthCornerFrame, PutsTheCornersAtPlusMinusAHalfAndRoundTrips) {
  const MouthPoints mouth = someMouth();
  const Eigen::VectorXf shape = toCornerFrame(mouth, mouth.col(0), mouth.col(6));
  EXPECT_NEAR(shape[0], -0.5, 1e-6);
  EXPECT_NEAR(shape[1], 0.0, 1e-6);
  EXPECT_NEAR(shape[12], 0.5, 1e-6);
  EXPECT_NEAR(shape[13], 0.0, 1e-6);
  const Eigen::Vector2d from(70, 110), to(130, 90);  // any other corners
  const MouthPoints back = fromCornerFrame(toCornerFrame(mouth, from, to), from, to);
  EXPECT_LT((back - mouth).cwiseAbs().maxCoeff(), 1e-4);
}

TEST(MouthShapeModel, RoundTripsAndRejectsADamagedFile) {
  cv::Mat gray(200, 200, CV_8UC1);
  cv::randu(gray, 0, 255);
  MouthShapeModel model;
  const int k = 3;
  for (int s = 0; s < 2; ++s) {
    MouthShapeStage stage;
    stage.mean = toCornerFrame(someMouth(), someMouth().col(0), someMouth().col(6));
    stage.basis = Eigen::MatrixXf::Identity(40, k);
    stage.weights = Eigen::MatrixXf::Constant(k, s > 0 ? 20 * 48 : model.featureCount(), 0.001f * (s + 1));
    stage.atPoints = s > 0;
    stage.bias = Eigen::VectorXf::Constant(k, 0.01f);
    model.stages.push_back(stage);
  }
  const auto file = std::filesystem::temp_directory_path() / "dde_mouth_shape_test.bin";
  model.save(file);
  const MouthShapeModel loaded = MouthShapeModel::load(file);
  ASSERT_EQ(loaded.stages.size(), 2u);
  // The file keeps the weights on an 8-bit grid per component.
  EXPECT_LT((loaded.stages[1].weights - model.stages[1].weights).cwiseAbs().maxCoeff(), 0.002f / 254);
  EXPECT_TRUE(loaded.stages[1].atPoints);
  EXPECT_EQ(loaded.stages[1].bias, model.stages[1].bias);
  const auto a = model.read(gray, someMouth()), b = loaded.read(gray, someMouth());
  ASSERT_TRUE(a && b);
  EXPECT_LT((*a - *b).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_FALSE(model.read(gray, MouthPoints(someMouth().array() + 150)));  // the crop leaves the frame
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 3);
  EXPECT_THROW(MouthShapeModel::load(file), BinaryFileError);
  std::filesystem::remove(file);
}

TEST(MouthShapeModel, ReadsHeldOutMouthsCloserThanTheMeanShape) {
  const auto faces = dataDir() / "faces";
  if (!std::filesystem::exists(faces)) GTEST_SKIP() << "no labelled faces in " << dataDir();
  const auto train = dataset::select(dataset::loadFolder(faces).faces, dataset::Split::Train);
  ASSERT_GT(train.size(), 500u);
  std::vector<MouthShapeFace> mouths;
  for (std::uint32_t i = 0; i < 400; ++i)
    mouths.push_back({cv::imread(train[i].image.string(), cv::IMREAD_GRAYSCALE),
                     mouthLandmarks(train[i].points.transpose())});
  MouthShapeTrainingConfig config;
  config.jitters = 4;
  const MouthShapeModel model = trainMouthShapeModel(mouths, config);
  ASSERT_EQ(model.stages.size(), 3u);  // one crop stage, two point stages
  double read = 0, mean = 0;
  int count = 0;
  for (std::size_t i = 400; i < 500; ++i) {
    const cv::Mat gray = cv::imread(train[i].image.string(), cv::IMREAD_GRAYSCALE);
    const MouthPoints labelled = mouthLandmarks(train[i].points.transpose());
    const auto reading = model.read(gray, labelled);
    if (!reading) continue;
    read += (*reading - labelled).colwise().norm().mean();
    mean += (fromCornerFrame(model.stages[0].mean, labelled.col(0), labelled.col(6)) - labelled).colwise().norm().mean();
    ++count;
  }
  ASSERT_GE(count, 80);
  std::printf("held-out mouths: mean point error %.2f px read, %.2f px the mean shape\n", read / count, mean / count);
  EXPECT_LT(read, 0.85 * mean);
}

}  // namespace
}  // namespace dde::eyes
