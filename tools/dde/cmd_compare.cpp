// `dde compare`: a recorded tracking (JSON lines of JsonlRecorder) of a video beside a peer's
// landmarks on it.
// - `--video`: dlib's per-frame detection + ERT landmarks, run here on the video: the share of
//   frames tracked, the median landmark distance between the two, and each one's temporal
//   jitter — the mean distance of every landmark from its 5-frame centred moving average, as a
//   fraction of the inter-ocular distance (outer eye corners 36-45), over frames whose whole
//   window is tracked — and our lag behind dlib (a smoother that lags shows here).
// - `--reference`: MediaPipe FaceLandmarker's recorded output (CSV or CSV.gz): per-blendshape
//   correlation and p5..p95 spreads, blink events, gaze, landmark distance and jitter
//   (tools/dde/reference_compare.h, the figures of ../shared/tools/score_blend.py), and with
//   `--plot` a PNG of the main curves of both over time.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>

#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "nodes/training/dlib_peer.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"
#include "tools/dde/reference_compare.h"

namespace {

using namespace dde;
using Points = Eigen::MatrixX2d;
using Track = std::map<std::int64_t, Points>;  // frame → 68 points (tracked frames only)

double interOcular(const Points& p) { return (p.row(36) - p.row(45)).norm(); }

Track readTracks(const std::string& file) { return compare::readRecording(file).landmarks; }

// Mean over landmarks and frames of |p − centred 5-frame average| / IOD.
std::optional<double> jitter(const Track& track) {
  double sum = 0;
  int count = 0;
  for (const auto& [frame, points] : track) {
    Points average = Points::Zero(68, 2);
    bool complete = true;
    for (std::int64_t d = -2; d <= 2 && complete; ++d) {
      const auto found = track.find(frame + d);
      if (found == track.end()) complete = false;
      else average += found->second;
    }
    if (!complete) continue;
    average /= 5.0;
    sum += (points - average).rowwise().norm().mean() / interOcular(points);
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

// How many frames our track lags behind theirs: the shift s in [−5, 5] that minimises the mean
// landmark distance between ours at t + s and theirs at t (over frames both tracked), with a
// parabola through the best shift and its neighbours for the fraction of a frame. None when
// fewer than 50 frames overlap at some shift.
std::optional<double> lagBehind(const Track& ours, const Track& theirs) {
  constexpr int kMaxShift = 5;
  std::vector<double> cost;
  for (int shift = -kMaxShift; shift <= kMaxShift; ++shift) {
    double sum = 0;
    int count = 0;
    for (const auto& [frame, points] : theirs) {
      const auto found = ours.find(frame + shift);
      if (found == ours.end()) continue;
      sum += (found->second - points).rowwise().norm().mean() / interOcular(points);
      ++count;
    }
    if (count < 50) return std::nullopt;
    cost.push_back(sum / count);
  }
  const auto best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  double fraction = 0;
  if (best > 0 && best + 1 < static_cast<int>(cost.size())) {
    const double a = cost[best - 1], b = cost[best], c = cost[best + 1];
    if (a + c - 2 * b > 0) fraction = 0.5 * (a - c) / (a + c - 2 * b);
  }
  return best - kMaxShift + fraction;
}

std::string percent(std::optional<double> value) {
  if (!value) return "n/a";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f%%", 100 * *value);
  return text;
}

int compareWithReference(const std::string& tracks, const std::string& referenceFile, const std::string& plotFile) {
  const compare::Recording ours = compare::readRecording(tracks);
  const compare::Reference reference = compare::readReference(referenceFile);
  const compare::Report report = compare::score(ours, reference);
  std::printf("reference: %s\n%s", referenceFile.c_str(), compare::format(report).c_str());
  if (!plotFile.empty()) {
    compare::plot(ours, reference, report, plotFile);
    std::printf("plot: %s\n", plotFile.c_str());
  }
  return 0;
}

int runCompare(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde compare",
                        "Compare a recorded tracking (JSON lines from JsonlRecorder) of a video with a peer's output on it. "
                        "With --video: dlib's per-frame HOG detection + ERT landmarks on the video: frames tracked, median "
                        "landmark distance to dlib (overall and per 250 frames), and the jitter of both (mean distance of each landmark from "
                        "its 5-frame centred moving average, % of the inter-ocular distance). "
                        "With --reference: MediaPipe FaceLandmarker's recorded output on the same video "
                        "(frame,ms,face,<blendshapes>,x0,y0,...; CSV or gzip CSV): per blendshape the Pearson correlation "
                        "(also with the mirrored Left/Right name), mean difference and both p5..p95 spreads, the mean of the 12 "
                        "key shapes' correlations, blink events caught and false, gaze correlations, and the landmark jitter of "
                        "both and distance to it on the 68 points (the figures of score_blend.py). Either or both.");
  parser.option("video", "FILE", "the video that was tracked (compare with dlib run on it)");
  parser.option("tracks", "FILE", "its tracking, JSON lines (e.g. out/tracks.jsonl)");
  parser.option("reference", "FILE", "MediaPipe FaceLandmarker output on the same video, .csv or .csv.gz");
  parser.option("plot", "FILE.png", "with --reference: draw jawOpen, mouthSmile, eyeBlink, browInnerUp and gaze of both over time");
  if (auto status = parser.parse(args)) return *status;
  if (!parser.has("tracks") || (!parser.has("video") && !parser.has("reference"))) {
    std::cerr << "dde compare: --tracks and at least one of --video and --reference are required\n" << parser.help();
    return 2;
  }
  if (parser.has("plot") && !parser.has("reference")) {
    std::cerr << "dde compare: --plot needs --reference\n" << parser.help();
    return 2;
  }
  if (parser.has("video") && !regression::DlibLandmarkPeer::available())
    throw std::runtime_error("this build has no dlib (install libdlib-dev and libdlib-data, then rebuild)");
  if (parser.has("reference")) {
    compareWithReference(parser.get("tracks"), parser.get("reference"), parser.get("plot"));
    if (!parser.has("video")) return 0;
    std::printf("\n");
  }
  const Track ours = readTracks(parser.get("tracks"));
  cv::VideoCapture video(parser.get("video"));
  if (!video.isOpened()) throw std::runtime_error("cannot open the video " + parser.get("video"));
  const regression::DlibLandmarkPeer dlib;
  Track theirs;
  std::vector<double> distances;
  constexpr std::int64_t kWindow = 250;  // frames per line of the distance-over-time report
  std::vector<std::vector<double>> windows;
  const bool tty = isatty(2);
  std::int64_t frames = 0;
  cv::Mat image, gray;
  for (; video.read(image); ++frames) {
    cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
    const auto faces = dlib.detect(gray);
    if (!faces.empty()) {
      theirs[frames] = dlib.predict(gray, faces.front());
      if (const auto found = ours.find(frames); found != ours.end()) {
        distances.push_back((found->second - theirs[frames]).rowwise().norm().mean() / interOcular(theirs[frames]));
        windows.resize(static_cast<std::size_t>(frames / kWindow) + 1);
        windows[static_cast<std::size_t>(frames / kWindow)].push_back(distances.back());
      }
    }
    if (frames % 50 == 0) std::fprintf(stderr, "%s[compare] frame %lld%s", tty ? "\r" : "", static_cast<long long>(frames), tty ? "" : "\n");
  }
  if (tty) std::fprintf(stderr, "\n");
  auto median = [](std::vector<double> values) -> std::optional<double> {
    if (values.empty()) return std::nullopt;
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
  };
  const std::optional<double> medianDistance = median(distances);
  std::printf("video: %s, %lld frames\n", parser.get("video").c_str(), static_cast<long long>(frames));
  std::printf("%-28s %9s %9s\n", "", "tracked", "jitter");
  std::printf("%-28s %8.1f%% %9s\n", "dde (this tracking)", frames ? 100.0 * ours.size() / frames : 0.0, percent(jitter(ours)).c_str());
  std::printf("%-28s %8.1f%% %9s\n", "dlib HOG + ERT per frame", frames ? 100.0 * theirs.size() / frames : 0.0,
              percent(jitter(theirs)).c_str());
  std::printf("median landmark distance dde-dlib: %s of the inter-ocular distance (%zu frames both found)\n",
              percent(medianDistance).c_str(), distances.size());
  if (const auto lag = lagBehind(ours, theirs))
    std::printf("lag behind dlib: %.2f frames (the shift of our track that best matches dlib's; > 0: ours later)\n",
                *lag);
  // Over time: a tracker that drifts off the face grows here.
  std::printf("median distance per %lld frames:", static_cast<long long>(kWindow));
  for (const auto& window : windows) std::printf(" %s", percent(median(window)).c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

DDE_COMMAND(compare, "a recorded tracking beside dlib's landmarks or MediaPipe's recorded output: blendshapes, distance, jitter", runCompare);
