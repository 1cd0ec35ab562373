// Shared by the regression tests: a few labelled faces of the project's data folder and a
// tiny model trained on them once per test program.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "nodes/dataset/dataset.h"
#include "nodes/training/landmark_trainer_2d.h"

namespace dde::regression::testing {

// First `count` faces of `split` (and their mirrors when `mirror`), grayscale; empty when the
// data folder is missing.
std::vector<LabelledImage> loadFaces(dataset::Split split, int count, bool mirror);

// models/cpr2d_tiny.yaml with progress off.
LandmarkTrainingConfig tinyConfig();

// The tiny model trained once on the tiny config's training faces.
const LandmarkModel2d& tinyModel();

std::filesystem::path temporaryPath(const std::string& name);

// The whole file, for byte-for-byte comparisons of model files.
std::string fileBytes(const std::filesystem::path& file);

}  // namespace dde::regression::testing
