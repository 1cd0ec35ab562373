// Summaries of a set of fits for `dde fit` and the tests: residual statistics (|d_k| in
// pixels and in % of the outer-eye-corner distance, points 36–45), the focal-length
// distribution, and a contact sheet of fitted meshes drawn over the photos.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fit_cache.h"

namespace dde::fitting {

struct Percentiles {
  double min = 0, p10 = 0, median = 0, mean = 0, p90 = 0, max = 0;
};
Percentiles percentiles(std::vector<double> values);  // all zero when empty

struct FitStatistics {
  int faces = 0;
  Percentiles residualPixels;      // |d_k| over every landmark of every face
  Percentiles residualPercentIod;  // |d_k| / IOD × 100, same landmarks
  Percentiles faceMeanPercentIod;  // per face: mean |d_k| / IOD × 100
  Percentiles internalPercentIod;  // |d_k| / IOD × 100 of the internal landmarks 17-67
  Percentiles contourPercentIod;   // |d_k| / IOD × 100 of the contour landmarks 0-16
  Percentiles focal;               // f, pixels
  Percentiles distance;            // t_z, centimetres
  Percentiles focalOverSize;       // f / larger side of the landmark box
};
FitStatistics fitStatistics(const std::vector<FittedFace>& faces);

// Printable multi-line summary of the statistics.
std::string describe(const FitStatistics& statistics);

// A grid of `faces` (columns × rows, each cell `cellSize` pixels square): the photo (flipped
// for mirrored fits) with the fitted mesh shaded over it, the labelled landmarks in green and
// the fitted mesh's landmarks in red, the name and the mean residual below. Images that cannot
// be read show as grey cells with their name.
cv::Mat contactSheet(const face::FaceModel& model, const std::vector<FittedFace>& faces,
                     int columns = 8, int cellSize = 240);

}  // namespace dde::fitting
