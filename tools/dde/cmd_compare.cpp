// `dde compare`: a recorded tracking (JSON lines of JsonlRecorder) of a video beside dlib's
// per-frame detection + ERT landmarks on the same video: the share of frames tracked, the
// median landmark distance between the two, and each one's temporal jitter — the mean
// distance of every landmark from its 5-frame centred moving average, as a fraction of the
// inter-ocular distance (outer eye corners 36-45), over frames whose whole window is tracked.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>

#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include "nodes/regression/dlib_peer.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

using namespace dde;
using Points = Eigen::MatrixX2d;
using Track = std::map<std::int64_t, Points>;  // frame → 68 points (tracked frames only)

double interOcular(const Points& p) { return (p.row(36) - p.row(45)).norm(); }

Track readTracks(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the tracking file " + file);
  Track track;
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    try {
      const YAML::Node frame = YAML::Load(line);  // JSON is YAML
      const YAML::Node faces = frame["faces"];
      if (!faces || faces.size() == 0) continue;
      Points points(68, 2);
      for (int k = 0; k < 68; ++k)
        points.row(k) << faces[0]["landmarks"][k][0].as<double>(), faces[0]["landmarks"][k][1].as<double>();
      track[frame["frame"].as<std::int64_t>()] = points;
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(file + ":" + std::to_string(lineNumber) + ": not a tracking record (" + e.msg + ")");
    }
  }
  return track;
}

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

std::string percent(std::optional<double> value) {
  if (!value) return "n/a";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f%%", 100 * *value);
  return text;
}

int runCompare(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde compare",
                        "Compare a recorded tracking (JSON lines from JsonlRecorder) of a video with dlib's "
                        "per-frame HOG detection + ERT landmarks on the same video: frames tracked, median "
                        "landmark distance to dlib (overall and per 250 frames), and the jitter of both (mean distance of each landmark from "
                        "its 5-frame centred moving average, % of the inter-ocular distance).");
  parser.option("video", "FILE", "the video that was tracked");
  parser.option("tracks", "FILE", "its tracking, JSON lines (e.g. out/tracks.jsonl)");
  if (auto status = parser.parse(args)) return *status;
  if (!parser.has("video") || !parser.has("tracks")) {
    std::cerr << "dde compare: --video and --tracks are required\n" << parser.help();
    return 2;
  }
  if (!regression::DlibLandmarkPeer::available())
    throw std::runtime_error("this build has no dlib (install libdlib-dev and libdlib-data, then rebuild)");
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
  // Over time: a tracker that drifts off the face grows here.
  std::printf("median distance per %lld frames:", static_cast<long long>(kWindow));
  for (const auto& window : windows) std::printf(" %s", percent(median(window)).c_str());
  std::printf("\n");
  return 0;
}

}  // namespace

DDE_COMMAND(compare, "a recorded tracking beside dlib's per-frame landmarks: distance and jitter", runCompare);
