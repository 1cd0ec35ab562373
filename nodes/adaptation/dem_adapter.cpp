#include "nodes/adaptation/dem_adapter.h"

#include "nodes/face_model/landmark_expressions.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dde::adaptation {
namespace {

constexpr int kPose = 6;  // ω, t

double faceSize(const dataset::Landmarks& points) {
  const Eigen::Vector2d extent = points.colwise().maxCoeff() - points.colwise().minCoeff();
  return std::max(1.0, extent.maxCoeff());
}

Eigen::VectorXd flatten(const dataset::Landmarks& points) {
  Eigen::VectorXd flat(2 * dataset::kLandmarkCount);
  for (int k = 0; k < dataset::kLandmarkCount; ++k) flat.segment<2>(2 * k) = points.row(k).transpose();
  return flat;
}

Eigen::Map<const Eigen::VectorXd> flatten(const Eigen::Matrix2Xd& image) {
  return Eigen::Map<const Eigen::VectorXd>(image.data(), image.size());
}

// The re-fit's options: the adapter's expression σ_e, the rest fitting's defaults.
fitting::FitOptions refitOptions(const AdapterOptions& options) {
  fitting::FitOptions fit;
  fit.noiseFraction = options.expressionNoiseFraction;
  fit.noisePixels = options.noisePixels;
  return fit;
}

}  // namespace

DemAdapter::DemAdapter(const face::FaceModel& model, Calibration initial, AdapterOptions options)
    : model_(model), options_(options), refitter_(model, refitOptions(options)), calibration_(std::move(initial)) {
  if (calibration_.identity.size() == 0) calibration_.identity = Eigen::VectorXd::Zero(model.identityCount());
  if (calibration_.identity.size() != model.identityCount())
    throw std::invalid_argument("the initial identity has " + std::to_string(calibration_.identity.size()) +
                                " coefficients, the face model " + std::to_string(model.identityCount()));
  if (!(calibration_.focal > 0)) throw std::invalid_argument("the initial focal length must be positive");
  if (options_.rounds < 1 || options_.iterations < 1)
    throw std::invalid_argument("adaptation needs at least one round and one iteration per step");
  if (options_.focalPrior < 0 || !(options_.focalSpread > 0))
    throw std::invalid_argument("the focal-length prior needs a focal length >= 0 and a positive spread");
}

void DemAdapter::addKeyframe(const fitting::Observation& image, const fitting::ShapeFit& tracked) {
  if (tracked.expression.size() != model_.expressionCount())
    throw std::invalid_argument("the tracked shape has " + std::to_string(tracked.expression.size()) +
                                " expression weights, the face model " + std::to_string(model_.expressionCount()));
  const double size = faceSize(image.points);
  const bool pixels = options_.noisePixels > 0;
  const double sigma = pixels ? options_.noisePixels : options_.noiseFraction * size;
  const double expressionSigma = pixels ? options_.noisePixels : options_.expressionNoiseFraction * size;
  keyframes_.push_back({image, tracked, tracked, flatten(image.points), sigma * sigma, expressionSigma * expressionSigma,
                        face::expressionSparsityWeights(model_, size, expressionSigma, options_.expressionSparsity)});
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
  for (Keyframe& keyframe : keyframes_) {
    keyframe.shape.pose.translation.z() *= scale;
    keyframe.solved.pose.translation.z() *= scale;
  }
  calibration_.focal = focal;
}

void DemAdapter::reset() {
  keyframes_.clear();
  calibration_.identity.setZero();
}

void DemAdapter::adapt() {
  for (int round = 0; round < options_.rounds; ++round) {
    rebindContours();
    solveJointly();
  }
  // Paper §5.2's re-fit of every keyframe's P under the new (u, f), with the fitting
  // module's priors — those of the shapes the tracker gives — so the selector compares like
  // with like (measured: with the solve's own, weaker sparsity the vectors differ from
  // tracked ones by more than the threshold and up to every frame became a keyframe).
  for (Keyframe& keyframe : keyframes_)
    keyframe.shape = refitter_.fitShape(keyframe.image, calibration_.identity, calibration_.focal, &keyframe.solved);
  ++calibration_.steps;
}

// The solve works with the fit's sliding contour (fitting::slidingContourBindings), not the
// model's own arc-length sampling: measured here, re-selecting that between rounds raised the
// energy and stalled f 7% short.
void DemAdapter::rebindContours() {
  const face::LandmarkEvaluator evaluator(model_, calibration_.identity);
  for (Keyframe& keyframe : keyframes_)
    keyframe.solved.bindings =
        fitting::slidingContourBindings(evaluator, keyframe.solved.expression, keyframe.solved.pose,
                                        {calibration_.focal, keyframe.image.principalPoint}, keyframe.image.points);
}

double DemAdapter::keyframeEnergy(const face::LandmarkEvaluator& evaluator, const Keyframe& keyframe,
                                  const fitting::ShapeFit& shape, double focal) const {
  const face::Camera camera{focal, keyframe.image.principalPoint};
  const face::Landmarks projected = evaluator.evaluate(shape.expression, shape.pose, camera, &shape.bindings);
  const double data = (keyframe.target - flatten(projected.image)).squaredNorm();
  return data + keyframe.expressionSigma2 * shape.expression.squaredNorm() + keyframe.sparsity.dot(shape.expression);
}

// Levenberg-Marquardt on all unknowns at once — the shared (u, log f) and every keyframe's
// (ω, t, e) — minimising
//   Σ_l [ |s_l − Π_f(R_l·B(u)e_l + t_l)|² + σ_e,l²|e_l|² + λ_l·e_l ] + σ̄²|u|² [+ the focal prior]
// with the contour vertices frozen. The keyframes' blocks meet only through the shared
// unknowns, so each step eliminates them (Schur complement) and costs linearly in the
// keyframes. e ∈ [0,1]: a weight at a bound that the gradient pushes outwards is held there
// for the step (an active-set form of the fitter's box QP); the others are clamped.
void DemAdapter::solveJointly() {
  const int identities = model_.identityCount();
  const int shared = identities + 1;  // u, log f
  const int expressions = model_.expressionCount();
  const int count = static_cast<int>(keyframes_.size());
  double priorWeight = 0;  // σ̄², as fitting::Fitter's identity prior
  for (const Keyframe& keyframe : keyframes_) priorWeight += keyframe.sigma2 / count;

  face::LandmarkEvaluator evaluator(model_, calibration_.identity);
  std::vector<fitting::ShapeFit> shapes;
  for (const Keyframe& keyframe : keyframes_) shapes.push_back(keyframe.solved);
  double focal = calibration_.focal;
  // The focal prior's weight per (log f)², and how far log f is from its centre.
  const double focalWeight =
      options_.focalPrior > 0 ? count * priorWeight / (options_.focalSpread * options_.focalSpread) : 0;
  auto focalOffset = [&](double f) { return options_.focalPrior > 0 ? std::log(f / options_.focalPrior) : 0.0; };
  auto totalEnergy = [&](const face::LandmarkEvaluator& at, const std::vector<fitting::ShapeFit>& trial, double f) {
    double energy = priorWeight * at.identity().squaredNorm() + focalWeight * focalOffset(f) * focalOffset(f);
    for (int l = 0; l < count; ++l) energy += keyframeEnergy(at, keyframes_[l], trial[l], f);
    return energy;
  };
  double energy = totalEnergy(evaluator, shapes, focal);

  // Per keyframe, over its free unknowns only — (ω, t) and the expression weights not held
  // at a bound (the sparsity prior keeps most at 0, so the blocks stay small).
  struct Block {
    std::vector<int> free;  // indices into (ω, t, e)
    Eigen::MatrixXd H, C;   // free x free, free x (u, log f)
    Eigen::VectorXd g;
  };
  std::vector<Block> blocks(count);
  double damping = 1e-3;
  for (int iteration = 0; iteration < options_.iterations; ++iteration) {
    Eigen::MatrixXd sharedH = Eigen::MatrixXd::Zero(shared, shared);
    Eigen::VectorXd sharedG = Eigen::VectorXd::Zero(shared);
    sharedH.topLeftCorner(identities, identities).diagonal().array() += priorWeight;
    sharedG.head(identities) -= priorWeight * evaluator.identity();
    sharedH(identities, identities) += focalWeight;
    sharedG[identities] -= focalWeight * focalOffset(focal);
    for (int l = 0; l < count; ++l) {
      const Keyframe& keyframe = keyframes_[l];
      const fitting::ShapeFit& shape = shapes[l];
      const face::Camera camera{focal, keyframe.image.principalPoint};
      const face::Landmarks projected = evaluator.evaluate(shape.expression, shape.pose, camera, &shape.bindings);
      const Eigen::VectorXd residual = keyframe.target - flatten(projected.image);
      const face::LandmarkJacobians j = evaluator.jacobians(shape.expression, shape.pose, camera, shape.bindings, true);
      // The translation as (t_x/t_z, t_y/t_z, log(t_z/f)): then f → αf with the face at α
      // times the distance — same image size and position, other foreshortening, the valley
      // along which f, the faces' distances and the identity's depth trade — is a straight
      // line in the unknowns, not a curve Levenberg-Marquardt would crawl along.
      const Eigen::Vector3d& t = shape.pose.translation;
      Eigen::Matrix3d translationChain = Eigen::Matrix3d::Zero();
      translationChain(0, 0) = translationChain(1, 1) = t.z();
      translationChain.col(2) = t;
      const Eigen::MatrixXd translationJ = j.translation * translationChain;
      Eigen::MatrixXd global(2 * face::kLandmarkCount, shared);
      global << j.identity, focal * j.focal + j.translation * t;  // d/d log f, t_z/f fixed
      // The expressions' gradient decides which weights stay at their bound for this step.
      const Eigen::VectorXd expressionG =
          j.expression.transpose() * residual -
          keyframe.expressionSigma2 * shape.expression - 0.5 * keyframe.sparsity;
      Block& b = blocks[l];
      b.free = {0, 1, 2, 3, 4, 5};
      for (int i = 0; i < expressions; ++i) {
        const double value = shape.expression[i], push = expressionG[i];
        const double upper = model_.landmarkExpressionBounds()[i];
        if (upper > 0 && !((value <= 0 && push < 0) || (value >= upper && push > 0))) b.free.push_back(kPose + i);
      }
      const int m = static_cast<int>(b.free.size());
      Eigen::MatrixXd local(2 * face::kLandmarkCount, m);
      local.leftCols<3>() = j.rotation;
      local.middleCols<3>(3) = translationJ;
      b.g.resize(m);
      b.g.head<kPose>() = local.leftCols<kPose>().transpose() * residual;
      for (int a = kPose; a < m; ++a) {
        local.col(a) = j.expression.col(b.free[a] - kPose);
        b.g[a] = expressionG[b.free[a] - kPose];
      }
      b.H.noalias() = local.transpose() * local;
      b.H.diagonal().tail(m - kPose).array() += keyframe.expressionSigma2;
      b.C.noalias() = local.transpose() * global;
      sharedH.selfadjointView<Eigen::Lower>().rankUpdate(global.transpose());
      sharedG.noalias() += global.transpose() * residual;
    }
    sharedH.triangularView<Eigen::StrictlyUpper>() = sharedH.transpose();

    bool accepted = false, converged = false;
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      Eigen::MatrixXd reduced = sharedH;
      reduced.diagonal() += damping * sharedH.diagonal().cwiseMax(1e-9);
      Eigen::VectorXd reducedG = sharedG;
      std::vector<Eigen::LDLT<Eigen::MatrixXd>> factors(count);
      for (int l = 0; l < count; ++l) {
        const Block& b = blocks[l];
        Eigen::MatrixXd H = b.H;
        H.diagonal() += damping * b.H.diagonal().cwiseMax(1e-9);
        factors[l].compute(H);
        const Eigen::MatrixXd solvedC = factors[l].solve(b.C);
        reduced.noalias() -= b.C.transpose() * solvedC;
        reducedG.noalias() -= solvedC.transpose() * b.g;
      }
      const Eigen::VectorXd sharedStep = reduced.ldlt().solve(reducedG);
      std::vector<fitting::ShapeFit> trial = shapes;
      bool valid = sharedStep.allFinite();
      for (int l = 0; l < count && valid; ++l) {
        const Block& b = blocks[l];
        const Eigen::VectorXd step = factors[l].solve(b.g - b.C * sharedStep);
        fitting::ShapeFit& shape = trial[l];
        shape.pose.rotation = face::applyRotationUpdate(shape.pose.rotation, step.head<3>());
        Eigen::Vector3d& t = shape.pose.translation;
        const double z = t.z() * std::exp(step[5] + sharedStep[identities]);
        t = Eigen::Vector3d(t.x() / t.z() + step[3], t.y() / t.z() + step[4], 1.0) * z;
        for (int a = kPose; a < static_cast<int>(b.free.size()); ++a) {
          double& weight = shape.expression[b.free[a] - kPose];
          weight = std::clamp(weight + step[a], 0.0, model_.landmarkExpressionBounds()[b.free[a] - kPose]);
        }
        valid = step.allFinite() && shape.pose.translation.z() > 1.0;  // in front of the camera
      }
      if (valid) {
        const face::LandmarkEvaluator trialEvaluator(model_, evaluator.identity() + sharedStep.head(identities));
        const double trialFocal = focal * std::exp(sharedStep[identities]);
        const double trialEnergy = totalEnergy(trialEvaluator, trial, trialFocal);
        if (trialEnergy < energy) {
          converged = energy - trialEnergy < options_.relativeTolerance * energy;
          accepted = true;
          shapes = std::move(trial);
          focal = trialFocal;
          energy = trialEnergy;
          evaluator.setIdentity(trialEvaluator.identity());
          damping = std::max(1e-7, damping / 3);
          break;
        }
      }
      damping *= 6;
    }
    if (!accepted || converged) break;
  }
  calibration_.identity = evaluator.identity();
  calibration_.focal = focal;
  for (int l = 0; l < count; ++l) keyframes_[l].solved = std::move(shapes[l]);
}

}  // namespace dde::adaptation
