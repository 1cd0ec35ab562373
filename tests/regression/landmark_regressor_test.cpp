// Training of the 2D landmark regressor: it must reduce the error of its initial guesses on
// faces it was trained on and on validation faces; training is deterministic for a seed
// whatever the thread count, and a run resumed from a checkpoint equals an uninterrupted one.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/paths.h"
#include "nodes/training/landmark_metrics.h"
#include "nodes/training/regressor_trainer.h"
#include "tests/regression/test_faces.h"

namespace dde::regression::testing {

std::vector<LabelledImage> loadFaces(dataset::Split split, int count, bool mirror) {
  const auto root = dataDir() / "faces";
  if (!std::filesystem::exists(root)) return {};
  auto faces = dataset::select(dataset::loadFolder(root).faces, split);
  if (static_cast<int>(faces.size()) > count) faces.resize(count);
  std::vector<LabelledImage> images;
  for (const auto& face : faces) images.push_back({face.name, cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE), face.points});
  if (mirror)
    for (const auto& face : faces) {
      LabelledImage flipped{face.name + "#mirrored", {}, {}};
      const cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
      cv::flip(gray, flipped.gray, 1);
      flipped.points = dataset::mirrorLandmarks(face.points, gray.cols);
      images.push_back(flipped);
    }
  return images;
}

LandmarkTrainingConfig tinyConfig() {
  auto config = loadLandmarkTrainingConfig(std::filesystem::path(DDE_SOURCE_DIR) / "models/cpr2d_tiny.yaml");
  config.regressor.progress = false;
  return config;
}

const LandmarkModel2d& tinyModel() {
  static const LandmarkModel2d model = [] {
    const auto config = tinyConfig();
    return LandmarkTrainer2d(config).train(loadFaces(dataset::Split::Train, config.maxImages, config.mirror));
  }();
  return model;
}

std::filesystem::path temporaryPath(const std::string& name) {
  return std::filesystem::path(DDE_BINARY_DIR) / "test_output" / name;
}

std::string fileBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

namespace {

#define REQUIRE_DATA()                                                            \
  if (!std::filesystem::exists(dataDir() / "faces")) GTEST_SKIP() << "no data folder " << dataDir()

struct Errors {
  double initial = 0, regressed = 0;
};

Errors meanErrors(const LandmarkModel2d& model, const std::vector<LabelledImage>& faces, int stages = -1) {
  Errors e;
  for (const auto& face : faces) {
    const auto box = boundingBox(face.points);
    e.initial += normalisedMeanError(model.initialShape(box), face.points);
    e.regressed += normalisedMeanError(model.predict(face.gray, box, -1, stages), face.points);
  }
  e.initial /= static_cast<double>(faces.size());
  e.regressed /= static_cast<double>(faces.size());
  return e;
}

TEST(LandmarkRegressor, ReducesTheErrorOfItsGuessesOnTrainingFaces) {
  REQUIRE_DATA();
  const auto& model = tinyModel();
  const auto faces = loadFaces(dataset::Split::Train, tinyConfig().maxImages, false);
  const auto errors = meanErrors(model, faces);
  EXPECT_LT(errors.regressed, 0.8 * errors.initial) << "initial " << errors.initial << " regressed " << errors.regressed;
}

TEST(LandmarkRegressor, ReducesTheErrorOfItsGuessesOnValidationFaces) {
  REQUIRE_DATA();
  const auto& model = tinyModel();
  const auto faces = loadFaces(dataset::Split::Validation, 20, false);
  ASSERT_FALSE(faces.empty());
  const auto errors = meanErrors(model, faces);
  EXPECT_LT(errors.regressed, 0.9 * errors.initial) << "initial " << errors.initial << " regressed " << errors.regressed;
  // Every stage helps on average: one stage fewer is worse than all of them.
  EXPECT_LT(errors.regressed, meanErrors(model, faces, 1).regressed);
}

TEST(LandmarkRegressor, TrainingIsDeterministicWhateverTheThreadCount) {
  REQUIRE_DATA();
  auto config = tinyConfig();
  config.regressor.stages = 1;
  config.maxImages = 12;
  const auto faces = loadFaces(dataset::Split::Train, config.maxImages, true);
  config.regressor.threads = 1;
  const auto single = LandmarkTrainer2d(config).train(faces);
  config.regressor.threads = 2;
  const auto dual = LandmarkTrainer2d(config).train(faces);
  const auto a = temporaryPath("deterministic_1.bin"), b = temporaryPath("deterministic_2.bin");
  single.save(a);
  dual.save(b);
  EXPECT_EQ(fileBytes(a), fileBytes(b));
  config.regressor.seed += 1;
  LandmarkTrainer2d(config).train(faces).save(b);
  EXPECT_NE(fileBytes(a), fileBytes(b)) << "the seed must matter";
}

TEST(LandmarkRegressor, ResumedTrainingEqualsAnUninterruptedRun) {
  REQUIRE_DATA();
  auto config = tinyConfig();
  config.maxImages = 12;
  config.regressor.fernsPerStage = 10;
  const auto faces = loadFaces(dataset::Split::Train, config.maxImages, true);
  const auto checkpoint = temporaryPath("resume.checkpoint");
  std::filesystem::remove(checkpoint);
  config.regressor.stages = 2;  // the "interrupted" run: its checkpoint holds 2 stages
  LandmarkTrainer2d(config).train(faces, checkpoint);
  ASSERT_EQ(LandmarkModel2d::load(checkpoint).regressor.stages.size(), 2u);
  config.regressor.stages = 3;
  const auto resumed = LandmarkTrainer2d(config).train(faces, checkpoint);
  const auto uninterrupted = LandmarkTrainer2d(config).train(faces);
  const auto a = temporaryPath("resumed.bin"), b = temporaryPath("uninterrupted.bin");
  resumed.save(a);
  uninterrupted.save(b);
  EXPECT_EQ(fileBytes(a), fileBytes(b));
}

// The ERT weak learner: regression trees with split tests chosen by the residual's reduction.
LandmarkTrainingConfig tinyTreeConfig() {
  auto config = tinyConfig();
  config.regressor.learner = WeakLearner::Tree;
  config.regressor.fernDepth = 4;
  config.regressor.shrinkageBeta = 0;
  config.regressor.learningRate = 0.2;
  return config;
}

TEST(LandmarkRegressor, TreesReduceTheErrorOfTheirGuessesOnValidationFaces) {
  REQUIRE_DATA();
  const auto config = tinyTreeConfig();
  const auto model = LandmarkTrainer2d(config).train(loadFaces(dataset::Split::Train, config.maxImages, config.mirror));
  ASSERT_FALSE(model.regressor.stages.front().trees.empty());
  EXPECT_TRUE(model.regressor.stages.front().ferns.empty());
  const auto faces = loadFaces(dataset::Split::Validation, 20, false);
  const auto errors = meanErrors(model, faces);
  EXPECT_LT(errors.regressed, 0.9 * errors.initial) << "initial " << errors.initial << " regressed " << errors.regressed;
  EXPECT_LT(errors.regressed, meanErrors(model, faces, 1).regressed);
  // The model file keeps the trees: the loaded model predicts the same, and writes the same bytes.
  const auto file = temporaryPath("trees.bin"), again = temporaryPath("trees_again.bin");
  model.save(file);
  const auto loaded = LandmarkModel2d::load(file);
  ASSERT_EQ(loaded.regressor.stages.front().trees.size(), model.regressor.stages.front().trees.size());
  for (const auto& face : loadFaces(dataset::Split::Validation, 3, false)) {
    const auto box = boundingBox(face.points);
    EXPECT_TRUE(loaded.predict(face.gray, box).isApprox(model.predict(face.gray, box), 1e-9));
  }
  loaded.save(again);
  EXPECT_EQ(fileBytes(file), fileBytes(again));
}

TEST(LandmarkRegressor, TreeTrainingIsDeterministicWhateverTheThreadCount) {
  REQUIRE_DATA();
  auto config = tinyTreeConfig();
  config.regressor.stages = 1;
  config.maxImages = 12;
  const auto faces = loadFaces(dataset::Split::Train, config.maxImages, true);
  config.regressor.threads = 1;
  const auto a = temporaryPath("trees_1.bin"), b = temporaryPath("trees_2.bin");
  LandmarkTrainer2d(config).train(faces).save(a);
  config.regressor.threads = 2;
  LandmarkTrainer2d(config).train(faces).save(b);
  EXPECT_EQ(fileBytes(a), fileBytes(b));
}

TEST(RegressionTree, ReachesItsLeavesBreadthFirst) {
  // Depth 2: the root tests point 0 against 1, its children (nodes 1 and 2) point 2 against 3
  // at thresholds 0 and 10. A test is true when I[first] − I[second] > threshold.
  RegressionTree tree;
  tree.nodes = {{0, 1, 0.0f}, {2, 3, 0.0f}, {2, 3, 10.0f}};
  const float leftLeft[] = {0, 5, 0, 5}, leftRight[] = {0, 5, 5, 0}, rightLeft[] = {5, 0, 5, 0},
              rightRight[] = {5, 0, 20, 0};
  EXPECT_EQ(tree.bin(leftLeft, 2), 0);
  EXPECT_EQ(tree.bin(leftRight, 2), 1);
  EXPECT_EQ(tree.bin(rightLeft, 2), 2);
  EXPECT_EQ(tree.bin(rightRight, 2), 3);
}

// The same four anchors for every estimate: the features read the same pixels of every image.
class FixedSquare : public ShapePlacement {
 public:
  AnchorPoints anchors(const Eigen::VectorXd&) const override {
    AnchorPoints square(4, 2);
    square << 10, 10, 50, 10, 50, 50, 10, 50;
    return square;
  }
};

// On a blank image every sample falls in the same bin. One in five of them has a target of 1,
// the rest 0: a mean leaf moves them all by 0.2, a median leaf leaves them where they are.
TEST(RegressorTrainer, MedianLeavesIgnoreAMinorityOfLargeTargets) {
  for (const bool median : {false, true}) {
    RegressorConfig config;
    config.stages = 1, config.fernsPerStage = 1, config.fernDepth = 2, config.featurePoints = 8;
    config.shrinkageBeta = 0, config.progress = false, config.threads = 1;
    config.medianLeaves = median;
    const std::vector<cv::Mat> images = {cv::Mat(64, 64, CV_8UC1, cv::Scalar(128))};
    const auto placement = std::make_shared<FixedSquare>();
    std::vector<TrainingSample> samples;
    for (int i = 0; i < 50; ++i)
      samples.push_back({0, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, i % 5 == 0 ? 1.0 : 0.0), placement});
    RegressorTrainer(config, images).train(samples);
    for (const auto& sample : samples) EXPECT_NEAR(sample.estimate[0], median ? 0.0 : 0.2, 1e-3) << (median ? "median" : "mean");
  }
}

TEST(LandmarkRegressor, RejectsUnusableTrainingInput) {
  LandmarkTrainer2d trainer(tinyConfig());
  EXPECT_THROW(trainer.train({}), std::invalid_argument);
  LabelledImage colour{"colour", cv::Mat(10, 10, CV_8UC3), Points2d::Random(68, 2)};
  EXPECT_THROW(trainer.train({colour, colour}), std::invalid_argument);
}

}  // namespace
}  // namespace dde::regression::testing

namespace dde::regression::testing {
namespace {

TEST(LandmarkRegressor, ReboxingStartsAgainFromThePredictionsBox) {
  if (!std::filesystem::exists(dataDir() / "faces")) GTEST_SKIP() << "no data folder";
  const auto& model = tinyModel();
  const auto face = loadFaces(dataset::Split::Validation, 1, false).front();
  const auto box = boundingBox(face.points);
  const auto once = model.predict(face.gray, box);
  EXPECT_TRUE(model.predictReboxed(face.gray, box, 1).isApprox(once));
  EXPECT_TRUE(model.predictReboxed(face.gray, box, 2).isApprox(model.predict(face.gray, boundingBox(once))));
}

}  // namespace
}  // namespace dde::regression::testing
