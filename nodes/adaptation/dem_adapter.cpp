#include "nodes/adaptation/dem_adapter.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace dde::adaptation {
namespace {

double faceSize(const dataset::Landmarks& points) {
  const Eigen::Vector2d extent = points.colwise().maxCoeff() - points.colwise().minCoeff();
  return std::max(1.0, extent.maxCoeff());
}

Eigen::VectorXd flatten(const dataset::Landmarks& points) {
  Eigen::VectorXd flat(2 * dataset::kLandmarkCount);
  for (int k = 0; k < dataset::kLandmarkCount; ++k) flat.segment<2>(2 * k) = points.row(k).transpose();
  return flat;
}

}  // namespace

DemAdapter::DemAdapter(const face::FaceModel& model, Calibration initial, AdapterOptions options)
    : model_(model), options_(options), fitter_(model), calibration_(std::move(initial)) {
  if (calibration_.identity.size() == 0) calibration_.identity = Eigen::VectorXd::Zero(model.identityCount());
  if (calibration_.identity.size() != model.identityCount())
    throw std::invalid_argument("the initial identity has " + std::to_string(calibration_.identity.size()) +
                                " coefficients, the face model " + std::to_string(model.identityCount()));
  if (!(calibration_.focal > 0)) throw std::invalid_argument("the initial focal length must be positive");
}

void DemAdapter::addKeyframe(const fitting::Observation& image, const fitting::ShapeFit& tracked) {
  keyframes_.push_back({image, tracked});
  adapt();
}

std::vector<Eigen::VectorXd> DemAdapter::keyframeVectors() const {
  std::vector<Eigen::VectorXd> vectors;
  vectors.reserve(keyframes_.size());
  for (const Keyframe& keyframe : keyframes_)
    vectors.push_back(KeyframeSelector::expressionRotationVector(keyframe.shape.pose.rotation, keyframe.shape.expression));
  return vectors;
}

void DemAdapter::setFocal(double focal) {
  if (!(focal > 0)) throw std::invalid_argument("the focal length must be positive");
  const double scale = focal / calibration_.focal;
  for (Keyframe& keyframe : keyframes_) keyframe.shape.pose.translation.z() *= scale;
  calibration_.focal = focal;
}

void DemAdapter::reset() {
  keyframes_.clear();
  calibration_.identity.setZero();
}

void DemAdapter::adapt() {
  solveIdentity();
  solveFocal();
  refitKeyframes();
  ++calibration_.steps;
}

void DemAdapter::solveIdentity() {
  const int n = model_.identityCount();
  double noise = 0;
  for (const Keyframe& keyframe : keyframes_) noise += options_.noiseFraction * faceSize(keyframe.image.points);
  noise /= static_cast<double>(keyframes_.size());
  Eigen::VectorXd& u = calibration_.identity;
  face::LandmarkEvaluator evaluator(model_, u);
  for (int iteration = 0; iteration < options_.identityIterations; ++iteration) {
    // Normal equations of the linearised residuals plus the prior σ²|u|².
    Eigen::MatrixXd normal = noise * noise * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd rightSide = -noise * noise * u;
    for (const Keyframe& keyframe : keyframes_) {
      const face::Camera camera{calibration_.focal, keyframe.image.principalPoint};
      const fitting::ShapeFit& shape = keyframe.shape;
      const face::Landmarks projected = evaluator.evaluate(shape.expression, shape.pose, camera, &shape.bindings);
      const Eigen::VectorXd residual =
          flatten(keyframe.image.points) - Eigen::Map<const Eigen::VectorXd>(projected.image.data(), projected.image.size());
      const face::LandmarkJacobians j = evaluator.jacobians(shape.expression, shape.pose, camera, shape.bindings, true);
      normal.noalias() += j.identity.transpose() * j.identity;
      rightSide.noalias() += j.identity.transpose() * residual;
    }
    u += normal.ldlt().solve(rightSide);
    evaluator.setIdentity(u);
  }
}

double DemAdapter::focalEnergy(double scale) const {
  const face::LandmarkEvaluator& evaluator = *evaluator_;
  double energy = 0;
  for (const Keyframe& keyframe : keyframes_) {
    const face::Camera camera{scale * calibration_.focal, keyframe.image.principalPoint};
    face::RigidPose pose = keyframe.shape.pose;
    pose.translation.z() *= scale;
    const face::Landmarks projected = evaluator.evaluate(keyframe.shape.expression, pose, camera, &keyframe.shape.bindings);
    for (int k = 0; k < face::kLandmarkCount; ++k)
      energy += (keyframe.image.points.row(k).transpose() - projected.image.col(k)).squaredNorm();
  }
  return energy;
}

void DemAdapter::solveFocal() {
  // Eq. 11 with the keyframes' poses fixed is solved by the focal length they were fitted
  // with: the fit already matched the face's image size f·X/Z, so f would never move. What
  // tells f apart is perspective: scaling f and the face's distance together (f → αf,
  // t_z → α·t_z) keeps the face's size and position but changes its foreshortening. So the
  // step minimises Eq. 10 over α (golden section on [1/2, 2]), then re-fitting follows.
  evaluator_ = std::make_unique<face::LandmarkEvaluator>(model_, calibration_.identity);
  const double golden = (std::sqrt(5.0) - 1) / 2;
  double low = std::log(0.5), high = std::log(2.0);
  double a = high - golden * (high - low), b = low + golden * (high - low);
  double energyA = focalEnergy(std::exp(a)), energyB = focalEnergy(std::exp(b));
  while (high - low > 1e-3) {  // α to 0.1%
    if (energyA < energyB) {
      high = b, b = a, energyB = energyA;
      a = high - golden * (high - low), energyA = focalEnergy(std::exp(a));
    } else {
      low = a, a = b, energyA = energyB;
      b = low + golden * (high - low), energyB = focalEnergy(std::exp(b));
    }
  }
  const double scale = std::exp(0.5 * (low + high));
  calibration_.focal *= scale;
  for (Keyframe& keyframe : keyframes_) keyframe.shape.pose.translation.z() *= scale;
}

void DemAdapter::refitKeyframes() {
  for (Keyframe& keyframe : keyframes_)
    keyframe.shape = fitter_.fitShape(keyframe.image, calibration_.identity, calibration_.focal, &keyframe.shape);
}

}  // namespace dde::adaptation
