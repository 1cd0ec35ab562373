// The training configuration: defaults, and one-sentence errors naming file and key.
#include <gtest/gtest.h>

#include <fstream>

#include "nodes/training/landmark_trainer_2d.h"
#include "tests/regression/test_faces.h"

namespace dde::regression::testing {
namespace {

std::string errorOf(const std::string& yaml) {
  const auto file = temporaryPath("config.yaml");
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << yaml;
  try {
    loadLandmarkTrainingConfig(file);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(TrainingConfig, ReadsTheShippedConfigurations) {
  const auto full = loadLandmarkTrainingConfig(std::filesystem::path(DDE_SOURCE_DIR) / "models/cpr2d.yaml");
  EXPECT_EQ(full.regressor.learner, WeakLearner::Tree);  // ERT's trees, depth 4, ν 0.1, no β
  EXPECT_EQ(full.regressor.fernDepth, 4);
  EXPECT_EQ(full.regressor.featurePoints, 600);  // more than both papers' 400 (models/cpr2d.md)
  EXPECT_EQ(full.regressor.shrinkageBeta, 0);
  EXPECT_DOUBLE_EQ(full.regressor.learningRate, 0.1);
  EXPECT_TRUE(full.mirror);
  EXPECT_EQ(full.synthesis.copiesPerFace(), 0);
  const auto tiny = tinyConfig();
  EXPECT_LT(tiny.regressor.stages * tiny.regressor.fernsPerStage, full.regressor.stages * full.regressor.fernsPerStage);
}

TEST(TrainingConfig, ErrorsNameTheFileAndTheKey) {
  auto e = errorOf("regressor:\n  stagez: 3\n");
  EXPECT_NE(e.find("config.yaml: regressor.stagez: unknown setting"), std::string::npos) << e;
  e = errorOf("regressor:\n  stages: many\n");
  EXPECT_NE(e.find("regressor.stages: expected a number"), std::string::npos) << e;
  e = errorOf("regressor:\n  fern_depth: 40\n");
  EXPECT_NE(e.find("regressor.fern_depth: expected a value in [1, 12]"), std::string::npos) << e;
  e = errorOf("regressor:\n  output_bits: 12\n");
  EXPECT_NE(e.find("expected 8, 16 or 32"), std::string::npos) << e;
  e = errorOf("runtime:\n  stored_guesses: 3\n  guesses: 5\n");
  EXPECT_NE(e.find("runtime.guesses"), std::string::npos) << e;
  e = errorOf("regressor:\n  learner: forest\n");
  EXPECT_NE(e.find("regressor.learner: expected fern or tree"), std::string::npos) << e;
  e = errorOf("regressor:\n  learning_rate: 2\n");
  EXPECT_NE(e.find("regressor.learning_rate: expected a value in"), std::string::npos) << e;
  e = errorOf("training: [1, 2\n");
  EXPECT_NE(e.find("not valid YAML"), std::string::npos) << e;
  EXPECT_THROW(loadLandmarkTrainingConfig(temporaryPath("absent.yaml")), std::runtime_error);
}

TEST(TrainingConfig, FingerprintIgnoresThreadsAndStageCountButNotTheSeed) {
  LandmarkTrainingConfig a, b;
  b.regressor.threads = 7;
  b.regressor.stages = 3;
  b.runtimeGuesses = 3;
  EXPECT_EQ(a.fingerprint(), b.fingerprint());
  b.regressor.seed = 99;
  EXPECT_NE(a.fingerprint(), b.fingerprint());
  LandmarkTrainingConfig trees;
  trees.regressor.learner = WeakLearner::Tree;
  EXPECT_NE(a.fingerprint(), trees.fingerprint()) << "trees and ferns must not resume each other's checkpoints";
  LandmarkTrainingConfig slower;
  slower.regressor.learningRate = 0.1;
  EXPECT_NE(a.fingerprint(), slower.fingerprint());
  LandmarkTrainingConfig median;
  median.regressor.medianLeaves = true;
  EXPECT_NE(a.fingerprint(), median.fingerprint());
}

TEST(TrainingConfig, ReadsTheWeakLearnerSettings) {
  const auto file = temporaryPath("trees.yaml");
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << "regressor:\n  learner: tree\n  tree_splits: 7\n  pair_prior: 0.2\n  learning_rate: 0.1\n  leaves: median\n";
  const auto config = loadLandmarkTrainingConfig(file);
  EXPECT_EQ(config.regressor.learner, WeakLearner::Tree);
  EXPECT_EQ(config.regressor.treeSplits, 7);
  EXPECT_DOUBLE_EQ(config.regressor.pairPrior, 0.2);
  EXPECT_DOUBLE_EQ(config.regressor.learningRate, 0.1);
  EXPECT_TRUE(config.regressor.medianLeaves);
  std::ofstream(file) << "regressor:\n  leaves: middle\n";
  EXPECT_THROW(loadLandmarkTrainingConfig(file), std::runtime_error);
  EXPECT_FALSE(loadLandmarkTrainingConfig(std::filesystem::path(DDE_SOURCE_DIR) / "models/cpr2d.yaml").regressor.medianLeaves);
  EXPECT_EQ(loadLandmarkTrainingConfig(std::filesystem::path(DDE_SOURCE_DIR) / "models/cpr2d_tiny.yaml").regressor.learner,
            WeakLearner::Fern);
}

}  // namespace
}  // namespace dde::regression::testing
