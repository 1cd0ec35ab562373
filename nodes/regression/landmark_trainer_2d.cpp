#include "nodes/regression/landmark_trainer_2d.h"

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
  const auto& r = regressor;
  // Not the stage count: each stage depends only on the settings and the stages before it,
  // so a checkpoint of a shorter run is a valid start for a longer one. Not the runtime
  // settings either: they do not change the stages.
  text << r.fernsPerStage << ' ' << r.fernDepth << ' ' << r.featurePoints << ' '
       << r.featureSigma << ' ' << r.shrinkageBeta << ' ' << r.basisDimension << ' ' << static_cast<int>(r.coding)
       << ' ' << r.seed << ' ' << initialGuesses << ' ' << boxJitter << ' ' << mirror << ' ' << maxImages;
  return fnv1a64(text.str());
}

namespace {

class ConfigReader {
 public:
  explicit ConfigReader(std::filesystem::path file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw std::runtime_error(file_.string() + ": " + key + ": " + message);
  }

  // Checks that `node` (a map or absent) has only the `allowed` keys.
  void onlyKeys(const YAML::Node& node, const std::string& section, const std::vector<std::string>& allowed) const {
    if (!node) return;
    if (!node.IsMap()) fail(section, "expected a map of settings");
    for (const auto& entry : node) {
      const auto key = entry.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(section + "." + key, "unknown setting (expected one of: " + list + ")");
      }
    }
  }

  template <class T>
  void read(const YAML::Node& section, const std::string& sectionName, const std::string& key, T& value,
            double low, double high) const {
    if (!section || !section[key]) return;
    const std::string name = sectionName + "." + key;
    try {
      value = section[key].as<T>();
    } catch (const YAML::Exception&) {
      fail(name, std::string("expected ") + (std::is_same_v<T, bool> ? "true or false" : "a number"));
    }
    if constexpr (!std::is_same_v<T, bool>)
      if (static_cast<double>(value) < low || static_cast<double>(value) > high) {
        std::ostringstream range;
        range << "expected a value in [" << low << ", " << high << "], got " << value;
        fail(name, range.str());
      }
  }

 private:
  std::filesystem::path file_;
};

}  // namespace

LandmarkTrainingConfig loadLandmarkTrainingConfig(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(file.string() + ": cannot read the training configuration");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  ConfigReader reader(file);
  if (!root.IsMap()) reader.fail("(top level)", "expected the sections regressor, training, runtime");
  reader.onlyKeys(root, "(top level)", {"regressor", "training", "runtime"});
  LandmarkTrainingConfig config;
  auto& r = config.regressor;
  const auto reg = root["regressor"];
  reader.onlyKeys(reg, "regressor", {"stages", "ferns_per_stage", "fern_depth", "feature_points", "feature_sigma",
                                     "shrinkage_beta", "basis_dimension", "output_bits", "seed", "threads"});
  reader.read(reg, "regressor", "stages", r.stages, 1, 100);
  reader.read(reg, "regressor", "ferns_per_stage", r.fernsPerStage, 1, 10000);
  reader.read(reg, "regressor", "fern_depth", r.fernDepth, 1, 12);
  reader.read(reg, "regressor", "feature_points", r.featurePoints, 2, 4000);
  reader.read(reg, "regressor", "feature_sigma", r.featureSigma, 0.01, 10);
  reader.read(reg, "regressor", "shrinkage_beta", r.shrinkageBeta, 0, 1e9);
  reader.read(reg, "regressor", "basis_dimension", r.basisDimension, 0, 10000);
  int bits = static_cast<int>(r.coding);
  reader.read(reg, "regressor", "output_bits", bits, 8, 32);
  if (bits != 8 && bits != 16 && bits != 32) reader.fail("regressor.output_bits", "expected 8, 16 or 32");
  r.coding = static_cast<OutputCoding>(bits);
  reader.read(reg, "regressor", "seed", r.seed, 0, 1.8e19);
  reader.read(reg, "regressor", "threads", r.threads, 1, 256);
  const auto training = root["training"];
  reader.onlyKeys(training, "training", {"initial_guesses", "box_jitter", "mirror", "max_images", "calibrate_detector"});
  reader.read(training, "training", "initial_guesses", config.initialGuesses, 1, 1000);
  reader.read(training, "training", "box_jitter", config.boxJitter, 0, 1);
  reader.read(training, "training", "mirror", config.mirror, 0, 1);
  reader.read(training, "training", "max_images", config.maxImages, 0, 1e9);
  reader.read(training, "training", "calibrate_detector", config.calibrateDetector, 0, 1);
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

  BoostedRegressor partial;
  if (!checkpoint.empty() && std::filesystem::exists(checkpoint)) {
    try {
      auto saved = LandmarkModel2d::load(checkpoint);
      if (saved.trainingFingerprint == fingerprint) {
        partial = std::move(saved.regressor);
        std::fprintf(stderr, "[train] resuming from %s after stage %zu\n", checkpoint.string().c_str(), partial.stages.size());
      } else {
        std::fprintf(stderr, "[train] ignoring checkpoint %s: made by another configuration or image set\n",
                     checkpoint.string().c_str());
      }
    } catch (const BinaryFileError& e) {
      std::fprintf(stderr, "[train] ignoring unusable checkpoint: %s\n", e.what());
    }
  }

  std::vector<cv::Mat> grays;
  for (const auto& image : images) grays.push_back(image.gray);
  auto samples = makeSamples(images, model.meanShape);
  if (config_.regressor.progress)
    std::fprintf(stderr, "[train] %zu images, %zu guess-truth pairs, %d stages x %d ferns (depth %d), %d feature points\n",
                 images.size(), samples.size(), config_.regressor.stages, config_.regressor.fernsPerStage,
                 config_.regressor.fernDepth, config_.regressor.featurePoints);
  RegressorTrainer trainer(config_.regressor, grays);
  model.regressor = trainer.train(samples, std::move(partial), [&](const BoostedRegressor& soFar, const StageReport&) {
    if (checkpoint.empty()) return;
    LandmarkModel2d snapshot = model;
    snapshot.regressor = soFar;
    snapshot.save(checkpoint);
  });
  return model;
}

}  // namespace dde::regression
