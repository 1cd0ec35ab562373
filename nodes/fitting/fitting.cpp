#include "nodes/fitting/fitting.h"

#include "nodes/face_model/landmark_expressions.h"

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace dde::fitting {

namespace {

constexpr int kPoints = dataset::kLandmarkCount;
constexpr int kFirstInternal = face::kContourLandmarkCount;  // 0-16 contour, 17-67 internal

// Larger side of the landmark box: a face size that, unlike the eye distance, does not
// shrink when the head turns.
double faceSize(const dataset::Landmarks& points) {
  Eigen::Vector2d extent = points.colwise().maxCoeff() - points.colwise().minCoeff();
  return std::max(1.0, extent.maxCoeff());
}

// s as the 136-vector the Jacobians use (row 2k = x of landmark k, 2k+1 = y).
Eigen::VectorXd flatten(const dataset::Landmarks& points) {
  Eigen::VectorXd flat(2 * kPoints);
  for (int k = 0; k < kPoints; ++k) flat.segment<2>(2 * k) = points.row(k).transpose();
  return flat;
}

Eigen::VectorXd flatten(const Eigen::Matrix2Xd& image) {
  return Eigen::Map<const Eigen::VectorXd>(image.data(), image.size());
}

// Minimiser of q(x) = ½xᵀHx − gᵀx over the box lower ≤ x ≤ upper (±infinity for free
// variables), H symmetric positive definite: projected Newton with the active set of
// variables held at a bound by the gradient (Bertsekas 1982), Armijo backtracking along the
// projected path. A few iterations suffice for the ~90 variables of one image.
Eigen::VectorXd boxQuadratic(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& lower,
                             const Eigen::VectorXd& upper) {
  const int n = static_cast<int>(g.size());
  auto project = [&](const Eigen::VectorXd& x) { return x.cwiseMax(lower).cwiseMin(upper).eval(); };
  auto value = [&](const Eigen::VectorXd& x) { return 0.5 * x.dot(H * x) - g.dot(x); };
  Eigen::VectorXd x = project(Eigen::VectorXd::Zero(n));
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::VectorXd gradient = H * x - g;
    std::vector<int> free;
    for (int i = 0; i < n; ++i) {
      const bool heldLow = x(i) <= lower(i) && gradient(i) > 0;
      const bool heldHigh = x(i) >= upper(i) && gradient(i) < 0;
      if (!heldLow && !heldHigh) free.push_back(i);
    }
    if (free.empty()) break;
    const int m = static_cast<int>(free.size());
    Eigen::MatrixXd Hff(m, m);
    Eigen::VectorXd gf(m);
    for (int a = 0; a < m; ++a) {
      gf(a) = gradient(free[a]);
      for (int b = 0; b < m; ++b) Hff(a, b) = H(free[a], free[b]);
    }
    const Eigen::VectorXd stepFree = Hff.ldlt().solve(-gf);
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < m; ++a) step(free[a]) = stepFree(a);
    const double current = value(x);
    double alpha = 1;
    Eigen::VectorXd next = project(x + step);
    for (int halving = 0; halving < 30 && value(next) > current + 1e-4 * gradient.dot(next - x); ++halving) {
      alpha *= 0.5;
      next = project(x + alpha * step);
    }
    const double change = (next - x).cwiseAbs().maxCoeff();
    x = next;
    if (change < 1e-9) break;
  }
  return x;
}

struct ImageState {
  Eigen::VectorXd expression;
  face::RigidPose pose;
  face::LandmarkBindings bindings{};
};

struct State {
  Eigen::VectorXd identity;
  std::vector<ImageState> images;
};

// One fit of a group of images: the evaluator (holding u), the data and the energy terms.
class FitRun {
 public:
  FitRun(const face::FaceModel& model, const FitOptions& options, const std::vector<Observation>& images)
      : model_(model), options_(options), images_(images), evaluator_(model) {
    double meanSigma2 = 0;
    for (const auto& image : images_) {
      const double sigma =
          options_.noisePixels > 0 ? options_.noisePixels : options_.noiseFraction * faceSize(image.points);
      sigma2_.push_back(sigma * sigma);
      sparsity_.push_back(face::expressionSparsityWeights(model_, faceSize(image.points), sigma, options_.expressionSparsity));
      meanSigma2 += sigma * sigma;
      targets_.push_back(flatten(image.points));
    }
    identityWeight_ = options_.identityPriorScale * meanSigma2 / images_.size();
  }

  int count() const { return static_cast<int>(images_.size()); }
  face::Camera camera(int i, double focal) const { return {focal, images_[i].principalPoint}; }

  void useIdentity(const Eigen::VectorXd& identity) {
    if (identity.size() != evaluator_.identity().size() || identity != evaluator_.identity())
      evaluator_.setIdentity(identity);
  }

  // Labelled minus projected landmarks, as the 136-vector.
  Eigen::VectorXd residual(int i, const ImageState& image, double focal) const {
    auto landmarks = evaluator_.evaluate(image.expression, image.pose, camera(i, focal), &image.bindings);
    return targets_[i] - flatten(landmarks.image);
  }

  // The energy of one image. With `refresh` the contour vertices are re-selected for this
  // pose first and stored in `image` (the true energy); without, the bindings in `image` stay
  // frozen (a smooth function the Levenberg-Marquardt steps can follow: the re-selection is
  // discontinuous, a contour landmark can jump by many pixels for a tiny pose change).
  // `weights` (per residual row) serve the internal-landmarks-only start.
  double imageEnergy(int i, ImageState& image, double focal, bool refresh,
                     const Eigen::VectorXd* weights = nullptr) const {
    if (refresh) image.bindings = fittingBindings(i, image, focal);
    const Eigen::VectorXd r = residual(i, image, focal);
    double data = weights ? r.cwiseAbs2().dot(*weights) : r.squaredNorm();
    return data + expressionWeight(i) * image.expression.squaredNorm() + sparsity_[i].dot(image.expression);
  }

  // The vertex choice the fit works with for this pose: the model's own when sliding is off,
  // else slidingContourBindings (fitting.h).
  face::LandmarkBindings fittingBindings(int i, const ImageState& image, double focal) const {
    const auto cam = camera(i, focal);
    if (!sliding_) return evaluator_.bindings(image.expression, image.pose, cam);
    return slidingContourBindings(evaluator_, image.expression, image.pose, cam, images_[i].points);
  }

  double identityEnergy(const Eigen::VectorXd& identity) const {
    return options_.identity ? 0.0 : identityWeight() * identity.squaredNorm();
  }

  double energy(State& state, double focal, bool refresh) const {
    double total = identityEnergy(state.identity);
    for (int i = 0; i < count(); ++i) total += imageEnergy(i, state.images[i], focal, refresh);
    return total;
  }

  void reselectContour(int i, ImageState& image, double focal) const {
    image.bindings = fittingBindings(i, image, focal);
  }

  // Affine (scaled orthographic) fit of the mean-expression internal landmarks, turned into
  // a rotation and a translation at the distance where `focal` gives that scale. Returns the
  // scale in pixels per centimetre.
  double initialPose(int i, ImageState& image, double focal) const {
    image.expression = Eigen::VectorXd::Zero(model_.expressionCount());
    image.pose = face::RigidPose{};
    image.bindings = evaluator_.bindings(image.expression, image.pose, camera(i, focal));
    Eigen::Matrix3Xd model = evaluator_.modelPoints(image.expression, image.bindings);
    const int internal = kPoints - kFirstInternal;
    Eigen::MatrixXd design(internal, 4);
    Eigen::MatrixXd target(internal, 2);
    for (int k = 0; k < internal; ++k) {
      design.row(k) << model.col(kFirstInternal + k).transpose(), 1.0;
      target.row(k) = images_[i].points.row(kFirstInternal + k);
    }
    Eigen::MatrixXd affine = design.colPivHouseholderQr().solve(target).transpose();  // 2 x 4
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(affine.leftCols<3>(), Eigen::ComputeThinU | Eigen::ComputeThinV);
    Eigen::MatrixXd rows = svd.matrixU() * svd.matrixV().transpose();  // nearest orthonormal rows
    Eigen::Matrix3d rotation;
    rotation.row(0) = rows.row(0);
    rotation.row(1) = rows.row(1);
    rotation.row(2) = rotation.row(0).cross(rotation.row(1));
    const double scale = std::max(1e-6, svd.singularValues().mean());
    const double depth = focal / scale;
    image.pose.rotation = Eigen::Quaterniond(rotation).normalized();
    Eigen::Vector2d offset = (affine.col(3) - images_[i].principalPoint) / scale;
    image.pose.translation = Eigen::Vector3d(offset.x(), offset.y(), depth);
    // Pose on the internal landmarks only, then with the contour of that pose.
    Eigen::VectorXd internalOnly = Eigen::VectorXd::Ones(2 * kPoints);
    internalOnly.head(2 * kFirstInternal).setZero();
    poseStep(i, image, focal, 8, &internalOnly);
    reselectContour(i, image, focal);
    poseStep(i, image, focal, 4);
    return scale;
  }

  // Levenberg-Marquardt on (ω, t) with the contour vertices frozen.
  void poseStep(int i, ImageState& image, double focal, int iterations,
                const Eigen::VectorXd* weights = nullptr) const {
    const auto cam = camera(i, focal);
    double current = imageEnergy(i, image, focal, false, weights);
    double damping = 1e-3;
    for (int iteration = 0; iteration < iterations; ++iteration) {
      auto jacobians = evaluator_.jacobians(image.expression, image.pose, cam, image.bindings, false);
      Eigen::MatrixXd J(2 * kPoints, 6);
      J << jacobians.rotation, jacobians.translation;
      Eigen::VectorXd r = residual(i, image, focal);
      Eigen::MatrixXd JW = weights ? Eigen::MatrixXd(weights->asDiagonal() * J) : J;
      Eigen::Matrix<double, 6, 6> H = JW.transpose() * J;
      Eigen::Matrix<double, 6, 1> g = JW.transpose() * r;
      bool improved = false;
      for (int attempt = 0; attempt < 6 && !improved; ++attempt) {
        Eigen::Matrix<double, 6, 6> damped = H;
        damped.diagonal() += damping * H.diagonal().cwiseMax(1e-9);
        Eigen::Matrix<double, 6, 1> step = damped.ldlt().solve(g);
        ImageState trial = image;
        trial.pose.rotation = face::applyRotationUpdate(image.pose.rotation, step.head<3>());
        trial.pose.translation += step.tail<3>();
        if (step.allFinite() && trial.pose.translation.z() > 1.0) {  // stay in front of the camera
          const double energy = imageEnergy(i, trial, focal, false, weights);
          if (energy < current) {
            image = std::move(trial);
            improved = current - energy > 1e-9 * current;
            current = energy;
            damping = std::max(1e-7, damping / 3);
            if (!improved) return;  // converged
            break;
          }
        }
        damping *= 8;
      }
      if (!improved) return;
    }
  }

  // One Levenberg-Marquardt step on everything continuous at once — every image's (ω, t, e)
  // and the shared u — with the contour vertices frozen. Expression and identity enter
  // linearly (ICT's model is linear), so the damped Gauss-Newton model is accurate; the box
  // e ∈ [0,1] makes each step a bounded QP. Returns false when no step lowers the energy.
  bool jointStep(State& state, double focal, bool fitIdentity, double& damping) {
    constexpr int kPose = 6;
    const int expressions = model_.expressionCount();
    const int perImage = kPose + expressions;
    const int identities = fitIdentity ? model_.identityCount() : 0;
    const int n = perImage * count() + identities;
    const int u0 = perImage * count();
    const double current = energy(state, focal, false);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    Eigen::VectorXd lower = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
    Eigen::VectorXd upper = -lower;
    for (int i = 0; i < count(); ++i) {
      const auto& image = state.images[i];
      auto jacobians = evaluator_.jacobians(image.expression, image.pose, camera(i, focal), image.bindings, fitIdentity);
      Eigen::MatrixXd J(2 * kPoints, perImage);
      J << jacobians.rotation, jacobians.translation, jacobians.expression;
      const Eigen::VectorXd r = residual(i, image, focal);
      const int o = perImage * i;
      H.block(o, o, perImage, perImage).noalias() += J.transpose() * J;
      g.segment(o, perImage).noalias() += J.transpose() * r;
      const double lambda = expressionWeight(i);
      H.block(o + kPose, o + kPose, expressions, expressions).diagonal().array() += lambda;
      g.segment(o + kPose, expressions) -= lambda * image.expression;
      g.segment(o + kPose, expressions) -= 0.5 * sparsity_[i];  // ½ d/de of λ·e (e ≥ 0), as the rows above
      lower.segment(o + kPose, expressions) = -image.expression;
      upper.segment(o + kPose, expressions) = model_.landmarkExpressionBounds() - image.expression;
      if (fitIdentity) {
        const Eigen::MatrixXd& Ju = jacobians.identity;
        H.block(o, u0, perImage, identities).noalias() += J.transpose() * Ju;
        H.block(u0, u0, identities, identities).noalias() += Ju.transpose() * Ju;
        g.segment(u0, identities).noalias() += Ju.transpose() * r;
      }
    }
    if (fitIdentity) {
      H.block(u0, u0, identities, identities).diagonal().array() += identityWeight();
      g.segment(u0, identities) -= identityWeight() * state.identity;
      for (int i = 0; i < count(); ++i)
        H.block(u0, perImage * i, identities, perImage) = H.block(perImage * i, u0, perImage, identities).transpose();
    }
    for (int attempt = 0; attempt < 8; ++attempt) {
      Eigen::MatrixXd damped = H;
      damped.diagonal() += damping * H.diagonal().cwiseMax(1e-6);
      const Eigen::VectorXd step = boxQuadratic(damped, g, lower, upper);
      if (step.allFinite()) {
        State trial = state;
        bool valid = true;
        for (int i = 0; i < count(); ++i) {
          auto& image = trial.images[i];
          const int o = perImage * i;
          image.pose.rotation = face::applyRotationUpdate(image.pose.rotation, step.segment<3>(o));
          image.pose.translation += step.segment<3>(o + 3);
          image.expression = (image.expression + step.segment(o + kPose, expressions)).cwiseMax(0.0).cwiseMin(model_.landmarkExpressionBounds());
          valid = valid && image.pose.translation.z() > 1.0;  // stay in front of the camera
        }
        if (fitIdentity) trial.identity += step.segment(u0, identities);
        if (valid) {
          useIdentity(trial.identity);
          const double trialEnergy = energy(trial, focal, false);
          if (trialEnergy < current) {
            state = std::move(trial);
            damping = std::max(1e-7, damping / 3);
            return current - trialEnergy > 1e-10 * current;
          }
          useIdentity(state.identity);
        }
      }
      damping *= 6;
    }
    return false;
  }

  // Coordinate descent at a fixed focal length from `state`; returns the final (true) energy.
  // Rounds alternate the two blocks that cannot be optimised together: the contour vertex
  // choice (re-selected for the current pose) and the continuous unknowns (joint
  // Levenberg-Marquardt with that choice frozen). The best state by true energy is kept, and
  // the rounds end when it stops improving.
  // A fresh start (mean face, affine pose) first fits with the priors 1000×, 100×, 10×
  // stronger, so pose and the big shape changes settle before expression and identity may
  // explain details — without it a wrong early pose drives expressions to their bounds.
  double fitAtFocal(State& state, double focal, bool fitIdentity, bool fresh) {
    useIdentity(state.identity);
    sliding_ = options_.slidingContour;
    auto rounds = [&](int maxRounds) {
      State best = state;
      double bestEnergy = energy(best, focal, true);
      state = best;
      int worse = 0;
      for (int round = 0; round < maxRounds && worse < 2; ++round) {
        double damping = 1e-3;
        double previous = energy(state, focal, false);
        for (int step = 0; step < options_.maxSteps; ++step) {
          if (!jointStep(state, focal, fitIdentity, damping)) break;
          const double current = energy(state, focal, false);
          if (previous - current < options_.relativeTolerance * current) break;
          previous = current;
        }
        const double trueEnergy = energy(state, focal, true);  // re-selects the contour
        if (trueEnergy < bestEnergy * (1 - options_.relativeTolerance)) {
          best = state, bestEnergy = trueEnergy, worse = 0;
        } else {
          ++worse;
        }
      }
      state = std::move(best);
      useIdentity(state.identity);
      return bestEnergy;
    };
    if (fresh) {
      for (double relaxation : {1000.0, 100.0, 10.0}) {  // decades: measured on the synthetic tests
        relaxation_ = relaxation;
        rounds(2);
      }
    }
    relaxation_ = 1;
    sliding_ = options_.slidingContour;
    return rounds(options_.maxRounds);
  }

  // The result in the DDE model's own terms: the model's vertex choice for the fitted pose and
  // D = labelled − projected with it (what the regressor and the runtime reproduce).
  ShapeFit shapeFit(int i, ImageState image, double focal) const {
    image.bindings = evaluator_.bindings(image.expression, image.pose, camera(i, focal));
    ShapeFit shape;
    shape.expression = image.expression;
    shape.pose = image.pose;
    shape.bindings = image.bindings;
    Eigen::VectorXd r = residual(i, image, focal);
    double total = 0;
    for (int k = 0; k < kPoints; ++k) {
      shape.displacement.row(k) = r.segment<2>(2 * k).transpose();
      total += r.segment<2>(2 * k).norm();
    }
    shape.meanResidual = total / kPoints;
    return shape;
  }

 private:
  double expressionWeight(int i) const { return relaxation_ * options_.expressionPriorScale * sigma2_[i]; }
  double identityWeight() const { return relaxation_ * identityWeight_; }

  const face::FaceModel& model_;
  const FitOptions& options_;
  const std::vector<Observation>& images_;
  face::LandmarkEvaluator evaluator_;
  std::vector<double> sigma2_;
  std::vector<Eigen::VectorXd> sparsity_;  // λ of each image's sparsity prior
  std::vector<Eigen::VectorXd> targets_;
  double identityWeight_ = 0;
  double relaxation_ = 1;  // > 1 while a fresh fit is still finding its basin
  bool sliding_ = true;    // contour landmarks bound to the nearest silhouette point
};

// Scales the translations so every face keeps its image position and size at a new focal
// length (a warm start for the next f).
State rescaled(State state, double fromFocal, double toFocal) {
  for (auto& image : state.images) image.pose.translation *= toFocal / fromFocal;
  return state;
}

}  // namespace

Fitter::Fitter(const face::FaceModel& model, FitOptions options) : model_(&model), options_(std::move(options)) {}

Fit Fitter::fit(const std::vector<Observation>& images) const {
  if (images.empty()) throw std::invalid_argument("fitting needs at least one image");
  if (options_.identity && options_.identity->size() != model_->identityCount())
    throw std::invalid_argument("the fixed identity has " + std::to_string(options_.identity->size()) +
                                " coefficients, the face model " + std::to_string(model_->identityCount()));
  FitRun run(*model_, options_, images);
  const bool fitIdentity = !options_.identity;
  const Eigen::VectorXd startIdentity =
      options_.identity ? *options_.identity : Eigen::VectorXd::Zero(model_->identityCount());

  // A fresh start at focal f: mean identity, affine pose.
  auto freshState = [&](double focal, double* pixelsPerCm) {
    State state;
    state.identity = startIdentity;
    state.images.resize(images.size());
    run.useIdentity(startIdentity);
    double scale = 0;
    for (int i = 0; i < run.count(); ++i) scale += run.initialPose(i, state.images[i], focal);
    if (pixelsPerCm) *pixelsPerCm = scale / run.count();
    return state;
  };

  Fit result;
  State best;
  double bestFocal = 0, bestEnergy = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  auto consider = [&](State state, double focal, bool fresh) {
    const double energy = run.fitAtFocal(state, focal, fitIdentity, fresh);
    ++evaluations;
    if (energy < bestEnergy) bestEnergy = energy, bestFocal = focal, best = state;
    return std::make_pair(energy, std::move(state));
  };

  if (options_.focal) {
    consider(freshState(*options_.focal, nullptr), *options_.focal, true);
  } else {
    // The distance range gives the focal range through the affine scale (pixels per cm).
    double pixelsPerCm = 0;
    freshState(1000.0, &pixelsPerCm);  // scale is independent of the trial focal length
    const double logLow = std::log(pixelsPerCm * options_.minDistance);
    const double logHigh = std::log(pixelsPerCm * options_.maxDistance);
    // Coarse scan, each from a fresh start so no warm start carries a wrong basin.
    constexpr int kCoarse = 6;
    std::map<double, std::pair<double, State>> tried;  // log f → (energy, state)
    for (int c = 0; c < kCoarse; ++c) {
      const double logF = logLow + (logHigh - logLow) * c / (kCoarse - 1);
      tried.emplace(logF, consider(freshState(std::exp(logF), nullptr), std::exp(logF), true));
    }
    auto bestCoarse = std::min_element(tried.begin(), tried.end(),
                                       [](const auto& a, const auto& b) { return a.second.first < b.second.first; });
    const double step = (logHigh - logLow) / (kCoarse - 1);
    double a = std::max(logLow, bestCoarse->first - step), b = std::min(logHigh, bestCoarse->first + step);
    // Golden section on log f, each fit warm-started from the nearest f already tried.
    auto evaluate = [&](double logF) {
      auto nearest = tried.lower_bound(logF);
      if (nearest == tried.end() || (nearest != tried.begin() && logF - std::prev(nearest)->first < nearest->first - logF))
        nearest = std::prev(nearest);
      auto outcome = consider(rescaled(nearest->second.second, std::exp(nearest->first), std::exp(logF)), std::exp(logF), false);
      const double energy = outcome.first;
      tried.emplace(logF, std::move(outcome));
      return energy;
    };
    const double ratio = (std::sqrt(5.0) - 1) / 2;  // golden section
    double x1 = b - ratio * (b - a), x2 = a + ratio * (b - a);
    double f1 = evaluate(x1), f2 = evaluate(x2);
    while (b - a > std::log1p(options_.focalTolerance)) {
      if (f1 < f2) {
        b = x2, x2 = x1, f2 = f1;
        x1 = b - ratio * (b - a);
        f1 = evaluate(x1);
      } else {
        a = x1, x1 = x2, f1 = f2;
        x2 = a + ratio * (b - a);
        f2 = evaluate(x2);
      }
    }
    const double tolerance = 2 * std::log1p(options_.focalTolerance);
    result.focalAtBound = std::log(bestFocal) < logLow + tolerance || std::log(bestFocal) > logHigh - tolerance;
  }

  run.useIdentity(best.identity);
  result.identity = best.identity;
  result.focal = bestFocal;
  result.energy = bestEnergy;
  result.focalEvaluations = evaluations;
  for (int i = 0; i < run.count(); ++i) result.shapes.push_back(run.shapeFit(i, best.images[i], bestFocal));
  return result;
}

ShapeFit Fitter::fitShape(const Observation& image, const Eigen::VectorXd& identity, double focal,
                          const ShapeFit* start) const {
  FitOptions options = options_;
  options.identity = identity;
  options.focal = focal;
  if (!start) return Fitter(*model_, options).fit(image).shapes.front();
  if (identity.size() != model_->identityCount())
    throw std::invalid_argument("the identity has " + std::to_string(identity.size()) +
                                " coefficients, the face model " + std::to_string(model_->identityCount()));
  std::vector<Observation> images{image};
  FitRun run(*model_, options, images);
  State state;
  state.identity = identity;
  state.images = {ImageState{start->expression.cwiseMax(0.0).cwiseMin(model_->landmarkExpressionBounds()),
                              start->pose, start->bindings}};
  run.fitAtFocal(state, focal, false, false);
  return run.shapeFit(0, state.images[0], focal);
}

face::LandmarkBindings slidingContourBindings(const face::LandmarkEvaluator& evaluator, const Eigen::VectorXd& expression,
                                              const face::RigidPose& pose, const face::Camera& camera,
                                              const dataset::Landmarks& points) {
  face::LandmarkBindings bindings = evaluator.bindings(expression, pose, camera);
  // The silhouette as the chain of the vertices the contour samples lie between, in order.
  std::vector<int> chain;
  for (int k = 0; k < kFirstInternal; ++k)
    for (int vertex : bindings[k].vertex)
      if (chain.empty() || chain.back() != vertex) chain.push_back(vertex);
  if (chain.size() < 2 || chain.size() > static_cast<std::size_t>(kPoints)) return bindings;
  face::LandmarkBindings probe = bindings;
  for (std::size_t c = 0; c < chain.size(); ++c) probe[c] = {{chain[c], chain[c]}, 0.0};
  const Eigen::Matrix2Xd projected = evaluator.evaluate(expression, pose, camera, &probe).image;
  for (int k = 0; k < kFirstInternal; ++k) {
    const Eigen::Vector2d target = points.row(k).transpose();
    double bestDistance = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c + 1 < chain.size(); ++c) {
      const Eigen::Vector2d a = projected.col(c), b = projected.col(c + 1);
      const double length2 = (b - a).squaredNorm();
      const double t = length2 > 0 ? std::clamp((target - a).dot(b - a) / length2, 0.0, 1.0) : 0.0;
      const double distance = (a + t * (b - a) - target).squaredNorm();
      if (distance < bestDistance) {
        bestDistance = distance;
        bindings[k] = {{chain[c], chain[c + 1]}, t};
      }
    }
  }
  return bindings;
}

Eigen::VectorXd mirrorExpression(const face::FaceModel& model, const Eigen::VectorXd& expression) {
  Eigen::VectorXd mirrored = expression;
  const auto& names = model.expressionNames();
  for (int j = 0; j < static_cast<int>(names.size()); ++j) {
    const std::string& name = names[j];
    if (name.size() < 2 || name[name.size() - 2] != '_') continue;
    const char side = name.back();
    if (side != 'L' && side != 'R') continue;
    const int partner = model.expressionIndex(name.substr(0, name.size() - 1) + (side == 'L' ? 'R' : 'L'));
    if (partner >= 0) mirrored(partner) = expression(j);
  }
  return mirrored;
}

face::RigidPose mirrorPose(const face::RigidPose& pose) {
  // M·R·M with M = diag(−1, 1, 1) keeps rotations about x and negates those about y and z.
  face::RigidPose mirrored;
  const auto& q = pose.rotation;
  mirrored.rotation = Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
  mirrored.translation = Eigen::Vector3d(-pose.translation.x(), pose.translation.y(), pose.translation.z());
  return mirrored;
}

}  // namespace dde::fitting
