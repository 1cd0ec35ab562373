// A recorded tracking (JSON lines of JsonlRecorder) beside a peer tracker's output on the same
// clip: MediaPipe FaceLandmarker's CSV (../shared/data/ref/mediapipe/README.md). Used by
// `dde compare --reference`; the figures are those of ../shared/tools/score_blend.py, to its
// printed precision:
// - per blendshape, over frames where both found a face: the Pearson correlation of the two
//   curves (and with MediaPipe's mirrored name, Left <-> Right, as its naming cannot be checked),
//   the mean absolute difference, and both sides' p5..p95 (numpy's default linear percentile);
// - the mean correlation of the 12 key shapes (each the larger of straight and mirrored), the
//   main shapes' smallest correlation and spread ratios ours/MediaPipe;
// - blink events: MediaPipe's eyeBlink (the larger of both names) rising above 0.4, caught when
//   ours is above 0.4 within 2 frames; ours rising above 0.4 where MediaPipe stays under 0.2;
// - the correlation of the 8 eyeLook curves;
// - landmarks on the 68 iBUG points (MediaPipe's mapped): jitter of both (mean distance from
//   the 5-frame centred average, over consecutive frames both found), and the median distance
//   (all 68, and the inner 51), as fractions of MediaPipe's outer-eye-corner distance.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace dde::compare {

using Points = Eigen::MatrixX2d;  // 68 x 2, pixels

// One tracking, frame -> first face (frames without a face are absent).
struct Recording {
  std::map<std::int64_t, Points> landmarks;
  std::map<std::int64_t, std::map<std::string, double>> blendshapes;  // missing names read as 0
};

// MediaPipe's output, face 0 of each frame.
struct Reference {
  std::vector<std::string> names;                          // the blendshape columns, file order
  std::map<std::int64_t, std::vector<double>> scores;      // frame -> one score per name
  std::map<std::int64_t, Points> landmarks;                // frame -> 68 iBUG points (mapped)
  double score(std::int64_t frame, const std::string& name) const;  // throws when no such name
};

// Throw std::runtime_error with a one-sentence message naming the file (and line).
Recording readRecording(const std::string& file);
// `.csv` or `.csv.gz` (read through zlib either way).
Reference readReference(const std::string& file);

inline constexpr std::array<const char*, 12> kKeyShapes = {
    "jawOpen",     "eyeBlinkLeft", "eyeBlinkRight", "mouthSmileLeft", "mouthSmileRight", "browInnerUp",
    "browDownLeft", "browDownRight", "mouthPucker", "mouthFunnel",    "browOuterUpLeft", "browOuterUpRight"};
inline constexpr std::array<const char*, 5> kMainShapes = {"jawOpen", "eyeBlinkLeft", "eyeBlinkRight",
                                                           "mouthSmileLeft", "mouthSmileRight"};
inline constexpr std::array<const char*, 8> kGazeShapes = {
    "eyeLookInLeft", "eyeLookInRight", "eyeLookOutLeft", "eyeLookOutRight",
    "eyeLookUpLeft", "eyeLookUpRight", "eyeLookDownLeft", "eyeLookDownRight"};

std::string mirrored(const std::string& name);  // ...Left <-> ...Right, others unchanged
// numpy.percentile(values, q) with the default (linear) method; NaN when empty.
double percentile(std::vector<double> values, double q);
// Pearson's r; NaN when either curve is flat (standard deviation < 1e-9) or shorter than 2.
double correlation(const std::vector<double>& a, const std::vector<double>& b);

struct ShapeRow {
  std::string name;
  bool key = false;
  double correlation = 0, mirroredCorrelation = 0, meanAbsDiff = 0;
  double oursP5 = 0, oursP95 = 0, refP5 = 0, refP95 = 0;
};
struct BlinkSide {
  std::string side;  // "Left", "Right"
  int events = 0, caught = 0, oursWithoutOne = 0;
};
struct Report {
  std::size_t oursFrames = 0, refFrames = 0;
  std::vector<std::int64_t> common;        // frames both found a face, ascending
  std::vector<ShapeRow> rows;              // every reference name but _neutral, file order
  std::vector<std::string> notInReference; // ARKit names of ours the reference lacks (tongueOut)
  double meanKeyCorrelation = 0;           // NaN when every key curve is flat
  int keyCorrelations = 0;                 // how many of them were not NaN
  double minMainCorrelation = 0;
  std::vector<double> mainRangeRatios;     // ours/MP p5..p95 spread, MAIN order
  double minMainRangeRatio = 0;
  std::array<BlinkSide, 2> blinks;
  std::vector<double> gazeCorrelations;    // kGazeShapes order
  double meanGazeCorrelation = 0;
  double jitterOurs = 0, jitterRef = 0;    // fractions of the inter-ocular distance
  double medianDistance = 0, medianInnerDistance = 0;
};

// Throws std::runtime_error when no frame has a face in both.
Report score(const Recording& ours, const Reference& reference);
// The report as text: one row per blendshape (key shapes marked *), then the summary lines.
std::string format(const Report& report);

// A 1600 x 1200 PNG over the frame number, ours against MediaPipe: jawOpen, mouthSmile and
// eyeBlink (each the mean of Left and Right), browInnerUp, horizontal and vertical gaze.
void plot(const Recording& ours, const Reference& reference, const Report& report, const std::string& pngFile);

}  // namespace dde::compare
