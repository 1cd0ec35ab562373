#include "nodes/training/landmark_trainer_2d.h"

#include "nodes/training/training_checkpoint.h"
#include "nodes/training/training_config_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace dde::regression {

std::uint64_t LandmarkTrainingConfig::fingerprint() const {
  std::ostringstream text;
  // Not the runtime settings: they do not change the stages.
  text << regressorSettingsText(regressor) << ' ' << initialGuesses << ' ' << boxJitter << ' ' << mirror << ' '
       << maxImages << synthesisCountsText(synthesis);
  return fnv1a64(text.str());
}

LandmarkTrainingConfig loadLandmarkTrainingConfig(const std::filesystem::path& file) {
  TrainingConfigReader reader(file);
  const YAML::Node root = reader.root();
  if (!root.IsMap()) reader.fail("(top level)", "expected the sections regressor, training, runtime");
  reader.onlyKeys(root, "(top level)", {"model", "regressor", "training", "synthesis", "runtime"});
  if (reader.modelKind() != "landmarks2d") reader.fail("model", "expected landmarks2d (this file trains the 2D regressor)");
  LandmarkTrainingConfig config;
  reader.readRegressor(root["regressor"], config.regressor);
  const auto training = root["training"];
  reader.onlyKeys(training, "training", {"initial_guesses", "box_jitter", "mirror", "max_images", "calibrate_detector"});
  reader.read(training, "training", "initial_guesses", config.initialGuesses, 1, 1000);
  reader.read(training, "training", "box_jitter", config.boxJitter, 0, 1);
  reader.read(training, "training", "mirror", config.mirror, 0, 1);
  reader.read(training, "training", "max_images", config.maxImages, 0, 1e9);
  reader.read(training, "training", "calibrate_detector", config.calibrateDetector, 0, 1);
  const auto synthesis = root["synthesis"];
  reader.onlyKeys(synthesis, "synthesis", {"profiles", "max_yaw", "max_pitch", "photometric", "occlusions", "seed"});
  readSynthesisCounts(reader, synthesis, config.synthesis);
  reader.read(synthesis, "synthesis", "seed", config.synthesis.seed, 0, 4e9);
  const auto runtime = root["runtime"];
  reader.onlyKeys(runtime, "runtime", {"stored_guesses", "guesses"});
  reader.read(runtime, "runtime", "stored_guesses", config.storedGuesses, 1, 10000);
  reader.read(runtime, "runtime", "guesses", config.runtimeGuesses, 1, 10000);
  if (config.runtimeGuesses > config.storedGuesses)
    reader.fail("runtime.guesses", "must not exceed runtime.stored_guesses");
  return config;
}

std::vector<TrainingSample> LandmarkTrainer2d::makeSamples(const std::vector<LabelledImage>& images,
                                                           const std::shared_ptr<const Eigen::VectorXd>& meanShape) const {
  std::mt19937_64 rng(config_.regressor.seed);
  std::uniform_int_distribution<std::size_t> other(0, images.size() - 1);
  std::normal_distribution<double> jitter(0.0, config_.boxJitter);
  std::vector<TrainingSample> samples;
  samples.reserve(images.size() * config_.initialGuesses);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const cv::Rect2d labelBox = boundingBox(images[i].points);
    for (int g = 0; g < config_.initialGuesses; ++g) {
      std::size_t j = other(rng);
      if (images.size() > 1)
        while (j == i) j = other(rng);
      cv::Rect2d box = labelBox;
      if (config_.boxJitter > 0) {
        const double dx = jitter(rng), dy = jitter(rng), ds = jitter(rng);
        const double w = labelBox.width * std::exp(ds), h = labelBox.height * std::exp(ds);
        box = {labelBox.x + labelBox.width * (0.5 + dx) - w / 2, labelBox.y + labelBox.height * (0.5 + dy) - h / 2, w, h};
      }
      TrainingSample sample;
      sample.image = static_cast<int>(i);
      sample.truth = normaliseToBox(images[i].points, box);
      sample.estimate = normaliseToBox(images[j].points, boundingBox(images[j].points));
      sample.placement = std::make_shared<BoxPlacement2d>(box, meanShape);
      samples.push_back(std::move(sample));
    }
  }
  return samples;
}

LandmarkModel2d LandmarkTrainer2d::train(const std::vector<LabelledImage>& images,
                                         const std::filesystem::path& checkpoint) const {
  if (images.size() < 2) throw std::invalid_argument("training needs at least two labelled images");
  const int landmarks = static_cast<int>(images.front().points.rows());
  std::uint64_t fingerprint = config_.fingerprint();
  for (const auto& image : images) {
    if (image.points.rows() != landmarks) throw std::invalid_argument("training images have different landmark counts");
    if (image.gray.type() != CV_8UC1) throw std::invalid_argument("training image " + image.name + " is not 8-bit grayscale");
    fingerprint = fnv1a64(std::to_string(fingerprint) + image.name);
  }

  LandmarkModel2d model;
  model.trainingFingerprint = fingerprint;
  model.defaultGuesses = config_.runtimeGuesses;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(2 * landmarks);
  for (const auto& image : images) mean += normaliseToBox(image.points, boundingBox(image.points));
  model.meanShape = std::make_shared<Eigen::VectorXd>(mean / static_cast<double>(images.size()));

  // Test-time guesses: shapes of distinct random training images (seeded).
  std::vector<std::size_t> order(images.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::mt19937_64 rng(config_.regressor.seed + 1);
  std::shuffle(order.begin(), order.end(), rng);
  for (int g = 0; g < config_.storedGuesses; ++g) {
    const auto& points = images[order[static_cast<std::size_t>(g) % order.size()]].points;
    model.initialGuesses.push_back(normaliseToBox(points, boundingBox(points)));
  }

  BoostedRegressor partial = resumableStages<LandmarkModel2d>(checkpoint, fingerprint, "image set");

  std::vector<cv::Mat> grays;
  for (const auto& image : images) grays.push_back(image.gray);
  auto samples = makeSamples(images, model.meanShape);
  if (config_.regressor.progress)
    std::fprintf(stderr, "[train] %zu images, %zu guess-truth pairs, %d stages x %d %s (depth %d), %d feature points\n",
                 images.size(), samples.size(), config_.regressor.stages, config_.regressor.fernsPerStage,
                 learnerName(config_.regressor.learner), config_.regressor.fernDepth, config_.regressor.featurePoints);
  RegressorTrainer trainer(config_.regressor, grays);
  model.regressor = trainer.train(samples, std::move(partial), checkpointWriter(model, checkpoint));
  return model;
}

}  // namespace dde::regression
