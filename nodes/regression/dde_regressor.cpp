#include "nodes/regression/dde_regressor.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Geometry>

#include "framework/binary_io.h"

namespace dde::regression {

namespace {

constexpr int kLandmarks = face::kLandmarkCount;
constexpr int kExpressions = face::kExpressionCount;
const BinaryFormat kFileFormat{"DDECPR3D", DdeModel::kFormatVersion, "DDE regressor model", "retrain it with `dde train`"};

Eigen::Vector3d rotationVector(const Eigen::Quaterniond& rotation) {
  Eigen::AngleAxisd angleAxis(rotation.normalized());
  double angle = angleAxis.angle();
  Eigen::Vector3d axis = angleAxis.axis();
  if (angle > M_PI) angle -= 2 * M_PI;  // the shorter way round
  return axis * angle;
}

// Centroid-removed 2D shape divided by the face scale: what the nearest-shape search compares.
Eigen::Matrix2Xd normalisedShape(const Eigen::Matrix2Xd& points, double scale) {
  return (points.colwise() - points.rowwise().mean()) / scale;
}

}  // namespace

Eigen::VectorXd encodeShape(const tracking::ShapeVector& shape) {
  Eigen::VectorXd target(ShapeLayout::kSize);
  target.segment(ShapeLayout::kExpression, kExpressions) = shape.expression;
  target.segment<3>(ShapeLayout::kRotation) = rotationVector(shape.pose.rotation);
  target.segment<3>(ShapeLayout::kTranslation) = shape.pose.translation;
  target.segment(ShapeLayout::kDisplacement, 2 * kLandmarks) =
      Eigen::Map<const Eigen::VectorXd>(shape.displacements.data(), 2 * kLandmarks);
  return target;
}

tracking::ShapeVector decodeShape(const Eigen::VectorXd& target) {
  tracking::ShapeVector shape;
  shape.expression = target.segment(ShapeLayout::kExpression, kExpressions);
  shape.pose.rotation = face::rotationFromVector(target.segment<3>(ShapeLayout::kRotation));
  shape.pose.translation = target.segment<3>(ShapeLayout::kTranslation);
  shape.displacements = Eigen::Map<const Eigen::Matrix2Xd>(target.data() + ShapeLayout::kDisplacement, 2, kLandmarks);
  return shape;
}

TargetScales TargetScales::measure(const face::FaceModel& model, double displacementWeight, double expressionWeight) {
  const face::LandmarkEvaluator mean(model);
  const face::RigidPose frontal;
  const face::LandmarkBindings bindings = mean.bindings({}, frontal, face::Camera{});
  const Eigen::VectorXd neutralWeights = Eigen::VectorXd::Zero(kExpressions);
  const Eigen::Matrix3Xd neutral = mean.modelPoints(neutralWeights, bindings);
  TargetScales scales;
  scales.displacementWeight = displacementWeight;
  scales.radius = std::sqrt((neutral.colwise() - neutral.rowwise().mean()).colwise().squaredNorm().mean());
  scales.expression.resize(kExpressions);
  for (int j = 0; j < kExpressions; ++j) {
    Eigen::VectorXd e = neutralWeights;
    e(j) = 1.0;
    const double rms = std::sqrt((mean.modelPoints(e, bindings) - neutral).colwise().squaredNorm().mean());
    // Shapes no landmark sees (eyeLook*) would get a zero unit; 0.05 cm keeps their
    // (always-zero) targets finite without letting them dominate.
    scales.expression(j) = expressionWeight * std::max(rms, 0.05);
  }
  return scales;
}

double faceScale(const face::Camera& camera, const tracking::ShapeVector& shape) {
  return camera.focal / std::max(shape.pose.translation.z(), 1.0);
}

face::Camera stillPhotoCamera(const cv::Rect2d& faceBox, const cv::Size& image) {
  return {10.0 * std::max(faceBox.width, faceBox.height), {0.5 * (image.width - 1), 0.5 * (image.height - 1)}};
}

namespace {
// S = Π(R·model + t) + D for the model points B(u)·e.
Eigen::Matrix2Xd projectedLandmarks(const Eigen::Matrix3Xd& model, const face::Camera& camera,
                                    const tracking::ShapeVector& shape) {
  const Eigen::Matrix3d R = shape.pose.rotation.toRotationMatrix();
  Eigen::Matrix2Xd points(2, kLandmarks);
  for (int k = 0; k < kLandmarks; ++k) {
    const Eigen::Vector3d X = R * model.col(k) + shape.pose.translation;
    const double z = std::max(X.z(), 1e-3);  // a point behind the camera has no image; keep it finite
    points.col(k) = camera.focal * X.head<2>() / z + camera.principalPoint;
  }
  return points + shape.displacements;
}
}  // namespace

Eigen::Matrix2Xd shapeLandmarks(const face::LandmarkEvaluator& user, const face::Camera& camera,
                                const tracking::ShapeVector& shape, const face::LandmarkBindings& bindings) {
  return projectedLandmarks(user.modelPoints(shape.expression, bindings), camera, shape);
}

DdePlacement::DdePlacement(std::shared_ptr<const face::LandmarkEvaluator> user, face::Camera camera,
                           const face::LandmarkBindings& bindings, std::shared_ptr<const TargetScales> scales)
    : user_(std::move(user)), camera_(camera), landmarks_(user_->linearLandmarks(bindings)), scales_(std::move(scales)) {}

AnchorPoints DdePlacement::anchors(const Eigen::VectorXd& estimate) const {
  const tracking::ShapeVector shape = decodeShape(estimate);
  return projectedLandmarks(landmarks_.points(shape.expression), camera_, shape).transpose();
}

Eigen::VectorXd DdePlacement::unitsPerCentimetre(const Eigen::VectorXd& estimate) const {
  const double depth = std::max(estimate(ShapeLayout::kTranslation + 2), 1.0);
  const double scale = camera_.focal / depth;
  Eigen::VectorXd units(ShapeLayout::kSize);
  units.segment(ShapeLayout::kExpression, kExpressions) = scales_->expression;
  units.segment<3>(ShapeLayout::kRotation).setConstant(scales_->radius);
  units.segment<3>(ShapeLayout::kTranslation) << 1.0, 1.0, scales_->radius / depth;
  units.segment(ShapeLayout::kDisplacement, 2 * kLandmarks).setConstant(scales_->displacementWeight / scale);
  return units;
}

Eigen::Matrix2d DdePlacement::headRoll(const Eigen::VectorXd& estimate) const {
  // The image direction of the head's x axis: in-plane rotation of the face.
  const Eigen::Vector3d axis = face::rotationFromVector(estimate.segment<3>(ShapeLayout::kRotation)) * Eigen::Vector3d::UnitX();
  const double angle = std::atan2(axis.y(), axis.x());
  return Eigen::Rotation2Dd(angle).toRotationMatrix();
}

Eigen::VectorXd DdePlacement::toLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& delta) const {
  Eigen::VectorXd local = delta.cwiseProduct(unitsPerCentimetre(estimate));
  const Eigen::Matrix2d toHead = headRoll(estimate).transpose();
  local.segment<2>(ShapeLayout::kTranslation) = toHead * local.segment<2>(ShapeLayout::kTranslation);
  for (int k = 0; k < kLandmarks; ++k)
    local.segment<2>(ShapeLayout::kDisplacement + 2 * k) = toHead * local.segment<2>(ShapeLayout::kDisplacement + 2 * k);
  return local;
}

Eigen::VectorXd DdePlacement::fromLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& local) const {
  Eigen::VectorXd delta = local;
  const Eigen::Matrix2d toImage = headRoll(estimate);
  delta.segment<2>(ShapeLayout::kTranslation) = toImage * delta.segment<2>(ShapeLayout::kTranslation);
  for (int k = 0; k < kLandmarks; ++k)
    delta.segment<2>(ShapeLayout::kDisplacement + 2 * k) = toImage * delta.segment<2>(ShapeLayout::kDisplacement + 2 * k);
  return delta.cwiseQuotient(unitsPerCentimetre(estimate));
}

std::vector<tracking::ShapeVector> DdeModel::guesses(const tracking::ShapeVector& previous,
                                                     const face::LandmarkEvaluator& user, const face::Camera& camera,
                                                     int count) const {
  if (shapes.empty()) return {previous};
  count = std::clamp(count, 1, static_cast<int>(shapes.size()));
  const double scale = faceScale(camera, previous);
  if (shapeColumns_.cols() != static_cast<Eigen::Index>(shapes.size()))
    throw std::logic_error("DdeModel::guesses: indexShapes() was not called after the shapes changed");
  const Eigen::Matrix2Xf query = normalisedShape(
      shapeLandmarks(user, camera, previous, user.bindings(previous.expression, previous.pose, camera)), scale).cast<float>();
  const Eigen::VectorXf distance =
      (shapeColumns_.colwise() - query.reshaped()).colwise().squaredNorm().transpose();
  std::vector<std::size_t> order(shapes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::partial_sort(order.begin(), order.begin() + std::max(count - 1, 0), order.end(),
                    [&](std::size_t a, std::size_t b) { return distance[a] < distance[b]; });
  // The previous frame's shape vector itself is the first guess (measured: 6.03% → 5.84%
  // mean NME on the validation faces from the 2D landmarks' fit), the nearest shapes the rest.
  std::vector<tracking::ShapeVector> result{previous};
  result.reserve(count);
  for (int g = 0; g + 1 < count; ++g) {
    const TrainingShape& training = shapes[order[g]];
    tracking::ShapeVector guess;
    guess.expression = training.expression.cast<double>();
    guess.pose = previous.pose;
    guess.displacements = training.displacement.cast<double>() * scale;
    result.push_back(std::move(guess));
  }
  return result;
}

void DdeModel::indexShapes() {
  shapeColumns_.resize(2 * kLandmarks, static_cast<Eigen::Index>(shapes.size()));
  for (std::size_t i = 0; i < shapes.size(); ++i) shapeColumns_.col(static_cast<Eigen::Index>(i)) = shapes[i].shape.reshaped();
}

DdeModel::Result DdeModel::regress(const cv::Mat& gray, const tracking::ShapeVector& previous,
                                        const std::shared_ptr<const face::LandmarkEvaluator>& user,
                                        const face::Camera& camera, int count, int stageCount, bool parallel) const {
  const auto starts = guesses(previous, *user, camera, count < 0 ? defaultGuesses : count);
  // v_k are chosen from the guess and stay fixed through the stages (§4.1).
  std::vector<DdePlacement> placements;
  std::vector<const ShapePlacement*> placementOf;
  std::vector<Eigen::VectorXd> estimates;
  placements.reserve(starts.size());
  for (const tracking::ShapeVector& start : starts) {
    placements.emplace_back(user, camera, user->bindings(start.expression, start.pose, camera), scales);
    placementOf.push_back(&placements.back());
    estimates.push_back(encodeShape(start));
  }
  const std::vector<Eigen::VectorXd> results = regressor.applyAll(gray, placementOf, std::move(estimates), stageCount, parallel);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(ShapeLayout::kSize);
  AnchorPoints meanLandmarks = AnchorPoints::Zero(kLandmarks, 2);
  for (std::size_t g = 0; g < results.size(); ++g) {
    mean += results[g];
    meanLandmarks += placements[g].anchors(results[g]);
  }
  const double n = static_cast<double>(results.size());
  Result result{decodeShape(mean / n), meanLandmarks.transpose() / n};
  result.shape.expression = result.shape.expression.cwiseMax(0.0).cwiseMin(1.0);
  return result;
}

void DdeModel::save(const std::filesystem::path& file) const {
  BinaryWriter out;
  out.put(trainingFingerprint);
  out.put<std::int32_t>(identityCount);
  out.put<std::int32_t>(defaultGuesses);
  out.putArray(scales->expression.data(), static_cast<std::size_t>(scales->expression.size()));
  out.put(scales->radius);
  out.put(scales->displacementWeight);
  out.put<std::uint64_t>(shapes.size());
  for (const auto& s : shapes) {
    out.putArray(s.expression.data(), static_cast<std::size_t>(s.expression.size()));
    out.putArray(s.displacement.data(), static_cast<std::size_t>(s.displacement.size()));
    out.putArray(s.shape.data(), static_cast<std::size_t>(s.shape.size()));
  }
  regressor.save(out);
  writeBinaryFile(file, kFileFormat, out.bytes());
}

DdeModel DdeModel::load(const std::filesystem::path& file, const face::FaceModel* model) {
  const std::string payload = readBinaryFile(file, kFileFormat);
  BinaryReader in(payload, "model file " + file.string());
  DdeModel result;
  result.trainingFingerprint = in.get<std::uint64_t>("training fingerprint");
  result.identityCount = in.get<std::int32_t>("identity count");
  result.defaultGuesses = in.get<std::int32_t>("default guesses");
  if (result.defaultGuesses < 1 || result.defaultGuesses > 10000) in.fail("implausible default guess count");
  auto scales = std::make_shared<TargetScales>();
  const auto units = in.getVector<double>("expression units", kExpressions);
  if (units.size() != kExpressions) in.fail("expression units of the wrong size");
  scales->expression = Eigen::Map<const Eigen::VectorXd>(units.data(), kExpressions);
  scales->radius = in.get<double>("radius");
  scales->displacementWeight = in.get<double>("displacement weight");
  if (!(scales->radius > 0) || !(scales->expression.minCoeff() > 0) || !(scales->displacementWeight > 0))
    in.fail("non-positive target units");
  result.scales = scales;
  const auto shapeCount = in.get<std::uint64_t>("training shape count");
  if (shapeCount < 1 || shapeCount > 1000000) in.fail("implausible training shape count");
  auto readFloats = [&](float* values, std::size_t count, const char* what) {
    const auto read = in.getVector<float>(what, count);
    if (read.size() != count) in.fail(std::string("wrong number of values for ") + what);
    std::copy(read.begin(), read.end(), values);
  };
  result.shapes.resize(shapeCount);
  for (auto& s : result.shapes) {
    s.expression.resize(kExpressions);
    s.displacement.resize(2, kLandmarks);
    s.shape.resize(2, kLandmarks);
    readFloats(s.expression.data(), kExpressions, "training expression");
    readFloats(s.displacement.data(), 2 * kLandmarks, "training displacements");
    readFloats(s.shape.data(), 2 * kLandmarks, "training shape");
  }
  result.indexShapes();
  result.regressor = BoostedRegressor::load(in);
  if (result.regressor.targetDimension != ShapeLayout::kSize || result.regressor.anchorCount != kLandmarks)
    in.fail("the regressor is not a DDE shape-vector regressor");
  if (!in.atEnd()) in.fail("trailing bytes after the regressor");
  if (model && model->identityCount() != result.identityCount)
    throw BinaryFileError(file.string() + ": trained for a face model with " + std::to_string(result.identityCount) +
                          " identity modes, but the face model has " + std::to_string(model->identityCount()) +
                          " (retrain it, or build the face model it was trained with)");
  return result;
}

}  // namespace dde::regression
