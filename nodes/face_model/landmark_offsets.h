// The landmark offsets file (models/landmark_offsets.txt; FaceModel::landmarkOffsets): one
// line "k x y z" per iBUG landmark, model-space centimetres, '#' starting a comment. `dde model
// offsets` writes it from a fit cache and `dde model build --landmark-offsets` reads it.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace dde::face {

// Throws ModelError with one sentence naming the file and line when it cannot be read or a
// line is not "k x y z" with k in 0..67, every landmark once.
Eigen::Matrix3Xd readLandmarkOffsets(const std::filesystem::path& file);

// HEADER: comment lines written before the data (each gets "# ").
void writeLandmarkOffsets(const std::filesystem::path& file, const Eigen::Matrix3Xd& offsets,
                          const std::string& header);

}  // namespace dde::face
