#include "nodes/training/dde_trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "nodes/training/training_checkpoint.h"
#include "nodes/training/training_config_reader.h"

namespace dde::regression {

namespace {

constexpr int kLandmarks = face::kLandmarkCount;

Eigen::VectorXd paddedIdentity(const Eigen::VectorXd& fitted, int size) {
  Eigen::VectorXd u = Eigen::VectorXd::Zero(size);
  const Eigen::Index used = std::min<Eigen::Index>(fitted.size(), size);
  u.head(used) = fitted.head(used);  // the fit may use fewer (leading) modes than the model has
  return u;
}

tracking::ShapeVector fittedShape(const fitting::FittedFace& face) {
  tracking::ShapeVector shape;
  shape.expression = face.expression;
  shape.pose.rotation = face.rotation;
  shape.pose.translation = face.translation;
  shape.displacements = face.displacement.transpose();
  return shape;
}

face::Camera fittedCamera(const fitting::FittedFace& face) { return {face.focal, face.principalPoint}; }

}  // namespace

std::uint64_t DdeTrainingConfig::fingerprint() const {
  std::ostringstream text;
  text << "dde " << regressorSettingsText(regressor) << ' ' << rotationPairs << ' ' << translationPairs << ' '
       << expressionPairs << ' ' << identityPairs << ' ' << cameraPairs << ' ' << rotationSigma << ' '
       << translationSigma << ' ' << depthSigma << ' ' << focalSigma << ' ' << maxFaces << ' ' << regressor.stages << ' '
       << displacementWeight << ' ' << synthesizedExpressions << ' ' << synthesisSeed << ' ' << synthesizeSmiles << ' ' << synthesizeBrows;
  if (expressionWeight != 1.0) text << " e" << expressionWeight;  // older models' fingerprints stay
  text << synthesisCountsText(copies);
  return fnv1a64(text.str());
}

DdeTrainingConfig loadDdeTrainingConfig(const std::filesystem::path& file) {
  TrainingConfigReader reader(file);
  const YAML::Node& root = reader.root();
  if (!root.IsMap()) reader.fail("(top level)", "expected the keys model, regressor, pairs, runtime");
  reader.onlyKeys(root, "(top level)", {"model", "regressor", "targets", "pairs", "refinement", "synthesis", "runtime"});
  if (reader.modelKind() != "dde") reader.fail("model", "expected dde (this file trains the DDE regressor)");
  DdeTrainingConfig config;
  reader.readRegressor(root["regressor"], config.regressor);
  const auto targets = root["targets"];
  reader.onlyKeys(targets, "targets", {"displacement_weight", "expression_weight"});
  reader.read(targets, "targets", "displacement_weight", config.displacementWeight, 1e-3, 1);
  reader.read(targets, "targets", "expression_weight", config.expressionWeight, 1e-3, 100);
  const auto pairs = root["pairs"];
  reader.onlyKeys(pairs, "pairs", {"rotation", "translation", "expression", "identity", "camera", "rotation_sigma",
                                   "translation_sigma", "depth_sigma", "focal_sigma", "max_faces"});
  reader.read(pairs, "pairs", "rotation", config.rotationPairs, 0, 1000);
  reader.read(pairs, "pairs", "translation", config.translationPairs, 0, 1000);
  reader.read(pairs, "pairs", "expression", config.expressionPairs, 0, 1000);
  reader.read(pairs, "pairs", "identity", config.identityPairs, 0, 1000);
  reader.read(pairs, "pairs", "camera", config.cameraPairs, 0, 1000);
  if (config.pairsPerFace() == 0) reader.fail("pairs", "at least one class needs a positive pair count");
  reader.read(pairs, "pairs", "rotation_sigma", config.rotationSigma, 0, 1);
  reader.read(pairs, "pairs", "translation_sigma", config.translationSigma, 0, 20);
  reader.read(pairs, "pairs", "depth_sigma", config.depthSigma, 0, 1);
  reader.read(pairs, "pairs", "focal_sigma", config.focalSigma, 0, 1);
  reader.read(pairs, "pairs", "max_faces", config.maxFaces, 0, 1e9);
  const auto refinement = root["refinement"];
  reader.onlyKeys(refinement, "refinement", {"displacement_stages"});
  reader.read(refinement, "refinement", "displacement_stages", config.displacementStages, 0, 100);
  const auto synthesis = root["synthesis"];
  reader.onlyKeys(synthesis, "synthesis", {"expressions", "smiles", "brows", "profiles", "max_yaw", "max_pitch",
                                           "photometric", "occlusions", "seed"});
  readSynthesisCounts(reader, synthesis, config.copies);
  reader.read(synthesis, "synthesis", "expressions", config.synthesizedExpressions, 0, 20);
  reader.read(synthesis, "synthesis", "smiles", config.synthesizeSmiles, 0, 1);
  reader.read(synthesis, "synthesis", "brows", config.synthesizeBrows, 0, 1);
  if (config.synthesizedExpressions > 0 && !config.synthesizeSmiles && !config.synthesizeBrows)
    reader.fail("synthesis", "smiles or brows must be true when expressions is above 0");
  reader.read(synthesis, "synthesis", "seed", config.synthesisSeed, 0, 4e9);
  config.copies.seed = config.synthesisSeed;
  const auto runtime = root["runtime"];
  reader.onlyKeys(runtime, "runtime", {"guesses"});
  reader.read(runtime, "runtime", "guesses", config.runtimeGuesses, 1, 1000);
  return config;
}

std::vector<TrainingSample> DdeTrainer::makeSamples(const fitting::FitCache& fits,
                                                    const std::shared_ptr<const TargetScales>& scales) const {
  const auto& faces = fits.faces;
  const std::size_t n = faces.size();
  if (n < 2) throw std::invalid_argument("training needs at least two fitted faces");
  std::vector<std::shared_ptr<const face::LandmarkEvaluator>> users(n);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    users[i] = std::make_shared<face::LandmarkEvaluator>(*model_, paddedIdentity(faces[i].identity, model_->identityCount()));
  });
  // Each face's displacements in cm at the face, to lend to other faces' guesses.
  std::vector<Eigen::Matrix2Xd> lentDisplacements(n);
  for (std::size_t i = 0; i < n; ++i)
    lentDisplacements[i] = faces[i].displacement.transpose() / faceScale(fittedCamera(faces[i]), fittedShape(faces[i]));

  const int perFace = config_.pairsPerFace();
  std::vector<TrainingSample> samples(n * perFace);
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    // One generator per face, seeded by (seed, face): the pairs do not depend on threading.
    std::mt19937_64 rng(config_.regressor.seed * 1000003ull + i);
    std::uniform_int_distribution<std::size_t> pickOther(0, n - 2);
    auto other = [&] {
      const std::size_t j = pickOther(rng);
      return j >= i ? j + 1 : j;
    };
    std::normal_distribution<double> normal(0.0, 1.0);
    const tracking::ShapeVector truth = fittedShape(faces[i]);
    const int classEnds[5] = {config_.rotationPairs, config_.rotationPairs + config_.translationPairs,
                              config_.rotationPairs + config_.translationPairs + config_.expressionPairs,
                              perFace - config_.cameraPairs, perFace};
    for (int p = 0; p < perFace; ++p) {
      const int pairClass = static_cast<int>(std::upper_bound(classEnds, classEnds + 5, p) - classEnds);
      std::size_t user = i;
      face::Camera camera = fittedCamera(faces[i]);
      tracking::ShapeVector guess = truth;
      switch (pairClass) {
        case 0: {
          const Eigen::Vector3d delta(normal(rng), normal(rng), normal(rng));
          guess.pose.rotation = face::applyRotationUpdate(truth.pose.rotation, delta * config_.rotationSigma);
          break;
        }
        case 1:
          guess.pose.translation.x() += config_.translationSigma * normal(rng);
          guess.pose.translation.y() += config_.translationSigma * normal(rng);
          guess.pose.translation.z() *= std::exp(config_.depthSigma * normal(rng));
          break;
        case 2: guess.expression = faces[other()].expression; break;
        case 3: user = other(); break;
        default: camera.focal *= std::exp(config_.focalSigma * normal(rng)); break;
      }
      guess.displacements = lentDisplacements[other()] * faceScale(camera, guess);
      const face::LandmarkBindings bindings = users[user]->bindings(guess.expression, guess.pose, camera);
      // The truth keeps (e, R, t); its displacements take the labelled landmarks exactly
      // under this pair's identity, camera and vertex choice (as its placement computes them).
      const auto placement = std::make_shared<DdePlacement>(users[user], camera, bindings, scales);
      tracking::ShapeVector pairTruth = truth;
      pairTruth.displacements.setZero();
      pairTruth.displacements = faces[i].points.transpose() - placement->anchors(encodeShape(pairTruth)).transpose();
      TrainingSample& sample = samples[i * perFace + p];
      sample.image = static_cast<int>(i);
      sample.estimate = encodeShape(guess);
      sample.truth = encodeShape(pairTruth);
      sample.placement = placement;
    }
  });
  return samples;
}

DdeModel DdeTrainer::train(const fitting::FitCache& fits, const std::vector<cv::Mat>& images,
                           const std::filesystem::path& checkpoint) const {
  if (images.size() != fits.faces.size()) throw std::invalid_argument("one image per fitted face is needed");
  std::uint64_t fingerprint = config_.fingerprint();
  for (const auto& face : fits.faces) fingerprint = fnv1a64(std::to_string(fingerprint) + face.name + (face.mirrored ? "#m" : ""));

  DdeModel model;
  model.trainingFingerprint = fingerprint;
  model.defaultGuesses = config_.runtimeGuesses;
  model.identityCount = model_->identityCount();
  model.scales = std::make_shared<TargetScales>(TargetScales::measure(*model_, config_.displacementWeight, config_.expressionWeight));
  for (const auto& face : fits.faces) {
    const tracking::ShapeVector shape = fittedShape(face);
    const double scale = faceScale(fittedCamera(face), shape);
    const Eigen::Matrix2Xd points = face.points.transpose();
    TrainingShape stored;
    stored.expression = face.expression.cast<float>();
    stored.displacement = (shape.displacements / scale).cast<float>();
    stored.shape = ((points.colwise() - points.rowwise().mean()) / scale).cast<float>();
    model.shapes.push_back(std::move(stored));
  }
  model.indexShapes();

  BoostedRegressor partial = resumableStages<DdeModel>(checkpoint, fingerprint, "fit cache");

  tbb::global_control threadLimit(tbb::global_control::max_allowed_parallelism, config_.regressor.threads);
  auto samples = makeSamples(fits, model.scales);
  if (config_.regressor.progress)
    std::fprintf(stderr, "[train] %zu fitted faces, %zu guess-truth pairs (%d per face), %d stages x %d %s (depth %d)\n",
                 fits.faces.size(), samples.size(), config_.pairsPerFace(), config_.regressor.stages,
                 config_.regressor.fernsPerStage, learnerName(config_.regressor.learner),
                 config_.regressor.fernDepth);
  RegressorConfig regressorConfig = config_.regressor;
  regressorConfig.stages += config_.displacementStages;
  RegressorTrainer trainer(regressorConfig, images);
  bool displacementTruths = false;
  const auto retarget = [&](int stage, std::vector<TrainingSample>& pairs) {
    if (stage < config_.regressor.stages || displacementTruths) return;
    // From here on the truth keeps each pair's current (e, R, t) and takes the
    // displacements that reach the labelled landmarks from there.
    tbb::parallel_for(std::size_t{0}, pairs.size(), [&](std::size_t i) {
      TrainingSample& pair = pairs[i];
      Eigen::VectorXd truth = pair.estimate;
      truth.segment(ShapeLayout::kDisplacement, 2 * kLandmarks).setZero();
      const AnchorPoints projected = pair.placement->anchors(truth);
      const Eigen::Matrix2Xd labelled = fits.faces[pair.image].points.transpose();
      const Eigen::Matrix2Xd displacement = labelled - projected.transpose();
      truth.segment(ShapeLayout::kDisplacement, 2 * kLandmarks) =
          Eigen::Map<const Eigen::VectorXd>(displacement.data(), 2 * kLandmarks);
      pair.truth = truth;
    });
    displacementTruths = true;
    if (config_.regressor.progress)
      std::fprintf(stderr, "[train] stages %d-%d learn displacements only\n", stage + 1, regressorConfig.stages);
  };
  model.regressor = trainer.train(samples, std::move(partial), checkpointWriter(model, checkpoint), retarget);
  return model;
}

}  // namespace dde::regression
