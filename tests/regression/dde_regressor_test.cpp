// The DDE regressor: shape-vector layout and target units, the training pairs, a tiny training
// run (models/dde_tiny.yaml on a few fitted faces) that must reduce the landmark error of its
// guesses, the model file, and the runtime guesses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/fitting/fitting.h"
#include "nodes/training/dde_trainer.h"
#include "tests/face_model/test_model.h"
#include "tests/regression/test_faces.h"

namespace dde::regression {
namespace {

using face::testing::testModel;

DdeTrainingConfig tinyDdeConfig() {
  auto config = loadDdeTrainingConfig(std::filesystem::path(DDE_SOURCE_DIR) / "models/dde_tiny.yaml");
  config.regressor.progress = false;
  return config;
}

struct FittedFaces {
  fitting::FitCache cache;
  std::vector<cv::Mat> images;
};

// The first 24 training faces, fitted under a fixed camera (stillPhotoCamera) to keep
// the test fast; no mirrors.
const FittedFaces& fittedFaces() {
  static const FittedFaces faces = [] {
    FittedFaces result;
    if (!std::filesystem::exists(dataDir() / "faces")) return result;
    const auto load = dataset::loadFolder(dataDir() / "faces");
    auto train = dataset::select(load.faces, dataset::Split::Train);
    train.resize(std::min<std::size_t>(train.size(), 24));
    const face::FaceModel& model = testModel();
    result.cache.identityCount = model.identityCount();
    result.cache.expressionCount = model.expressionCount();
    for (const auto& face : train) {
      cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
      const face::Camera camera = stillPhotoCamera(boundingBox(face.points), gray.size());
      fitting::FitOptions options;
      options.focal = camera.focal;
      const fitting::Fitter fitter(model, options);
      fitting::Observation observation{face.points, camera.principalPoint};
      const fitting::Fit fit = fitter.fit(observation);
      fitting::FittedFace fitted;
      fitted.name = face.name;
      fitted.image = face.image;
      fitted.imageWidth = gray.cols;
      fitted.imageHeight = gray.rows;
      fitted.points = face.points;
      fitted.principalPoint = observation.principalPoint;
      fitted.focal = fit.focal;
      fitted.identity = fit.identity;
      fitted.expression = fit.shapes[0].expression;
      fitted.rotation = fit.shapes[0].pose.rotation;
      fitted.translation = fit.shapes[0].pose.translation;
      fitted.displacement = fit.shapes[0].displacement;
      fitted.bindings = fit.shapes[0].bindings;
      result.cache.faces.push_back(fitted);
      result.images.push_back(gray);
    }
    return result;
  }();
  return faces;
}

// Mean landmark error (pixels) of the samples' estimates against their truths.
double landmarkError(const std::vector<TrainingSample>& samples) {
  double sum = 0;
  for (const auto& s : samples)
    sum += (s.placement->anchors(s.estimate) - s.placement->anchors(s.truth)).rowwise().norm().mean();
  return sum / static_cast<double>(samples.size());
}

TEST(DdeRegressor, ShapeVectorsSurviveTheTargetLayout) {
  tracking::ShapeVector shape;
  shape.expression = Eigen::VectorXd::LinSpaced(face::kExpressionCount, 0.0, 1.0);
  shape.pose.rotation = face::rotationFromVector({0.1, -0.4, 0.05});
  shape.pose.translation = {1.5, -2.0, 55.0};
  shape.displacements = Eigen::Matrix2Xd::Random(2, face::kLandmarkCount);
  const tracking::ShapeVector back = decodeShape(encodeShape(shape));
  EXPECT_TRUE(back.expression.isApprox(shape.expression));
  EXPECT_LT(back.pose.rotation.angularDistance(shape.pose.rotation), 1e-12);
  EXPECT_TRUE(back.pose.translation.isApprox(shape.pose.translation));
  EXPECT_TRUE(back.displacements.isApprox(shape.displacements));
}

TEST(DdeRegressor, TargetUnitsAreCentimetresOfLandmarkMotion) {
  const face::FaceModel& model = testModel();
  const auto scales = std::make_shared<TargetScales>(TargetScales::measure(model, 0.3));
  // A face is ~15 cm wide: its landmarks lie a few cm from their centre; jawOpen moves them ~1 cm.
  EXPECT_GT(scales->radius, 3.0);
  EXPECT_LT(scales->radius, 10.0);
  const double jaw = scales->expression(model.expressionIndex("jawOpen"));
  EXPECT_GT(jaw, 0.2);
  EXPECT_LT(jaw, 3.0);
  EXPECT_GE(scales->expression.minCoeff(), 0.05);
  // w_E multiplies every expression unit and nothing else.
  const TargetScales weighted = TargetScales::measure(model, 0.3, 3.0);
  EXPECT_TRUE(weighted.expression.isApprox(3.0 * scales->expression));
  EXPECT_EQ(weighted.radius, scales->radius);

  auto user = std::make_shared<face::LandmarkEvaluator>(model, Eigen::VectorXd::Zero(model.identityCount()));
  tracking::ShapeVector shape;
  shape.pose.rotation = face::rotationFromVector({0.0, 0.0, 0.3});  // a tilted head
  const face::Camera camera{800, {320, 240}};
  const DdePlacement placement(user, camera, user->bindings(shape.expression, shape.pose, camera), scales);
  const Eigen::VectorXd estimate = encodeShape(shape);
  const Eigen::VectorXd delta = Eigen::VectorXd::Random(ShapeLayout::kSize);
  EXPECT_TRUE(placement.fromLocal(estimate, placement.toLocal(estimate, delta)).isApprox(delta, 1e-9));
  // One centimetre of displacement at the face is s = f / t_z pixels, and w_D local units.
  Eigen::VectorXd oneCentimetre = Eigen::VectorXd::Zero(ShapeLayout::kSize);
  oneCentimetre(ShapeLayout::kDisplacement) = 800.0 / 60.0;
  EXPECT_NEAR(placement.toLocal(estimate, oneCentimetre).segment<2>(ShapeLayout::kDisplacement).norm(), 0.3, 1e-9);
}

TEST(DdeRegressor, TrainingPairsReachTheLabelledLandmarks) {
  const auto& faces = fittedFaces();
  if (faces.cache.faces.empty()) GTEST_SKIP() << "no data folder " << dataDir();
  const DdeTrainer trainer(tinyDdeConfig(), testModel());
  const auto scales = std::make_shared<TargetScales>(TargetScales::measure(testModel(), 1.0));
  const auto samples = trainer.makeSamples(faces.cache, scales);
  ASSERT_EQ(samples.size(), faces.cache.faces.size() * tinyDdeConfig().pairsPerFace());
  double guessError = 0;
  for (const auto& s : samples) {
    // Every truth's landmarks are exactly the labelled ones, whatever its class changed.
    const AnchorPoints truth = s.placement->anchors(s.truth);
    const dataset::Landmarks& labelled = faces.cache.faces[s.image].points;
    EXPECT_LT((truth - labelled).rowwise().norm().maxCoeff(), 1e-6);
    guessError += (s.placement->anchors(s.estimate) - labelled).rowwise().norm().mean();
  }
  EXPECT_GT(guessError / static_cast<double>(samples.size()), 1.0) << "guesses should not start on the truth";
  // Deterministic for the seed.
  const auto again = trainer.makeSamples(faces.cache, scales);
  EXPECT_TRUE(again[7].estimate.isApprox(samples[7].estimate));
}

TEST(DdeRegressor, TinyTrainingReducesTheErrorOfItsGuesses) {
  const auto& faces = fittedFaces();
  if (faces.cache.faces.empty()) GTEST_SKIP() << "no data folder " << dataDir();
  const auto config = tinyDdeConfig();
  const DdeTrainer trainer(config, testModel());
  const DdeModel model = trainer.train(faces.cache, faces.images);
  ASSERT_EQ(static_cast<int>(model.regressor.stages.size()), config.regressor.stages + config.displacementStages);
  EXPECT_EQ(model.shapes.size(), faces.cache.faces.size());

  auto samples = trainer.makeSamples(faces.cache, model.scales);
  const double before = landmarkError(samples);
  for (auto& s : samples) s.estimate = model.regressor.apply(faces.images[s.image], *s.placement, s.estimate);
  const double after = landmarkError(samples);
  std::printf("tiny DDE regressor: landmark error of its guesses %.2f -> %.2f px\n", before, after);
  EXPECT_LT(after, 0.8 * before);

  // The model file: the same regressor back, and a damaged file named in the error.
  const auto file = testing::temporaryPath("dde_tiny.bin");
  model.save(file);
  const DdeModel loaded = DdeModel::load(file, &testModel());
  EXPECT_EQ(loaded.regressor.stages.size(), model.regressor.stages.size());
  EXPECT_EQ(loaded.shapes.size(), model.shapes.size());
  EXPECT_EQ(loaded.defaultGuesses, config.runtimeGuesses);
  const auto& s = samples.front();
  EXPECT_TRUE(loaded.regressor.apply(faces.images[s.image], *s.placement, s.truth)
                  .isApprox(model.regressor.apply(faces.images[s.image], *s.placement, s.truth)));
  {
    std::fstream damage(file, std::ios::in | std::ios::out | std::ios::binary);
    damage.seekp(200);
    damage.put('\x7f');
  }
  try {
    DdeModel::load(file);
    FAIL() << "a damaged model file loaded";
  } catch (const BinaryFileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

TEST(DdeRegressor, ResumedTrainingEqualsAnUninterruptedRun) {
  const auto& faces = fittedFaces();
  if (faces.cache.faces.empty()) GTEST_SKIP() << "no data folder " << dataDir();
  auto config = tinyDdeConfig();
  config.regressor.fernsPerStage = 10;
  const DdeTrainer trainer(config, testModel());
  const auto checkpoint = testing::temporaryPath("dde_resume.checkpoint");
  std::filesystem::remove(checkpoint);
  const DdeModel uninterrupted = trainer.train(faces.cache, faces.images, checkpoint);
  // An "interrupted" run: its checkpoint lost the last stage.
  DdeModel interrupted = DdeModel::load(checkpoint);
  ASSERT_EQ(interrupted.regressor.stages.size(), static_cast<std::size_t>(config.regressor.stages));
  interrupted.regressor.stages.pop_back();
  interrupted.save(checkpoint);
  ::testing::internal::CaptureStderr();
  const DdeModel resumed = trainer.train(faces.cache, faces.images, checkpoint);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("resuming from " + checkpoint.string() + " after stage " +
                                                        std::to_string(config.regressor.stages - 1)),
            std::string::npos);
  const auto a = testing::temporaryPath("dde_resumed.bin"), b = testing::temporaryPath("dde_uninterrupted.bin");
  resumed.save(a);
  uninterrupted.save(b);
  EXPECT_EQ(testing::fileBytes(a), testing::fileBytes(b));
  // A checkpoint of another configuration is ignored: the run starts over.
  auto other = config;
  other.regressor.seed += 1;
  ::testing::internal::CaptureStderr();
  const DdeModel fresh = DdeTrainer(other, testModel()).train(faces.cache, faces.images, checkpoint);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("ignoring checkpoint"), std::string::npos);
  fresh.save(a);
  EXPECT_NE(testing::fileBytes(a), testing::fileBytes(b));
  EXPECT_EQ(fresh.regressor.stages.size(), static_cast<std::size_t>(config.regressor.stages));
  for (const auto& file : {checkpoint, a, b}) std::filesystem::remove(file);
}

TEST(DdeRegressor, RuntimeRegressionStartsFromThePreviousFrame) {
  const auto& faces = fittedFaces();
  if (faces.cache.faces.empty()) GTEST_SKIP() << "no data folder " << dataDir();
  DdeModel model;
  model.scales = std::make_shared<TargetScales>(TargetScales::measure(testModel(), 1.0));
  for (const auto& face : faces.cache.faces)
    model.shapes.push_back({face.expression.cast<float>(), Eigen::Matrix2Xf::Zero(2, 68), Eigen::Matrix2Xf::Zero(2, 68)});
  model.indexShapes();
  const auto& face = faces.cache.faces.front();
  const tracking::ShapeVector previous{face.expression, {face.rotation, face.translation}, face.displacement.transpose()};
  auto user = std::make_shared<face::LandmarkEvaluator>(testModel(), face.identity);
  const auto guesses = model.guesses(previous, *user, {face.focal, face.principalPoint}, 5);
  ASSERT_EQ(guesses.size(), 5u);
  EXPECT_TRUE(guesses[0].displacements.isApprox(previous.displacements));  // the previous frame itself
  for (const auto& g : guesses) EXPECT_LT(g.pose.rotation.angularDistance(previous.pose.rotation), 1e-12);
  // Without stages the regression is the average of the guesses.
  const auto result = model.regress(faces.images.front(), previous, user, {face.focal, face.principalPoint}, 1);
  EXPECT_TRUE(result.shape.pose.translation.isApprox(previous.pose.translation));
}

TEST(DdeRegressor, ConfigurationErrorsNameTheFileAndTheKey) {
  const auto file = testing::temporaryPath("bad_dde.yaml");
  std::ofstream(file) << "model: dde\npairs:\n  rotaton: 5\n";
  try {
    loadDdeTrainingConfig(file);
    FAIL() << "a misspelt key was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": pairs.rotaton: unknown setting"), std::string::npos) << e.what();
  }
  std::ofstream(file) << "model: landmarks2d\n";
  EXPECT_THROW(loadDdeTrainingConfig(file), std::runtime_error);
  std::ofstream(file) << "model: dde\ntargets:\n  expression_weight: 0\n";
  EXPECT_THROW(loadDdeTrainingConfig(file), std::runtime_error);
  std::ofstream(file) << "model: dde\ntargets:\n  expression_weight: 3\n";
  const DdeTrainingConfig weighted = loadDdeTrainingConfig(file);
  EXPECT_EQ(weighted.expressionWeight, 3.0);
  EXPECT_NE(weighted.fingerprint(), DdeTrainingConfig{}.fingerprint());  // a checkpoint of w_E = 1 is not resumed
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace dde::regression
