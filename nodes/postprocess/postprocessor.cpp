#include "nodes/postprocess/postprocessor.h"

#include <LBFGSB.h>

#include "nodes/face_model/landmark_expressions.h"

#include <array>
#include <cmath>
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

// The inner-lip pairs (upper, lower) and the corners of signedMouthOpening.
constexpr std::array<std::array<int, 2>, 3> kInnerLipPairs{{{61, 67}, {62, 66}, {63, 65}}};
constexpr int kLeftCorner = 48, kRightCorner = 54;
constexpr int kFirstChinPoint = 5, kLastChinPoint = 11;  // iBUG 68: the chin contour between the jaw corners

// signedMouthOpening and its gradient over the 2 x 68 image coordinates (column-major, as the
// Jacobians' rows). O = q·Rc / (3|c|²), c = p54 − p48, R the quarter turn taking the corner line
// to the face's down, q = Σ (lower − upper).
double openingAndGradient(const Eigen::Matrix2Xd& p, Eigen::VectorXd* gradient) {
  const Eigen::Vector2d c = p.col(kRightCorner) - p.col(kLeftCorner);
  const double c2 = c.squaredNorm();
  if (gradient) gradient->setZero(2 * face::kLandmarkCount);
  if (!(c2 > 1e-12)) return 0;
  const Eigen::Vector2d rc(-c.y(), c.x());
  Eigen::Vector2d q = Eigen::Vector2d::Zero();
  for (const auto& [upper, lower] : kInnerLipPairs) q += p.col(lower) - p.col(upper);
  const double opening = q.dot(rc) / (3 * c2);
  if (gradient) {
    const Eigen::Vector2d dq = rc / (3 * c2);
    // d(q·Rc)/dc = Rᵀq; d(1/|c|²)/dc = −2c/|c|⁴.
    const Eigen::Vector2d dc = Eigen::Vector2d(q.y(), -q.x()) / (3 * c2) - 2 * opening * c / c2;
    for (const auto& [upper, lower] : kInnerLipPairs) {
      gradient->segment<2>(2 * lower) += dq;
      gradient->segment<2>(2 * upper) -= dq;
    }
    gradient->segment<2>(2 * kRightCorner) += dc;
    gradient->segment<2>(2 * kLeftCorner) -= dc;
  }
  return opening;
}

class Energy {
 public:
  Energy(const face::LandmarkEvaluator& evaluator, const face::Camera& camera,
         const face::LandmarkBindings& bindings, const Eigen::Matrix2Xd& landmarks,
         const Eigen::Quaterniond& chartRotation, const Eigen::VectorXd& regressed,
         const Eigen::VectorXd& regularization, const Eigen::VectorXd* temporalBase,
         const Eigen::VectorXd& temporal, double ridge, const Eigen::VectorXd& sparsity,
         const Eigen::VectorXd& pointWeights, std::optional<double> mouthOpening, double mouthWeight)
      : evaluator_(evaluator), camera_(camera), bindings_(bindings),
        target_(Eigen::Map<const Eigen::VectorXd>(landmarks.data(), 2 * face::kLandmarkCount)),
        chartRotation_(chartRotation), regressed_(regressed), regularization_(regularization),
        temporalBase_(temporalBase), temporal_(temporal), ridge_(ridge), sparsity_(sparsity),
        pointWeights_(pointWeights), mouthOpening_(mouthOpening), mouthWeight_(mouthWeight) {}

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& gradient) {
    const face::RigidPose pose = poseOf(x);
    const Eigen::VectorXd e = x.head(kE);
    const face::Landmarks projected = evaluator_.evaluate(e, pose, camera_, &bindings_);
    const Eigen::VectorXd residual =
        Eigen::Map<const Eigen::VectorXd>(projected.image.data(), 2 * face::kLandmarkCount) - target_;
    const face::LandmarkJacobians j = evaluator_.jacobians(e, pose, camera_, bindings_, false);

    // dE/d(image coordinates) of E_fit and E_mouth, then through the Jacobians.
    const Eigen::VectorXd weighted = pointWeights_.cwiseProduct(residual);
    double energy = weighted.dot(residual) + ridge_ * e.squaredNorm() + sparsity_.dot(e);
    Eigen::VectorXd imageGradient = 2 * weighted;
    if (mouthOpening_ && mouthWeight_ > 0) {
      Eigen::VectorXd openingGradient;
      const double gap = openingAndGradient(projected.image, &openingGradient) - *mouthOpening_;
      energy += mouthWeight_ * gap * gap;
      imageGradient += 2 * mouthWeight_ * gap * openingGradient;
    }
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
  std::optional<double> mouthOpening_;     // m of E_mouth
  double mouthWeight_;                     // w_mouth · W²: per unit of opening², pixels²
  Eigen::VectorXd best_;
  double bestEnergy_ = std::numeric_limits<double>::infinity();
};

}  // namespace

double signedMouthOpening(const Eigen::Matrix2Xd& landmarks) {
  if (landmarks.cols() != face::kLandmarkCount) return 0;
  return openingAndGradient(landmarks, nullptr);
}

PostProcessor::PostProcessor(const face::LandmarkEvaluator& evaluator, PostProcessOptions options)
    : evaluator_(evaluator), options_(options) {}

PostProcessResult PostProcessor::process(const tracking::ShapeVector& regressed,
                                         const Eigen::Matrix2Xd& landmarks, const face::Camera& camera,
                                         const face::LandmarkBindings& bindings,
                                         const tracking::ShapeVector* previous,
                                         const tracking::ShapeVector* beforePrevious,
                                         std::optional<double> mouthOpening) const {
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

  const bool mouthTerm = mouthOpening && std::isfinite(*mouthOpening) && options_.mouthWeight > 0;
  if (mouthTerm && options_.mouthShapeRegularizationWeight >= 0) {
    for (const char* name : {"jawOpen", "mouthUpperUp_L", "mouthUpperUp_R", "mouthLowerDown_L", "mouthLowerDown_R"}) {
      const int k = evaluator_.model().expressionIndex(name);
      regularization[k] = options_.mouthShapeRegularizationWeight * scaleSquared[k];
    }
  }

  // E_tm = ‖x_{t−2} − 2x_{t−1} + x‖²: keep the constant part.
  std::optional<Eigen::VectorXd> temporalBase;
  if (previous && beforePrevious && temporal.maxCoeff() > 0)
    temporalBase = toUnknowns(*beforePrevious, chart) - 2 * toUnknowns(*previous, chart);

  // The training fits' expression priors for a face of this size (fitting.h).
  const Eigen::Vector2d extent = landmarks.rowwise().maxCoeff() - landmarks.rowwise().minCoeff();
  const double faceSize = std::max(1.0, extent.maxCoeff()), sigma = options_.noiseFraction * faceSize;
  const Eigen::VectorXd sparsity =
      face::expressionSparsityWeights(evaluator_.model(), faceSize, sigma, options_.expressionSparsity);

  // E_mouth in pixels² of the mean inner-lip gap: the opening times the regressed corner distance.
  Eigen::VectorXd pointWeights = Eigen::VectorXd::Ones(2 * face::kLandmarkCount);
  pointWeights.segment(2 * kFirstChinPoint, 2 * (kLastChinPoint - kFirstChinPoint + 1))
      .setConstant(options_.chinWeight);
  double mouthWeight = 0;
  if (mouthTerm) {
    const double width = (landmarks.col(kRightCorner) - landmarks.col(kLeftCorner)).norm();
    mouthWeight = options_.mouthWeight * width * width;
    for (const auto& pair : kInnerLipPairs)
      for (const int k : pair) pointWeights.segment<2>(2 * k).setConstant(options_.innerLipWeight);
  }
  Energy energy(evaluator_, camera, bindings, landmarks, chart, target, regularization,
                temporalBase ? &*temporalBase : nullptr, temporal, sigma * sigma, sparsity, pointWeights,
                mouthOpening, mouthWeight);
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
