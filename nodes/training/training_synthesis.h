// The synthesized training faces a training configuration asks for (its `synthesis:`
// section), made from the fitted photos: 3D face profiling (turned heads,
// nodes/fitting/pose_synthesis.h), photometric and occluded copies (image_augmentation.h).
// Shared by the 2D landmark and the DDE trainers; `dde augment` writes them out to look at.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/face_model/face_model.h"
#include "nodes/fitting/expression_synthesis.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/fitting/pose_synthesis.h"
#include "nodes/training/training_config_reader.h"

namespace dde::regression {

struct SynthesisCounts {
  int profiles = 0;           // copies of each face with the head turned
  fitting::ProfileRange range;
  int photometric = 0;        // copies under other light, blur, noise, compression
  int occlusions = 0;         // copies with a block over part of the face
  std::uint32_t seed = 1;

  int copiesPerFace() const { return profiles + photometric + occlusions; }
};

// Reads profiles, max_yaw, max_pitch (degrees), photometric and occlusions of a `synthesis:`
// section (the caller checks the section's keys and reads the seed).
void readSynthesisCounts(const TrainingConfigReader& reader, const YAML::Node& section, SynthesisCounts& counts);

// The counts as text for a training fingerprint; empty when no copies are made, so that the
// fingerprints of configurations without them stay what they were.
std::string synthesisCountsText(const SynthesisCounts& counts);

// Copies of every face i (image i: gray, flipped when mirrored), in the order face 0's
// profiles, photometric, occluded copies, then face 1's, ...; deterministic for the seed,
// made in parallel. Names: the face's with "#pose<k>", "#light<k>", "#occluded<k>".
std::vector<fitting::SynthesizedFace> synthesizeCopies(const face::FaceModel& model,
                                                       std::span<const fitting::FittedFace> faces,
                                                       std::span<const cv::Mat> images, const SynthesisCounts& counts);

}  // namespace dde::regression
