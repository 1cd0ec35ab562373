// Tests of the fitting module: synthetic recovery of known (f, u, e, R, t) from noisy
// landmarks up to ±60° yaw, shared identity over several images, the mirrored fit, fixed-camera
// re-fitting, real 300-W photos, the fit cache file and the statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <random>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/fitting/fit_report.h"
#include "nodes/fitting/fitting.h"

namespace fs = std::filesystem;
using namespace dde;
using dde::fitting::Fitter;
using dde::fitting::Observation;

namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kNoise = 0.5;  // synthetic landmark noise, pixels per axis (the figure)

// The fitter with its prior matched to the synthetic noise (the MAP estimate for this data).
fitting::FitOptions syntheticOptions() {
  fitting::FitOptions options;
  options.noisePixels = kNoise;
  return options;
}

// A 30-identity-mode model, built once from the ICT folder into the test's build folder. Not
// the default model file: the measured bounds below belong to this model, whatever
// `dde model build` last wrote (75 modes by default).
const face::FaceModel& model() {
  static const face::FaceModel instance = [] {
    const fs::path cached = fs::path(DDE_BINARY_DIR) / "tests" / "fitting" / "face_model_test.ddem";
    if (fs::exists(cached)) return face::FaceModel::load(cached);
    auto built = face::FaceModel::build(face::defaultIctFolder(), 30);
    fs::create_directories(cached.parent_path());
    built.save(cached);
    return built;
  }();
  return instance;
}

struct Truth {
  Eigen::VectorXd identity, expression;
  face::RigidPose pose;
  double focal = 800;
  Eigen::Vector2d principal{320, 240};
};

face::RigidPose headPose(double yaw, double pitch, double roll, const Eigen::Vector3d& translation) {
  face::RigidPose pose;
  pose.rotation = Eigen::AngleAxisd(roll * kDegree, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(yaw * kDegree, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(pitch * kDegree, Eigen::Vector3d::UnitX());
  pose.translation = translation;
  return pose;
}

Eigen::VectorXd someExpression(std::mt19937& random) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(model().expressionCount());
  const char* names[] = {"jawOpen", "mouthSmile_L", "mouthSmile_R", "browInnerUp_L", "eyeBlink_R", "mouthFunnel"};
  std::uniform_real_distribution<double> weight(0.1, 0.6);
  for (const char* name : names) {
    const int index = model().expressionIndex(name);
    if (index >= 0 && random() % 2) e(index) = weight(random);
  }
  return e;
}

Eigen::VectorXd someIdentity(std::mt19937& random, double spread = 0.8) {
  std::normal_distribution<double> normal(0, spread);
  Eigen::VectorXd u(model().identityCount());
  for (auto& value : u) value = normal(random);
  return u;
}

// The labelled landmarks a camera would see, with Gaussian noise of `noise` pixels per axis.
dataset::Landmarks render(const Truth& truth, double noise, std::mt19937& random) {
  face::LandmarkEvaluator evaluator(model(), truth.identity);
  auto landmarks = evaluator.evaluate(truth.expression, truth.pose, {truth.focal, truth.principal});
  std::normal_distribution<double> normal(0, noise);
  dataset::Landmarks points;
  for (int k = 0; k < dataset::kLandmarkCount; ++k)
    points.row(k) << landmarks.image(0, k) + normal(random), landmarks.image(1, k) + normal(random);
  return points;
}

double yawOf(const Eigen::Quaterniond& rotation) {
  // Yaw as the angle of the face's forward axis (model −z, towards the camera) in the x–z plane.
  const Eigen::Vector3d forward = rotation * Eigen::Vector3d(0, 0, -1);
  return std::atan2(-forward.x(), -forward.z()) / kDegree;
}

double angleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) / kDegree;
}

// Mean distance of the 68 model-space landmark points of two identities at the neutral
// expression with frontal bindings, centimetres: identity error as the landmarks see it.
double identityDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  face::LandmarkEvaluator ea(model(), a), eb(model(), b);
  auto bindings = ea.bindings({}, face::RigidPose{}, face::Camera{});
  Eigen::Matrix3Xd pa = ea.modelPoints(Eigen::VectorXd::Zero(model().expressionCount()), bindings);
  Eigen::Matrix3Xd pb = eb.modelPoints(Eigen::VectorXd::Zero(model().expressionCount()), bindings);
  // Remove the mean offset: a shift of the whole face is the translation's business.
  Eigen::Vector3d shift = (pa - pb).rowwise().mean();
  return ((pa - pb).colwise() - shift).colwise().norm().mean();
}

double meanAbs(const Eigen::VectorXd& v) { return v.cwiseAbs().mean(); }

// Mean |d_k| over the internal landmarks 17-67 (fixed vertices: no contour sampling).
double internalResidual(const fitting::ShapeFit& shape) {
  return shape.displacement.bottomRows(dataset::kLandmarkCount - 17).rowwise().norm().mean();
}

}  // namespace

// Synthetic recovery: landmarks of known (f, u, e, R, t) with 0.5 px noise, the face 30 cm
// from the camera (close enough for perspective to fix f). Bounds from measurement (printed).
struct Recovery {
  double internalResidual, residual, rotationError, meanExpressionError, maxExpressionError, focalRatio;
};

Recovery recover(double yaw, std::mt19937& random) {
  Truth truth;
  truth.identity = someIdentity(random);
  truth.expression = someExpression(random);
  truth.pose = headPose(yaw, 8, -4, {3, -2, 30});
  auto points = render(truth, kNoise, random);
  auto fit = Fitter(model(), syntheticOptions()).fit(Observation{points, truth.principal});
  const auto& shape = fit.shapes.front();
  Recovery r{internalResidual(shape), shape.meanResidual, angleBetween(shape.pose.rotation, truth.pose.rotation),
             meanAbs(shape.expression - truth.expression), (shape.expression - truth.expression).cwiseAbs().maxCoeff(),
             fit.focal / truth.focal};
  std::printf("yaw %+4.0f: internal residual %.2f px, residual %.2f px, rotation error %.2f deg, mean |de| %.3f, "
              "max |de| %.2f, f/f_true %.3f\n", yaw, r.internalResidual, r.residual, r.rotationError,
              r.meanExpressionError, r.maxExpressionError, r.focalRatio);
  EXPECT_TRUE((shape.expression.array() >= 0).all() && (shape.expression.array() <= 1).all());
  // D is exactly what is left: labelled minus projected.
  face::LandmarkEvaluator evaluator(model(), fit.identity);
  auto projected = evaluator.evaluate(shape.expression, shape.pose, {fit.focal, truth.principal}, &shape.bindings);
  for (int k = 0; k < dataset::kLandmarkCount; ++k)
    EXPECT_NEAR((points.row(k).transpose() - projected.image.col(k) - shape.displacement.row(k).transpose()).norm(), 0, 1e-6);
  return r;
}

// Up to ±30° yaw everything comes back: the internal landmarks' residual at the noise (mean
// |d| of 0.5 px Gaussian noise is 0.63 px), pose, expression, and f: within 10% frontal,
// within 20% turned (measured 1.05, 1.05, 1.16 for −30°, 0°, 30°).
TEST(SyntheticFit, RecoversEverythingUpToThirtyDegreesYaw) {
  std::mt19937 random(7);
  for (double yaw : {-30.0, 0.0, 30.0}) {
    SCOPED_TRACE("yaw " + std::to_string(yaw));
    auto r = recover(yaw, random);
    EXPECT_LT(r.internalResidual, 0.9);
    EXPECT_LT(r.residual, 2.2);  // the contour points add the silhouette sampling's jumps
    EXPECT_LT(r.rotationError, 2.0);
    // Measured 0.004-0.018 and 0.04-0.19: the low sparsity bar real photos need (fitting.h)
    // lets a little weight spread over look-alike shapes (0.005 / 0.15 with a bar of 100·σ²).
    EXPECT_LT(r.meanExpressionError, 0.025);
    EXPECT_LT(r.maxExpressionError, 0.25);
    EXPECT_NEAR(r.focalRatio, 1.0, yaw == 0 ? 0.10 : 0.20);
  }
}

// The expressions that move few landmarks a little — a smile, a blink, raised brows — come
// back as well as jawOpen at a photo's label noise (1% of the face size, the default prior's
// σ): the sparsity prior's bar is in noise standard deviations of each shape's own landmark
// motion. With a bar of w_s·σ² for every shape the fits of such a face had no smile and no
// blink (docs/expressions.md).
TEST(SyntheticFit, SmilesBlinksAndBrowsComeBackAtPhotoNoise) {
  std::mt19937 random(3);
  double smile = 0, blink = 0, brows = 0;
  constexpr int kTrials = 3;
  for (int trial = 0; trial < kTrials; ++trial) {
    Truth truth;
    truth.identity = someIdentity(random, 0.5);
    truth.expression = Eigen::VectorXd::Zero(model().expressionCount());
    const std::vector<std::pair<std::string, double>> shown = {
        {"mouthSmile_L", 0.6}, {"mouthSmile_R", 0.6}, {"eyeBlink_L", 0.7}, {"eyeBlink_R", 0.7}, {"browInnerUp_L", 0.6},
        {"browInnerUp_R", 0.6}};
    for (const auto& [name, weight] : shown) truth.expression(model().expressionIndex(name)) = weight;
    truth.pose = headPose(10.0 * (trial - 1), 5, 0, {1, -1, 40});
    const dataset::Landmarks clean = render(truth, 1e-9, random);
    const double faceSize = (clean.colwise().maxCoeff() - clean.colwise().minCoeff()).maxCoeff();
    const auto points = render(truth, 0.01 * faceSize, random);
    const auto fit = Fitter(model()).fit(Observation{points, truth.principal});
    const auto& e = fit.shapes.front().expression;
    auto pair = [&](const std::string& base) {
      return 0.5 * (e(model().expressionIndex(base + "_L")) + e(model().expressionIndex(base + "_R")));
    };
    std::printf("yaw %+3.0f: smile %.2f (truth 0.6), blink %.2f (0.7), inner brows %.2f (0.6)\n", 10.0 * (trial - 1),
                pair("mouthSmile"), pair("eyeBlink"), pair("browInnerUp"));
    smile += pair("mouthSmile") / kTrials;
    blink += pair("eyeBlink") / kTrials;
    brows += pair("browInnerUp") / kTrials;
    // The shapes the landmarks cannot tell stay at 0 (FaceModel::landmarkExpressionBounds).
    EXPECT_EQ(pair("eyeLookDown") + pair("eyeLookIn") + pair("cheekPuff"), 0.0);
  }
  // Measured (identity fitted too, noise 1% of the face size): smile 0.40, blink 0.61, brows
  // 0.45 on average; some of a smile goes to the identity's mouth width and to look-alikes.
  EXPECT_GT(smile, 0.3);
  EXPECT_GT(blink, 0.5);
  EXPECT_GT(brows, 0.3);
}

// At ±60° half the jaw line is hidden and the contour landmarks follow the silhouette: the
// internal landmarks still fit near the noise, pose and expression stay close, f does not
// (measured 1.15-1.75 × the truth).
TEST(SyntheticFit, SixtyDegreesYawFitsPoseAndExpressionButNotFocal) {
  std::mt19937 random(7);
  for (double yaw : {-60.0, 60.0}) {
    SCOPED_TRACE("yaw " + std::to_string(yaw));
    auto r = recover(yaw, random);
    EXPECT_LT(r.internalResidual, 2.0);
    EXPECT_LT(r.rotationError, 12.0);
    EXPECT_LT(r.meanExpressionError, 0.05);
  }
}

// Far away (3 m, a telephoto view) perspective is below the noise: f cannot be recovered
// from one image, but the landmarks still fit and the search says f is undetermined or
// lands far from the truth.
TEST(SyntheticFit, FocalIsUndeterminedFarAwayButLandmarksStillFit) {
  std::mt19937 random(11);
  Truth truth;
  truth.focal = 4000;
  truth.identity = someIdentity(random);
  truth.expression = someExpression(random);
  truth.pose = headPose(20, 0, 0, {0, 0, 300});
  auto points = render(truth, kNoise, random);
  auto fit = Fitter(model(), syntheticOptions()).fit(Observation{points, truth.principal});
  EXPECT_LT(internalResidual(fit.shapes.front()), 0.9);
  EXPECT_LT(fit.shapes.front().meanResidual, 1.3);  // measured 1.0
  EXPECT_LT(angleBetween(fit.shapes.front().pose.rotation, truth.pose.rotation), 5.0);
  // f/t_z (the image scale) is what the image fixes, within a few percent.
  const double scale = fit.focal / fit.shapes.front().pose.translation.z();
  EXPECT_NEAR(scale / (truth.focal / truth.pose.translation.z()), 1.0, 0.05);
}

// Several images of one person share u (and f): the shared identity is recovered.
TEST(SyntheticFit, SharedIdentityOverSeveralImagesRecoversIdentity) {
  std::mt19937 random(3);
  const Eigen::VectorXd identity = someIdentity(random, 1.0);
  std::vector<Observation> images;
  std::vector<Truth> truths;
  for (double yaw : {-40.0, 0.0, 40.0}) {
    Truth truth;
    truth.identity = identity;
    truth.expression = someExpression(random);
    truth.pose = headPose(yaw, -5, 3, {-2, 1, 50});
    truths.push_back(truth);
    images.push_back({render(truth, kNoise, random), truth.principal});
  }
  fitting::FitOptions options = syntheticOptions();
  options.focal = truths[0].focal;  // the camera known: isolate the identity question
  Fitter fitter(model(), options);
  auto group = fitter.fit(images);
  auto single = fitter.fit(images[1]);
  ASSERT_EQ(group.shapes.size(), 3u);
  const double groupError = identityDistance(group.identity, identity);
  const double singleError = identityDistance(single.identity, identity);
  const double meanFaceError = identityDistance(Eigen::VectorXd::Zero(identity.size()), identity);
  std::printf("identity error (mean landmark distance, cm): three images %.3f, one image %.3f, mean face %.3f\n",
              groupError, singleError, meanFaceError);
  // Measured: three images 0.091 cm, the frontal one alone 0.055 cm (with the σ²·w_s sparsity
  // prior of before: 0.103 / 0.100) — the landmarks of one frontal view at 0.5 px noise already
  // fix the 30 modes they can see; the turned views add the contour's ambiguity.
  EXPECT_LT(groupError, 0.5 * meanFaceError);
  EXPECT_LT(groupError, 2.0 * singleError);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(internalResidual(group.shapes[i]), 0.9);
    EXPECT_LT(group.shapes[i].meanResidual, 1.2);
    EXPECT_LT(angleBetween(group.shapes[i].pose.rotation, truths[i].pose.rotation), 3.0);
  }
}

// Known camera and identity (paper §5.2 re-fit, §4.2 first frame): only P is fitted.
TEST(SyntheticFit, FitShapeWithKnownCameraAndIdentity) {
  std::mt19937 random(5);
  Truth truth;
  truth.identity = someIdentity(random);
  truth.expression = someExpression(random);
  truth.pose = headPose(-25, 10, 0, {1, 2, 55});
  auto points = render(truth, kNoise, random);
  Fitter fitter(model(), syntheticOptions());
  auto shape = fitter.fitShape({points, truth.principal}, truth.identity, truth.focal);
  EXPECT_LT(internalResidual(shape), 0.8);
  EXPECT_LT(shape.meanResidual, 1.1);  // measured 0.85
  EXPECT_LT(angleBetween(shape.pose.rotation, truth.pose.rotation), 2.0);
  EXPECT_LT((shape.pose.translation - truth.pose.translation).norm(), 2.0);
  EXPECT_LT(meanAbs(shape.expression - truth.expression), 0.02);
  // Warm-started from the answer it stays there.
  auto again = fitter.fitShape({points, truth.principal}, truth.identity, truth.focal, &shape);
  EXPECT_LE(again.meanResidual, shape.meanResidual + 1e-3);
  EXPECT_THROW(fitter.fitShape({points, truth.principal}, Eigen::VectorXd::Zero(3), truth.focal, &shape),
               std::invalid_argument);
}

// Mirrored landmarks (with the mirrored principal point) give the mirrored fit: yaw and roll
// negated, _L/_R expressions swapped, the same focal length and residual.
TEST(MirroredFit, IsTheMirrorOfTheFit) {
  std::mt19937 random(13);
  Truth truth;
  truth.identity = someIdentity(random, 0.5);
  truth.expression = someExpression(random);
  truth.pose = headPose(35, 5, 6, {2, 0, 50});
  const int width = 640;
  auto points = render(truth, kNoise, random);
  Fitter fitter(model(), syntheticOptions());
  auto fit = fitter.fit({points, truth.principal});
  auto mirrored = fitter.fit({dataset::mirrorLandmarks(points, width), dataset::mirrorPoint(truth.principal, width)});
  const auto& a = fit.shapes.front();
  const auto& b = mirrored.shapes.front();
  const auto expected = fitting::mirrorPose(a.pose);
  EXPECT_LT(angleBetween(b.pose.rotation, expected.rotation), 3.0);
  EXPECT_NEAR(yawOf(b.pose.rotation), -yawOf(a.pose.rotation), 3.0);
  EXPECT_LT((b.pose.translation - expected.translation).norm(), 0.1 * a.pose.translation.z());
  EXPECT_LT(meanAbs(b.expression - fitting::mirrorExpression(model(), a.expression)), 0.04);
  EXPECT_NEAR(mirrored.focal / fit.focal, 1.0, 0.15);
  EXPECT_NEAR(b.meanResidual, a.meanResidual, 0.2);
  // The displacements are mirrored too (x negated, landmarks renumbered), up to the model's
  // asymmetry.
  const auto& permutation = dataset::mirrorPermutation();
  double mismatch = 0;
  for (int k = 0; k < dataset::kLandmarkCount; ++k)
    mismatch += (b.displacement.row(k) - Eigen::RowVector2d(-a.displacement(permutation[k], 0),
                                                            a.displacement(permutation[k], 1))).norm();
  EXPECT_LT(mismatch / dataset::kLandmarkCount, 0.5);
}

TEST(MirrorHelpers, SwapSidesAndReflectPose) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(model().expressionCount());
  e(model().expressionIndex("eyeBlink_L")) = 0.7;
  e(model().expressionIndex("jawOpen")) = 0.3;
  Eigen::VectorXd m = fitting::mirrorExpression(model(), e);
  EXPECT_DOUBLE_EQ(m(model().expressionIndex("eyeBlink_R")), 0.7);
  EXPECT_DOUBLE_EQ(m(model().expressionIndex("eyeBlink_L")), 0.0);
  EXPECT_DOUBLE_EQ(m(model().expressionIndex("jawOpen")), 0.3);
  EXPECT_TRUE(fitting::mirrorExpression(model(), m).isApprox(e));
  auto pose = headPose(30, 10, 5, {4, 1, 50});
  auto mirrored = fitting::mirrorPose(pose);
  EXPECT_NEAR(yawOf(mirrored.rotation), -yawOf(pose.rotation), 1e-9);
  EXPECT_DOUBLE_EQ(mirrored.translation.x(), -4);
  // Projecting a reflected point through the mirrored pose = reflecting its projection.
  const Eigen::Vector3d point(1.5, -2, 3);
  const Eigen::Vector3d reflected(-point.x(), point.y(), point.z());
  Eigen::Vector3d a = pose.rotation * point + pose.translation;
  Eigen::Vector3d b = mirrored.rotation * reflected + mirrored.translation;
  EXPECT_TRUE(b.isApprox(Eigen::Vector3d(-a.x(), a.y(), a.z()), 1e-12));
}

// Real 300-W photos: the first training faces by name. Bounds from measurement with a margin:
// `dde fit` on the whole training split and its mirrors (1,892 fits) gave |d_k|/IOD mean 5.5%,
// median 2.9%, internal points mean 2.8%, worst face 27.8%; these 12 faces 6.6%, 3.1%, worst
// 14.5%. The contour points dominate (turned faces, see fitting.h).
TEST(RealFit, TrainingPhotosFitWithinMeasuredBounds) {
  auto load = dataset::loadFolder(dataDir() / "faces");
  auto train = dataset::select(load.faces, dataset::Split::Train);
  ASSERT_GE(train.size(), 12u);
  train.resize(12);
  Fitter fitter(model());
  std::vector<fitting::FittedFace> fitted;
  for (const auto& face : train) {
    ASSERT_TRUE(face.principalPoint.has_value());
    auto fit = fitter.fit({face.points, *face.principalPoint});
    fitting::FittedFace out;
    out.name = face.name;
    out.points = face.points;
    out.focal = fit.focal;
    out.translation = fit.shapes[0].pose.translation;
    out.displacement = fit.shapes[0].displacement;
    fitted.push_back(out);
  }
  auto statistics = fitting::fitStatistics(fitted);
  EXPECT_LT(statistics.residualPercentIod.mean, 8.0);
  EXPECT_LT(statistics.residualPercentIod.median, 4.0);
  EXPECT_LT(statistics.internalPercentIod.mean, 4.0);
  EXPECT_LT(statistics.faceMeanPercentIod.max, 30.0);
}

TEST(RealFit, MirroredPhotoGivesMirroredFit) {
  auto load = dataset::loadFolder(dataDir() / "faces");
  auto train = dataset::select(load.faces, dataset::Split::Train);
  ASSERT_FALSE(train.empty());
  const auto& face = train.front();
  const int width = 400;  // any width: mirroring is exact in the landmarks
  Fitter fitter(model());
  auto fit = fitter.fit({face.points, *face.principalPoint});
  auto mirrored = fitter.fit({dataset::mirrorLandmarks(face.points, width), dataset::mirrorPoint(*face.principalPoint, width)});
  EXPECT_NEAR(yawOf(mirrored.shapes[0].pose.rotation), -yawOf(fit.shapes[0].pose.rotation), 4.0);
  EXPECT_NEAR(mirrored.shapes[0].meanResidual, fit.shapes[0].meanResidual, 0.3 * fit.shapes[0].meanResidual + 0.2);
}

TEST(Fitter, RejectsBadInput) {
  Fitter fitter(model());
  EXPECT_THROW(fitter.fit(std::vector<Observation>{}), std::invalid_argument);
  fitting::FitOptions options;
  options.identity = Eigen::VectorXd::Zero(model().identityCount() + 1);
  EXPECT_THROW(Fitter(model(), options).fit(Observation{}), std::invalid_argument);
}

namespace {

fitting::FitCache sampleCache() {
  fitting::FitCache cache;
  cache.identityCount = 3;
  cache.expressionCount = 2;
  for (int i = 0; i < 2; ++i) {
    fitting::FittedFace face;
    face.name = "afw/face_" + std::to_string(i);
    face.mirrored = i == 1;
    face.image = "/data/afw/face.jpg";
    face.imageWidth = 300 + i;
    face.imageHeight = 200;
    face.points.setRandom();
    face.principalPoint = {150.5, 99};
    face.focal = 812.5;
    face.identity = Eigen::Vector3d(0.1, -0.2, 0.3 + i);
    face.expression = Eigen::Vector2d(0.25, 1.0);
    face.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
    face.translation = {1, 2, 60};
    face.displacement.setRandom();
    face.bindings[3] = {{10, 11}, 0.25};
    face.meanResidual = 1.5;
    cache.faces.push_back(face);
  }
  return cache;
}

std::string readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

std::string loadError(const fs::path& file) {
  try {
    fitting::loadFitCache(file);
  } catch (const fitting::FitCacheError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

// Labels placed by a convention (each internal landmark moved off its vertex) on faces whose
// fits are known: the median offset over the fits is that convention, though a third of the
// faces smile; from a model that already has it, nothing is left to add.
TEST(FitCache, MedianLandmarkOffsetsFindTheLabellingConvention) {
  Eigen::Matrix3Xd convention = Eigen::Matrix3Xd::Zero(3, dataset::kLandmarkCount);
  for (int k = face::kContourLandmarkCount; k < dataset::kLandmarkCount; ++k)
    convention.col(k) << 0.2 * std::sin(k), 0.15 * std::cos(2.0 * k), 0;
  face::FaceModel labelled = model();
  labelled.setLandmarkOffsets(convention);
  std::mt19937 random(5);
  fitting::FitCache cache;
  for (int i = 0; i < 9; ++i) {
    Truth truth;
    truth.identity = someIdentity(random);
    truth.expression = Eigen::VectorXd::Zero(model().expressionCount());
    if (i % 3 == 0) truth.expression[model().expressionIndex("mouthSmile_L")] = 0.6;
    truth.pose = headPose(0, 0, 0, {2.0 * (i % 3) - 2, 1.0 * (i / 3) - 1, 40.0 + 5 * i});
    fitting::FittedFace face;
    face.name = "afw/synthetic_" + std::to_string(i);
    face.focal = truth.focal;
    face.principalPoint = truth.principal;
    face.identity = truth.identity;
    face.expression = truth.expression;
    face.rotation = truth.pose.rotation;
    face.translation = truth.pose.translation;
    const face::LandmarkEvaluator evaluator(labelled, truth.identity);
    const auto landmarks = evaluator.evaluate(truth.expression, truth.pose, {truth.focal, truth.principal});
    face.points = landmarks.image.transpose();
    face.bindings = landmarks.bindings;
    cache.faces.push_back(face);
  }
  const Eigen::Matrix3Xd found = fitting::medianLandmarkOffsets(model(), cache);
  EXPECT_LT((found - convention).cwiseAbs().maxCoeff(), 0.01) << "cm";
  EXPECT_TRUE(found.leftCols<face::kContourLandmarkCount>().isZero(0));
  EXPECT_LT((fitting::medianLandmarkOffsets(labelled, cache) - convention).cwiseAbs().maxCoeff(), 0.01);
}

TEST(FitCache, RoundTripsEveryField) {
  const fs::path file = fs::temp_directory_path() / ("dde_fit_cache_" + std::to_string(std::random_device{}()) + ".ddefit");
  auto cache = sampleCache();
  fitting::saveFitCache(file, cache);
  auto back = fitting::loadFitCache(file);
  fs::remove(file);
  ASSERT_EQ(back.faces.size(), 2u);
  EXPECT_EQ(back.identityCount, 3);
  EXPECT_EQ(back.expressionCount, 2);
  for (int i = 0; i < 2; ++i) {
    const auto &a = cache.faces[i], &b = back.faces[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.mirrored, b.mirrored);
    EXPECT_EQ(a.image, b.image);
    EXPECT_EQ(a.imageWidth, b.imageWidth);
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.principalPoint, b.principalPoint);
    EXPECT_EQ(a.focal, b.focal);
    EXPECT_EQ(a.identity, b.identity);
    EXPECT_EQ(a.expression, b.expression);
    EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
    EXPECT_EQ(a.translation, b.translation);
    EXPECT_EQ(a.displacement, b.displacement);
    EXPECT_EQ(a.bindings, b.bindings);
    EXPECT_EQ(a.meanResidual, b.meanResidual);
  }
}

TEST(FitCache, RejectsMissingTruncatedCorruptAndForeignFiles) {
  const fs::path file = fs::temp_directory_path() / ("dde_fit_cache_" + std::to_string(std::random_device{}()) + ".ddefit");
  EXPECT_NE(loadError(file).find("cannot open the fit cache"), std::string::npos);
  fitting::saveFitCache(file, sampleCache());
  const std::string bytes = readBytes(file);
  writeBytes(file, bytes.substr(0, bytes.size() - 10));
  EXPECT_NE(loadError(file).find("truncated"), std::string::npos) << loadError(file);
  std::string corrupt = bytes;
  corrupt[corrupt.size() / 2] ^= 0x40;
  writeBytes(file, corrupt);
  EXPECT_NE(loadError(file).find("corrupt"), std::string::npos) << loadError(file);
  std::string otherVersion = bytes;
  otherVersion[8] = 99;
  writeBytes(file, otherVersion);
  EXPECT_NE(loadError(file).find("format version 99"), std::string::npos) << loadError(file);
  writeBytes(file, "version: 1\nn_points: 68\n");
  EXPECT_NE(loadError(file).find("not a fit cache"), std::string::npos) << loadError(file);
  fs::remove(file);
}

TEST(FitStatistics, ReportsResidualsRelativeToEyeDistance) {
  fitting::FittedFace face;
  face.points.setZero();
  face.points.row(36) << 0, 0;
  face.points.row(45) << 50, 0;  // IOD 50 px
  face.displacement.setZero();
  face.displacement.col(0).setConstant(1.0);  // |d_k| = 1 px for every landmark
  face.displacement(0, 0) = 35.0;             // one outlier: 35 px
  face.focal = 1000;
  face.translation = {0, 0, 60};
  auto s = fitting::fitStatistics({face});
  EXPECT_EQ(s.faces, 1);
  EXPECT_DOUBLE_EQ(s.residualPixels.median, 1.0);
  EXPECT_DOUBLE_EQ(s.residualPixels.max, 35.0);
  EXPECT_DOUBLE_EQ(s.residualPixels.mean, (67 + 35) / 68.0);
  EXPECT_DOUBLE_EQ(s.residualPercentIod.median, 2.0);
  EXPECT_DOUBLE_EQ(s.focalOverSize.median, 1000 / 50.0);
  EXPECT_DOUBLE_EQ(s.distance.median, 60);
  EXPECT_NE(fitting::describe(s).find("|d_k| / IOD(36-45)"), std::string::npos);
  auto p = fitting::percentiles({4, 1, 3, 2});
  EXPECT_DOUBLE_EQ(p.median, 2.5);
  EXPECT_DOUBLE_EQ(p.min, 1);
  EXPECT_DOUBLE_EQ(p.mean, 2.5);
}
