// Reading a training configuration (YAML) so that every error names the file and the key and
// says what was expected; unknown keys are errors, so a typo never silently trains the
// default. Shared by the 2D landmark and the DDE trainers; the top-level key `model` says which.
#pragma once

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "nodes/training/regressor_trainer.h"

namespace dde::regression {

// The regressor settings that change the trained stages, as text for a fingerprint. Not the
// stage count: each stage depends only on the settings and the stages before it, so a
// checkpoint of a shorter run is a valid start for a longer one; not threads or progress.
inline std::string regressorSettingsText(const RegressorConfig& r) {
  std::ostringstream text;
  text << r.fernsPerStage << ' ' << r.fernDepth << ' ' << r.featurePoints << ' ' << r.featureSigma << ' '
       << r.shrinkageBeta << ' ' << r.basisDimension << ' ' << static_cast<int>(r.coding) << ' ' << r.seed;
  // Settings added later enter only away from their defaults, so older fingerprints stay valid.
  if (r.learner == WeakLearner::Tree) text << " tree " << r.treeSplits << ' ' << r.pairPrior;
  if (r.learningRate != 1.0) text << " nu " << r.learningRate;
  if (r.medianLeaves) text << " median";
  return text.str();
}

class TrainingConfigReader {
 public:
  // Parses the file; throws std::runtime_error naming it when it cannot be read or parsed.
  explicit TrainingConfigReader(std::filesystem::path file) : file_(std::move(file)) {
    try {
      root_ = YAML::LoadFile(file_.string());
    } catch (const YAML::BadFile&) {
      throw std::runtime_error(file_.string() + ": cannot read the training configuration");
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(file_.string() + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
    }
  }

  const YAML::Node& root() const { return root_; }

  // The top-level `model:` key: which regressor the file trains ("landmarks2d" when absent).
  std::string modelKind() const {
    if (!root_.IsMap() || !root_["model"]) return "landmarks2d";
    try {
      return root_["model"].as<std::string>();
    } catch (const YAML::Exception&) {
      fail("model", "expected landmarks2d, dde or eyelids");
    }
  }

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

  // A setting that names one of two choices: `value` becomes the named one's, and stays as it
  // was when the key is absent.
  template <class T>
  void readChoice(const YAML::Node& section, const std::string& sectionName, const std::string& key,
                  const std::pair<std::string, T>& first, const std::pair<std::string, T>& second, T& value) const {
    if (!section || !section[key]) return;
    std::string word;
    try {
      word = section[key].as<std::string>();
    } catch (const YAML::Exception&) {
    }
    if (word == first.first) value = first.second;
    else if (word == second.first) value = second.second;
    else fail(sectionName + "." + key, "expected " + first.first + " or " + second.first);
  }

  // The `regressor:` section (stages, weak learners, features, shrinkage, storage, seed, threads).
  void readRegressor(const YAML::Node& section, RegressorConfig& r) const {
    onlyKeys(section, "regressor", {"stages", "learner", "ferns_per_stage", "fern_depth", "tree_splits", "pair_prior",
                                    "feature_points", "feature_sigma", "shrinkage_beta", "learning_rate", "leaves",
                                    "basis_dimension", "output_bits", "seed", "threads"});
    read(section, "regressor", "stages", r.stages, 1, 100);
    readChoice(section, "regressor", "learner", std::pair{std::string("fern"), WeakLearner::Fern},
               std::pair{std::string("tree"), WeakLearner::Tree}, r.learner);
    readChoice(section, "regressor", "leaves", std::pair{std::string("mean"), false},
               std::pair{std::string("median"), true}, r.medianLeaves);
    read(section, "regressor", "tree_splits", r.treeSplits, 1, 1000);
    read(section, "regressor", "pair_prior", r.pairPrior, 0, 100);
    read(section, "regressor", "learning_rate", r.learningRate, 1e-4, 1);
    read(section, "regressor", "ferns_per_stage", r.fernsPerStage, 1, 10000);
    read(section, "regressor", "fern_depth", r.fernDepth, 1, 12);
    read(section, "regressor", "feature_points", r.featurePoints, 2, 4000);
    read(section, "regressor", "feature_sigma", r.featureSigma, 0.01, 10);
    read(section, "regressor", "shrinkage_beta", r.shrinkageBeta, 0, 1e9);
    read(section, "regressor", "basis_dimension", r.basisDimension, 0, 10000);
    int bits = static_cast<int>(r.coding);
    read(section, "regressor", "output_bits", bits, 8, 32);
    if (bits != 8 && bits != 16 && bits != 32) fail("regressor.output_bits", "expected 8, 16 or 32");
    r.coding = static_cast<OutputCoding>(bits);
    read(section, "regressor", "seed", r.seed, 0, 1.8e19);
    read(section, "regressor", "threads", r.threads, 1, 256);
  }

 private:
  std::filesystem::path file_;
  YAML::Node root_;
};

}  // namespace dde::regression
