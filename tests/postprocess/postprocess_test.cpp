// Post-processing (paper §4.3) on synthetic frames made by the face model itself.
#include <gtest/gtest.h>

#include <random>

#include "nodes/postprocess/postprocessor.h"
#include "tests/face_model/test_model.h"

namespace dde::postprocess {
namespace {

using face::testing::testModel;

struct Scene {
  face::Camera camera{600.0, {320.0, 240.0}};
  tracking::ShapeVector truth;
  face::LandmarkBindings bindings;
  Eigen::Matrix2Xd landmarks;
};

Scene makeScene(const face::LandmarkEvaluator& evaluator) {
  Scene scene;
  const face::FaceModel& model = evaluator.model();
  scene.truth.expression.setZero();
  scene.truth.expression[model.expressionIndex("jawOpen")] = 0.4;
  scene.truth.expression[model.expressionIndex("eyeBlink_L")] = 0.7;
  scene.truth.expression[model.expressionIndex("mouthSmile_R")] = 0.5;
  scene.truth.pose.rotation = face::rotationFromVector({0.1, 0.35, -0.05});
  scene.truth.pose.translation = {2.0, -1.0, 55.0};
  const face::Landmarks landmarks = evaluator.evaluate(scene.truth.expression, scene.truth.pose, scene.camera);
  scene.bindings = landmarks.bindings;
  scene.landmarks = landmarks.image;
  return scene;
}

double rmsDisplacement(const tracking::ShapeVector& shape) {
  return std::sqrt(shape.displacements.colwise().squaredNorm().mean());
}

TEST(PostProcessor, AnExactRegressionStaysPut) {
  const face::LandmarkEvaluator evaluator(testModel());
  const Scene scene = makeScene(evaluator);
  const PostProcessResult result =
      PostProcessor(evaluator).process(scene.truth, scene.landmarks, scene.camera, scene.bindings);
  // Only E_fit's expression priors move it, by less than 0.01 (0.007 at the paper's weights).
  EXPECT_LT((result.shape.expression - scene.truth.expression).cwiseAbs().maxCoeff(), 1e-2);
  EXPECT_LT(result.shape.pose.rotation.angularDistance(scene.truth.pose.rotation), 1e-4);
  EXPECT_LT((result.shape.pose.translation - scene.truth.pose.translation).norm(), 1e-3);
  EXPECT_LT(rmsDisplacement(result.shape), 3e-2);
}

TEST(PostProcessor, ExpressionsAreBoundedAndTheFitBeatsClampingTheRegression) {
  const face::LandmarkEvaluator evaluator(testModel());
  const Scene scene = makeScene(evaluator);
  tracking::ShapeVector regressed = scene.truth;
  std::mt19937 random(3);
  std::normal_distribution<double> noise(0.0, 0.15);
  for (int i = 0; i < face::kExpressionCount; ++i) regressed.expression[i] += noise(random);
  regressed.expression[testModel().expressionIndex("jawOpen")] = 1.3;
  regressed.expression[testModel().expressionIndex("browDown_L")] = -0.4;
  regressed.pose.translation.z() += 1.5;

  const PostProcessResult result =
      PostProcessor(evaluator).process(regressed, scene.landmarks, scene.camera, scene.bindings);
  EXPECT_GE(result.shape.expression.minCoeff(), 0.0);
  EXPECT_LE(result.shape.expression.maxCoeff(), 1.0);
  // The paper's weights trust the regression five times more than the fit, so check the fit
  // on its own: without E_reg the landmarks are reached far better than by clamping.
  const PostProcessResult fitOnly = PostProcessor(evaluator, {.regularizationWeight = 0,
                                                                      .temporalWeight = 0,
                                                                      .expressionRegularizationWeight = 0,
                                                                      .expressionTemporalWeight = 0})
                                        .process(regressed, scene.landmarks, scene.camera, scene.bindings);
  EXPECT_GE(fitOnly.shape.expression.minCoeff(), 0.0);
  EXPECT_LE(fitOnly.shape.expression.maxCoeff(), 1.0);

  tracking::ShapeVector clamped = regressed;
  clamped.expression = regressed.expression.cwiseMax(0.0).cwiseMin(testModel().landmarkExpressionBounds());
  const Eigen::Matrix2Xd clampedProjection =
      evaluator.evaluate(clamped.expression, clamped.pose, scene.camera, &scene.bindings).image;
  clamped.displacements = scene.landmarks - clampedProjection;
  EXPECT_LT(rmsDisplacement(fitOnly.shape), 0.3 * rmsDisplacement(clamped));
  // A strong E_reg keeps the (bounded) regression.
  const PostProcessResult trusting = PostProcessor(evaluator, {.regularizationWeight = 1e4, .expressionRegularizationWeight = 1e4})
                                         .process(regressed, scene.landmarks, scene.camera, scene.bindings);
  EXPECT_LT((trusting.shape.expression - clamped.expression).cwiseAbs().maxCoeff(), 0.02);
  // D closes the gap exactly: S = projection + D.
  const Eigen::Matrix2Xd projection =
      evaluator.evaluate(result.shape.expression, result.shape.pose, scene.camera, &scene.bindings).image;
  EXPECT_LT((projection + result.shape.displacements - scene.landmarks).cwiseAbs().maxCoeff(), 1e-9);
}

// A regression that follows per-frame noise (pose jitter of ~3 mm and ~0.6°, landmarks
// consistent with it): without E_tm the output is the noisy pose itself; E_tm must calm it.
// With the paper's weights E_fit + 5·E_reg outweigh 1·E_tm, so the effect is modest
// (measured: ~19% less frame-to-frame motion).
TEST(PostProcessor, TheTemporalTermReducesJitter) {
  const face::LandmarkEvaluator evaluator(testModel());
  const Scene scene = makeScene(evaluator);
  auto jitter = [&](double temporalWeight) {
    PostProcessor processor(evaluator, {.temporalWeight = temporalWeight});
    std::mt19937 random(11);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<tracking::ShapeVector> outputs;
    double sum = 0;
    for (int frame = 0; frame < 30; ++frame) {
      tracking::ShapeVector regressed = scene.truth;
      regressed.pose.translation += 0.3 * Eigen::Vector3d(noise(random), noise(random), noise(random));
      regressed.pose.rotation = face::rotationFromVector(0.01 * Eigen::Vector3d(noise(random), noise(random), noise(random))) *
                                regressed.pose.rotation;
      const Eigen::Matrix2Xd landmarks =
          evaluator.evaluate(regressed.expression, regressed.pose, scene.camera, &scene.bindings).image;
      const auto* previous = outputs.size() >= 1 ? &outputs[outputs.size() - 1] : nullptr;
      const auto* beforePrevious = outputs.size() >= 2 ? &outputs[outputs.size() - 2] : nullptr;
      outputs.push_back(processor.process(regressed, landmarks, scene.camera, scene.bindings, previous, beforePrevious).shape);
      if (outputs.size() >= 2)
        sum += (outputs.back().pose.translation - outputs[outputs.size() - 2].pose.translation).norm();
    }
    return sum / 29;
  };
  const double without = jitter(0.0), with = jitter(1.0);
  EXPECT_LT(with, 0.9 * without) << "frame-to-frame translation change: " << with << " vs " << without;
}

// The landmarks show the jaw at 0.4 where the regression says 0.1: E_reg weighs each shape's
// landmark effect w_reg times, so the regression decides, but at the paper's 5 the fit moves the
// jaw about five times as far towards the landmarks as at 50 (the weight before the mouth was
// read from the pixels; measured 0.128 against 0.105).
TEST(PostProcessor, AtThePapersWeightTheLandmarksMoveTheJaw) {
  const face::LandmarkEvaluator evaluator(testModel());
  const int jaw = testModel().expressionIndex("jawOpen");
  const Scene scene = makeScene(evaluator);
  tracking::ShapeVector regressed = scene.truth;
  regressed.expression[jaw] = 0.1;
  const auto fitted = [&](double weight) {
    PostProcessOptions options;
    options.expressionRegularizationWeight = weight;
    return PostProcessor(evaluator, options).process(regressed, scene.landmarks, scene.camera, scene.bindings)
        .shape.expression[jaw];
  };
  std::printf("jawOpen fitted: %.3f at w_reg 5, %.3f at 50 (landmarks 0.4, regression 0.1)\n", fitted(5), fitted(50));
  EXPECT_EQ(PostProcessOptions{}.expressionRegularizationWeight, 5);
  EXPECT_GT(fitted(5) - 0.1, 3 * (fitted(50) - 0.1));
  EXPECT_LT(fitted(5), 0.2);
}

// Only the chin contour (5-11) shows the jaw at 0.4; every other point and the regression say
// 0.1. A higher chin weight makes the fit follow the moved chin points more closely (and opens
// the jaw a little further); the default 1 weighs them as any other point.
TEST(PostProcessor, TheChinWeightMakesTheFitFollowTheChinPoints) {
  const face::LandmarkEvaluator evaluator(testModel());
  const int jaw = testModel().expressionIndex("jawOpen");
  const Scene scene = makeScene(evaluator);
  tracking::ShapeVector regressed = scene.truth;
  regressed.expression[jaw] = 0.1;
  Eigen::Matrix2Xd landmarks =
      evaluator.evaluate(regressed.expression, regressed.pose, scene.camera, &scene.bindings).image;
  landmarks.middleCols(5, 7) = scene.landmarks.middleCols(5, 7);
  ASSERT_GT((landmarks - scene.landmarks).norm(), 0);
  const auto fit = [&](double chinWeight) {
    PostProcessOptions options;
    options.chinWeight = chinWeight;
    return PostProcessor(evaluator, options).process(regressed, landmarks, scene.camera, scene.bindings);
  };
  const auto chinResidual = [&](const PostProcessResult& r) {
    const Eigen::Matrix2Xd fitted =
        evaluator.evaluate(r.shape.expression, r.shape.pose, scene.camera, &scene.bindings).image;
    return (fitted.middleCols(5, 7) - landmarks.middleCols(5, 7)).norm();
  };
  const PostProcessResult plain = fit(1), chin = fit(10);
  // Measured: 15.9 -> 11.3 pixels, mostly through the pose (w_reg holds the jaw near 0.1).
  EXPECT_LT(chinResidual(chin), 0.8 * chinResidual(plain));
  EXPECT_GT(chin.shape.expression[jaw], plain.shape.expression[jaw] + 0.003);
  // The default weighs every point alike: the same fit as without the option.
  const PostProcessResult base = PostProcessor(evaluator).process(regressed, landmarks, scene.camera, scene.bindings);
  EXPECT_LT((plain.shape.expression - base.shape.expression).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(PostProcessor, RejectsAWrongLandmarkCount) {
  const face::LandmarkEvaluator evaluator(testModel());
  const Scene scene = makeScene(evaluator);
  EXPECT_THROW(PostProcessor(evaluator).process(scene.truth, Eigen::Matrix2Xd::Zero(2, 5), scene.camera, scene.bindings),
               std::invalid_argument);
}

}  // namespace
}  // namespace dde::postprocess
