#include "nodes/postprocess/postprocessor.h"

#include <LBFGSB.h>

#include "nodes/face_model/landmark_expressions.h"

#include <cmath>
#include <optional>
#include <limits>

namespace dde::postprocess {
namespace {

constexpr int kE = face::kExpressionCount;
constexpr int kUnknowns = kE + 6;  // e, ω, t

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Left Jacobian of SO(3): exp(ω + dω) ≈ exp(J_l(ω)·dω)·exp(ω). It converts the evaluator's
// rotation Jacobian (a left update at the current R) into one for this chart's ω.
Eigen::Matrix3d leftJacobian(const Eigen::Vector3d& omega) {
  const double theta = omega.norm();
  const Eigen::Matrix3d w = skew(omega);
  if (theta < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * w;
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(theta)) / t2 * w +
         (theta - std::sin(theta)) / (t2 * theta) * w * w;
}

// Rotation vector of q (the inverse of face::rotationFromVector).
Eigen::Vector3d rotationVector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd axisAngle(q.w() < 0 ? Eigen::Quaterniond(-q.coeffs()) : q);
  return axisAngle.angle() * axisAngle.axis();
}

// P as this chart's unknowns x = (e, ω, t) with R = exp(ω)·R̄.
Eigen::VectorXd toUnknowns(const tracking::ShapeVector& shape, const Eigen::Quaterniond& chartRotation) {
  Eigen::VectorXd x(kUnknowns);
  x.head(kE) = shape.expression;
  x.segment<3>(kE) = rotationVector(shape.pose.rotation * chartRotation.conjugate());
  x.tail<3>() = shape.pose.translation;
  return x;
}

constexpr int kFirstChinPoint = 5, kLastChinPoint = 11;  // iBUG 68: the chin contour between the jaw corners

class Energy {
 public:
  Energy(const face::LandmarkEvaluator& evaluator, const face::Camera& camera,
         const face::LandmarkBindings& bindings, const Eigen::Matrix2Xd& landmarks,
         const Eigen::Quaterniond& chartRotation, const Eigen::VectorXd& regressed,
         const Eigen::VectorXd& regularization, const Eigen::VectorXd* temporalBase,
         const Eigen::VectorXd& temporal, double ridge, const Eigen::VectorXd& sparsity,
         const Eigen::VectorXd& pointWeights)
      : evaluator_(evaluator), camera_(camera), bindings_(bindings),
        target_(Eigen::Map<const Eigen::VectorXd>(landmarks.data(), 2 * face::kLandmarkCount)),
        chartRotation_(chartRotation), regressed_(regressed), regularization_(regularization),
        temporalBase_(temporalBase), temporal_(temporal), ridge_(ridge), sparsity_(sparsity),
        pointWeights_(pointWeights) {}

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) {
    const face::RigidPose pose = poseOf(x);
    const Eigen::VectorXd e = x.head(kE);
    const face::Landmarks projected = evaluator_.evaluate(e, pose, camera_, &bindings_);
    const Eigen::VectorXd residual =
        Eigen::Map<const Eigen::VectorXd>(projected.image.data(), 2 * face::kLandmarkCount) - target_;
    const face::LandmarkJacobians j = evaluator_.jacobians(e, pose, camera_, bindings_, false);

    // dE/d(image coordinates) of E_fit, then through the Jacobians.
    const Eigen::VectorXd weighted = pointWeights_.cwiseProduct(residual);
    double energy = weighted.dot(residual) + ridge_ * e.squaredNorm() + sparsity_.dot(e);
    const Eigen::VectorXd imageGradient = 2 * weighted;
    gradient.resize(kUnknowns);
    gradient.head(kE) = j.expression.transpose() * imageGradient + 2 * ridge_ * e + sparsity_;
    gradient.segment<3>(kE) = leftJacobian(x.segment<3>(kE)).transpose() * (j.rotation.transpose() * imageGradient);
    gradient.tail<3>() = j.translation.transpose() * imageGradient;

    const Eigen::VectorXd toRegressed = x - regressed_;
    energy += toRegressed.cwiseProduct(regularization_).dot(toRegressed);
    gradient += 2 * regularization_.cwiseProduct(toRegressed);
    if (temporalBase_) {
      const Eigen::VectorXd secondDifference = x + *temporalBase_;
      energy += secondDifference.cwiseProduct(temporal_).dot(secondDifference);
      gradient += 2 * temporal_.cwiseProduct(secondDifference);
    }
    if (energy < bestEnergy_) {
      bestEnergy_ = energy;
      best_ = x;
    }
    return energy;
  }

  face::RigidPose poseOf(const Eigen::VectorXd& x) const {
    return {face::rotationFromVector(x.segment<3>(kE)) * chartRotation_, x.tail<3>()};
  }
  const Eigen::VectorXd& best() const { return best_; }
  double bestEnergy() const { return bestEnergy_; }

 private:
  const face::LandmarkEvaluator& evaluator_;
  const face::Camera& camera_;
  const face::LandmarkBindings& bindings_;
  Eigen::VectorXd target_;
  Eigen::Quaterniond chartRotation_;
  const Eigen::VectorXd& regressed_;
  const Eigen::VectorXd& regularization_;  // per unknown: w_reg × its landmark effect
  const Eigen::VectorXd* temporalBase_;
  const Eigen::VectorXd& temporal_;        // per unknown: w_tm × its landmark effect
  double ridge_;                           // σ² of the fits' |e|² prior
  const Eigen::VectorXd& sparsity_;        // λ of the fits' sparsity prior
  const Eigen::VectorXd& pointWeights_;    // per image coordinate, E_fit's weight
  Eigen::VectorXd best_;
  double bestEnergy_ = std::numeric_limits<double>::infinity();
};

}  // namespace

PostProcessor::PostProcessor(const face::LandmarkEvaluator& evaluator, PostProcessOptions options)
    : evaluator_(evaluator), options_(options) {}

PostProcessResult PostProcessor::process(const tracking::ShapeVector& regressed,
                                         const Eigen::Matrix2Xd& landmarks, const face::Camera& camera,
                                         const face::LandmarkBindings& bindings,
                                         const tracking::ShapeVector* previous,
                                         const tracking::ShapeVector* beforePrevious) const {
  if (landmarks.cols() != face::kLandmarkCount)
    throw std::invalid_argument("post-processing needs 68 landmarks, got " + std::to_string(landmarks.cols()));
  const Eigen::Quaterniond chart = regressed.pose.rotation.normalized();
  const Eigen::VectorXd target = toUnknowns(regressed, chart);

  // Each coordinate's landmark effect (its Jacobian column's squared norm: pixels² over the
  // 68 points per unit²) at the regressed shape, the same units as E_fit.
  const face::LandmarkJacobians j =
      evaluator_.jacobians(regressed.expression, {chart, regressed.pose.translation}, camera, bindings, false);
  Eigen::VectorXd scaleSquared(kUnknowns);
  scaleSquared.head(kE) = j.expression.colwise().squaredNorm().transpose();
  scaleSquared.segment<3>(kE) = j.rotation.colwise().squaredNorm().transpose();
  scaleSquared.tail<3>() = j.translation.colwise().squaredNorm().transpose();

  Eigen::VectorXd regularization = options_.regularizationWeight * scaleSquared;
  regularization.head(kE) = options_.expressionRegularizationWeight * scaleSquared.head(kE);
  Eigen::VectorXd temporal = options_.temporalWeight * scaleSquared;
  temporal.head(kE) = options_.expressionTemporalWeight * scaleSquared.head(kE);

  // E_tm = ‖x_{t−2} − 2x_{t−1} + x‖²: keep the constant part.
  std::optional<Eigen::VectorXd> temporalBase;
  if (previous && beforePrevious && temporal.maxCoeff() > 0)
    temporalBase = toUnknowns(*beforePrevious, chart) - 2 * toUnknowns(*previous, chart);

  // The training fits' expression priors for a face of this size (fitting.h).
  const Eigen::Vector2d extent = landmarks.rowwise().maxCoeff() - landmarks.rowwise().minCoeff();
  const double faceSize = std::max(1.0, extent.maxCoeff()), sigma = options_.noiseFraction * faceSize;
  const Eigen::VectorXd sparsity =
      face::expressionSparsityWeights(evaluator_.model(), faceSize, sigma, options_.expressionSparsity);

  Eigen::VectorXd pointWeights = Eigen::VectorXd::Ones(2 * face::kLandmarkCount);
  pointWeights.segment(2 * kFirstChinPoint, 2 * (kLastChinPoint - kFirstChinPoint + 1))
      .setConstant(options_.chinWeight);
  Energy energy(evaluator_, camera, bindings, landmarks, chart, target, regularization,
                temporalBase ? &*temporalBase : nullptr, temporal, sigma * sigma, sparsity, pointWeights);
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(kUnknowns, -std::numeric_limits<double>::infinity());
  Eigen::VectorXd upper = Eigen::VectorXd::Constant(kUnknowns, std::numeric_limits<double>::infinity());
  lower.head(kE).setZero();
  upper.head(kE) = evaluator_.model().landmarkExpressionBounds();
  Eigen::VectorXd x = target;
  x.head(kE) = x.head(kE).cwiseMax(0.0).cwiseMin(upper.head(kE));

  LBFGSpp::LBFGSBParam<double> parameters;
  parameters.max_iterations = options_.maxIterations;
  parameters.epsilon = 1e-4;
  parameters.epsilon_rel = 1e-6;
  LBFGSpp::LBFGSBSolver<double> solver(parameters);
  PostProcessResult result;
  double fx = 0;
  try {
    result.iterations = solver.minimize(energy, x, fx, lower, upper);
  } catch (const std::exception&) {
    // The line search gives up near a minimum it cannot improve: the best point seen stands.
    result.iterations = options_.maxIterations;
  }
  const Eigen::VectorXd& best = energy.best();
  result.energy = energy.bestEnergy();
  result.shape.expression = best.head(kE);
  result.shape.pose = energy.poseOf(best);
  const face::Landmarks projected = evaluator_.evaluate(result.shape.expression, result.shape.pose, camera, &bindings);
  result.shape.displacements = landmarks - projected.image;
  return result;
}

}  // namespace dde::postprocess
