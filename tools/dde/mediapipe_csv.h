// MediaPipe FaceLandmarker's CSV (../shared/data/ref/mediapipe/README.md), plain or gzip: one
// row per face per frame, `frame,ms,face,<52 blendshape scores>,x0,y0,...,x477,y477`, face −1
// (empty fields) on a frame without a face. Read by `dde compare --reference` and `dde label`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace dde::mediapipe {

using MeshPoints = Eigen::Matrix<double, Eigen::Dynamic, 2>;  // 478 x 2 (468 mesh + 10 iris), pixels

struct FaceRow {
  std::int64_t frame = 0;      // 0-based frame (IMAGE mode: the photo on line frame+1 of NAME.files.txt)
  int face = 0;                // 0, 1, ... on frames with several faces
  std::vector<double> scores;  // one per Table::names
  MeshPoints points;
};

struct Table {
  std::vector<std::string> names;  // the blendshape columns, file order
  std::vector<FaceRow> rows;       // the rows with a face, file order
};

// Throws std::runtime_error with one sentence naming the file (and line) when it cannot be
// read, is not such a CSV, or holds a field that is not a number.
Table readTable(const std::string& file);

}  // namespace dde::mediapipe
