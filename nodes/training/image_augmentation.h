// Photometric and occlusion augmentation of labelled training faces: the same landmarks on a
// changed image. Photometric: contrast and brightness, gamma, blur, sensor noise and JPEG
// compression, each drawn at random; occlusion: a textured block (a hand, hair, a microphone)
// over a random part of the face box, the landmarks kept where they are under it (as 300-W
// labels occluded points).
#pragma once

#include <random>

#include <opencv2/core.hpp>

#include "nodes/dataset/dataset.h"

namespace dde::regression {

// A copy of `gray` (CV_8UC1) under random light, blur, noise and compression.
cv::Mat photometricCopy(const cv::Mat& gray, std::mt19937& random);

// A copy of `gray` with a random block over 10-35% of the landmarks' box, filled with another
// part of the image (so it has texture, not a flat colour).
cv::Mat occludedCopy(const cv::Mat& gray, const dataset::Landmarks& points, std::mt19937& random);

}  // namespace dde::regression
