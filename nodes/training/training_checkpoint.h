// Per-stage checkpoints, shared by the trainers of the 2D and the DDE regressor: after every
// stage the model so far is written to the checkpoint file, and a rerun with the same
// configuration and training data resumes from its stages. `Model` is a model file type with
// `regressor`, `trainingFingerprint`, `save(path)` and a static `load(path)`.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "framework/binary_io.h"
#include "nodes/regression/boosted_regressor.h"
#include "nodes/training/regressor_trainer.h"

namespace dde::regression {

// The finished stages of `checkpoint` when it was made by the same configuration and data
// (`fingerprint`); none otherwise, saying on stderr why it is ignored. `data` names the
// training data in that message ("image set", "fit cache").
template <class Model>
BoostedRegressor resumableStages(const std::filesystem::path& checkpoint, std::uint64_t fingerprint, const char* data) {
  if (checkpoint.empty() || !std::filesystem::exists(checkpoint)) return {};
  try {
    Model saved = Model::load(checkpoint);
    if (saved.trainingFingerprint == fingerprint) {
      std::fprintf(stderr, "[train] resuming from %s after stage %zu\n", checkpoint.string().c_str(),
                   saved.regressor.stages.size());
      return std::move(saved.regressor);
    }
    std::fprintf(stderr, "[train] ignoring checkpoint %s: made by another configuration or %s\n",
                 checkpoint.string().c_str(), data);
  } catch (const BinaryFileError& e) {
    std::fprintf(stderr, "[train] ignoring unusable checkpoint: %s\n", e.what());
  }
  return {};
}

// The trainer's per-stage callback: writes `model` with the stages so far to `checkpoint`
// (nothing when it is empty). `model` must outlive the training run.
template <class Model>
auto checkpointWriter(const Model& model, std::filesystem::path checkpoint) {
  return [&model, checkpoint = std::move(checkpoint)](const BoostedRegressor& soFar, const StageReport&) {
    if (checkpoint.empty()) return;
    Model snapshot = model;
    snapshot.regressor = soFar;
    snapshot.save(checkpoint);
  };
}

}  // namespace dde::regression
