#include "tools/dde/reference_compare.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <numeric>
#include <set>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "tools/dde/mediapipe_csv.h"

namespace dde::compare {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// iBUG-68 index -> MediaPipe mesh indices (-1: none; two: their midpoint), after the public
// PeizhiYan/Mediapipe_2_Dlib_Landmarks correspondence (the MAP of score_blend.py).
constexpr int kMap[68][2] = {
    {127, -1}, {234, -1}, {93, -1},  {132, 58},  {58, 172},  {136, -1}, {150, -1}, {176, -1}, {152, -1},
    {400, -1}, {379, -1}, {365, -1}, {397, 288}, {361, -1},  {323, -1}, {454, -1}, {356, -1}, {70, -1},
    {63, -1},  {105, -1}, {66, -1},  {107, -1},  {336, -1},  {296, -1}, {334, -1}, {293, -1}, {300, -1},
    {168, 6},  {197, 195}, {5, -1},  {4, -1},    {75, -1},   {97, -1},  {2, -1},   {326, -1}, {305, -1},
    {33, -1},  {160, -1}, {158, -1}, {133, -1},  {153, -1},  {144, -1}, {362, -1}, {385, -1}, {387, -1},
    {263, -1}, {373, -1}, {380, -1}, {61, -1},   {39, -1},   {37, -1},  {0, -1},   {267, -1}, {269, -1},
    {291, -1}, {321, -1}, {314, -1}, {17, -1},   {84, -1},   {91, -1},  {78, -1},  {82, -1},  {13, -1},
    {312, -1}, {308, -1}, {317, -1}, {14, -1},   {87, -1}};
constexpr int kMapPoints = 455;  // the largest index used, plus one

double mean(const std::vector<double>& values) {
  return values.empty() ? kNaN : std::accumulate(values.begin(), values.end(), 0.0) / values.size();
}

double median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

// numpy.nanmin / nanmean: NaN only when every value is.
double nanMin(const std::vector<double>& values) {
  double best = kNaN;
  for (double v : values)
    if (!std::isnan(v) && (std::isnan(best) || v < best)) best = v;
  return best;
}
double nanMean(const std::vector<double>& values) {
  std::vector<double> valid;
  for (double v : values)
    if (!std::isnan(v)) valid.push_back(v);
  return mean(valid);
}

// The mean over the middle frames of each frame's mean landmark distance from its 5-frame
// centred average, over IOD; NaN under 5 frames.
double jitter(const std::vector<const Points*>& track, const std::vector<double>& iod) {
  constexpr std::size_t k = 2;
  if (track.size() < 2 * k + 1) return kNaN;
  std::vector<double> values;
  for (std::size_t i = k; i + k < track.size(); ++i) {
    Points average = Points::Zero(68, 2);
    for (std::size_t j = i - k; j <= i + k; ++j) average += *track[j];
    average /= 2 * k + 1;
    values.push_back((*track[i] - average).rowwise().norm().mean() / iod[i]);
  }
  return mean(values);
}

// printf's %W.Pf, but NaN as Python writes it ("nan", never "-nan").
std::string number(double value, int width, int precision) {
  char text[64];
  if (std::isnan(value)) std::snprintf(text, sizeof text, "%*s", width, "nan");
  else std::snprintf(text, sizeof text, "%*.*f", width, precision, value);
  return text;
}

}  // namespace

double Reference::score(std::int64_t frame, const std::string& name) const {
  const auto column = std::find(names.begin(), names.end(), name);
  if (column == names.end()) throw std::runtime_error("the reference has no blendshape " + name);
  return scores.at(frame)[static_cast<std::size_t>(column - names.begin())];
}

Recording readRecording(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the tracking file " + file);
  Recording recording;
  int lineNumber = 0;
  for (std::string line; std::getline(in, line);) {
    ++lineNumber;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    try {
      const YAML::Node frame = YAML::Load(line);  // JSON is YAML
      const YAML::Node faces = frame["faces"];
      if (!faces || faces.size() == 0) continue;
      const std::int64_t index = frame["frame"].as<std::int64_t>();
      const YAML::Node face = faces[0];
      const YAML::Node landmarks = face["landmarks"];
      if (!landmarks || landmarks.size() != 68)
        throw std::runtime_error(file + ":" + std::to_string(lineNumber) + ": a face without 68 landmarks");
      Points points(68, 2);
      for (std::size_t k = 0; k < 68; ++k)
        points.row(static_cast<Eigen::Index>(k)) << landmarks[k][0].as<double>(), landmarks[k][1].as<double>();
      recording.landmarks[index] = points;
      auto& weights = recording.blendshapes[index];
      weights.clear();
      if (const YAML::Node blendshapes = face["blendshapes"])
        for (const auto& entry : blendshapes) weights[entry.first.as<std::string>()] = entry.second.as<double>();
    } catch (const YAML::Exception& e) {
      throw std::runtime_error(file + ":" + std::to_string(lineNumber) + ": not a tracking record (" + e.msg + ")");
    }
  }
  return recording;
}

Reference readReference(const std::string& file) {
  mediapipe::Table table = mediapipe::readTable(file);
  Reference reference;
  reference.names = std::move(table.names);
  for (auto& row : table.rows) {
    if (row.face != 0) continue;  // a second face
    if (row.points.rows() < kMapPoints)
      throw std::runtime_error(file + ": " + std::to_string(row.points.rows()) + " landmarks per face, expected at least " +
                               std::to_string(kMapPoints));
    Points mapped(68, 2);
    for (int k = 0; k < 68; ++k) {
      const int a = kMap[k][0], b = kMap[k][1];
      mapped.row(k) = b < 0 ? Eigen::RowVector2d(row.points.row(a)) : Eigen::RowVector2d((row.points.row(a) + row.points.row(b)) / 2);
    }
    reference.landmarks[row.frame] = mapped;
    reference.scores[row.frame] = std::move(row.scores);
  }
  return reference;
}

std::string mirrored(const std::string& name) {
  auto endsWith = [&](const std::string& end) {
    return name.size() >= end.size() && name.compare(name.size() - end.size(), end.size(), end) == 0;
  };
  if (endsWith("Left")) return name.substr(0, name.size() - 4) + "Right";
  if (endsWith("Right")) return name.substr(0, name.size() - 5) + "Left";
  return name;
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  // numpy's linear method: index (n-1)q, and its two-sided lerp (exact at both ends).
  const double index = static_cast<double>(values.size() - 1) * (q / 100);
  const double below = std::floor(index);
  const std::size_t i = static_cast<std::size_t>(below);
  const std::size_t j = std::min(i + 1, values.size() - 1);
  const double t = index - below, a = values[i], b = values[j];
  const double diff = b - a;
  return t >= 0.5 ? b - diff * (1 - t) : a + diff * t;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2) return kNaN;
  const double ma = mean(a), mb = mean(b);
  double saa = 0, sbb = 0, sab = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
    sab += (a[i] - ma) * (b[i] - mb);
  }
  const double n = static_cast<double>(a.size());
  if (std::sqrt(saa / n) < 1e-9 || std::sqrt(sbb / n) < 1e-9) return kNaN;
  return std::clamp(sab / std::sqrt(saa) / std::sqrt(sbb), -1.0, 1.0);
}

Report score(const Recording& ours, const Reference& reference) {
  Report report;
  report.oursFrames = ours.landmarks.size();
  report.refFrames = reference.scores.size();
  for (const auto& [frame, points] : ours.landmarks)
    if (reference.scores.count(frame)) report.common.push_back(frame);
  if (report.common.empty())
    throw std::runtime_error("no frame has a face in both the tracking and the reference (" +
                             std::to_string(report.oursFrames) + " and " + std::to_string(report.refFrames) +
                             " frames with one)");
  const auto& common = report.common;
  auto oursCurve = [&](const std::string& name) {
    std::vector<double> curve;
    for (std::int64_t frame : common) {
      const auto& weights = ours.blendshapes.at(frame);
      const auto found = weights.find(name);
      curve.push_back(found == weights.end() ? 0.0 : found->second);
    }
    return curve;
  };
  auto refCurve = [&](const std::string& name) {
    std::vector<double> curve;
    for (std::int64_t frame : common) curve.push_back(reference.score(frame, name));
    return curve;
  };
  auto has = [&](const std::string& name) {
    return std::find(reference.names.begin(), reference.names.end(), name) != reference.names.end();
  };
  const std::set<std::string> key(kKeyShapes.begin(), kKeyShapes.end());
  for (const std::string& name : std::vector<std::string>(kKeyShapes.begin(), kKeyShapes.end()))
    if (!has(name) || !has(mirrored(name))) throw std::runtime_error("the reference has no blendshape " + name + " or " + mirrored(name));
  for (const std::string& name : std::vector<std::string>(kGazeShapes.begin(), kGazeShapes.end()))
    if (!has(name)) throw std::runtime_error("the reference has no blendshape " + name);

  std::map<std::string, double> best;  // key shape -> larger of straight and mirrored
  for (const std::string& name : reference.names) {
    if (name == "_neutral") continue;
    ShapeRow row;
    row.name = name;
    row.key = key.count(name) > 0;
    const std::vector<double> a = oursCurve(name), b = refCurve(name);
    row.correlation = correlation(a, b);
    row.mirroredCorrelation = has(mirrored(name)) ? correlation(a, refCurve(mirrored(name))) : kNaN;
    std::vector<double> diff(a.size());
    for (std::size_t i = 0; i < a.size(); ++i) diff[i] = std::abs(a[i] - b[i]);
    row.meanAbsDiff = mean(diff);
    row.oursP5 = percentile(a, 5), row.oursP95 = percentile(a, 95);
    row.refP5 = percentile(b, 5), row.refP95 = percentile(b, 95);
    // Python's max(c, cm): c unless cm compares greater (so NaN when c is).
    best[name] = row.mirroredCorrelation > row.correlation ? row.mirroredCorrelation : row.correlation;
    report.rows.push_back(row);
  }
  std::set<std::string> weNamed;
  for (const auto& [frame, weights] : ours.blendshapes)
    for (const auto& [name, weight] : weights) weNamed.insert(name);
  for (const std::string& name : weNamed)
    if (!has(name)) report.notInReference.push_back(name);

  std::vector<double> keyValues, mainValues;
  for (const char* name : kKeyShapes) keyValues.push_back(best.at(name));
  report.meanKeyCorrelation = nanMean(keyValues);
  report.keyCorrelations = static_cast<int>(std::count_if(keyValues.begin(), keyValues.end(), [](double c) { return !std::isnan(c); }));
  for (const char* name : kMainShapes) {
    mainValues.push_back(best.at(name));
    const std::vector<double> a = oursCurve(name), b = refCurve(name);
    const double spread = percentile(b, 95) - percentile(b, 5);
    report.mainRangeRatios.push_back(spread > 1e-6 ? (percentile(a, 95) - percentile(a, 5)) / spread : kNaN);
  }
  report.minMainCorrelation = nanMin(mainValues);
  report.minMainRangeRatio = nanMin(report.mainRangeRatios);

  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "Left" : "Right", other = s == 0 ? "Right" : "Left";
    const std::vector<double> a = oursCurve("eyeBlink" + side);
    std::vector<double> b = refCurve("eyeBlink" + side);
    const std::vector<double> bm = refCurve("eyeBlink" + other);
    for (std::size_t i = 0; i < b.size(); ++i) b[i] = std::max(b[i], bm[i]);  // either naming
    auto windowMax = [](const std::vector<double>& curve, std::size_t i) {
      const std::size_t from = i >= 2 ? i - 2 : 0, to = std::min(i + 3, curve.size());
      return *std::max_element(curve.begin() + static_cast<std::ptrdiff_t>(from), curve.begin() + static_cast<std::ptrdiff_t>(to));
    };
    BlinkSide& blink = report.blinks[static_cast<std::size_t>(s)];
    blink.side = side;
    for (std::size_t i = 1; i < b.size(); ++i) {
      if (b[i] > 0.4 && 0.4 >= b[i - 1]) {
        ++blink.events;
        if (windowMax(a, i) > 0.4) ++blink.caught;
      }
      if (a[i] > 0.4 && 0.4 >= a[i - 1] && windowMax(b, i) < 0.2) ++blink.oursWithoutOne;
    }
  }

  for (const char* name : kGazeShapes) report.gazeCorrelations.push_back(correlation(oursCurve(name), refCurve(name)));
  report.meanGazeCorrelation = nanMean(report.gazeCorrelations);

  std::vector<const Points*> p, q;
  std::vector<double> iod, distance, inner;
  for (std::int64_t frame : common) {
    const Points& a = ours.landmarks.at(frame);
    const Points& b = reference.landmarks.at(frame);
    p.push_back(&a), q.push_back(&b);
    iod.push_back((b.row(36) - b.row(45)).norm());
    distance.push_back((a - b).rowwise().norm().mean() / iod.back());
    inner.push_back((a.bottomRows(51) - b.bottomRows(51)).rowwise().norm().mean() / iod.back());
  }
  report.jitterOurs = jitter(p, iod);
  report.jitterRef = jitter(q, iod);
  report.medianDistance = median(distance);
  report.medianInnerDistance = median(inner);
  return report;
}

std::string format(const Report& r) {
  std::string text;
  char line[1024];
  auto add = [&](const std::string& s) { text += s + "\n"; };
  std::snprintf(line, sizeof line, "frames: ours %zu, MediaPipe %zu, both %zu", r.oursFrames, r.refFrames, r.common.size());
  add(line);
  add("per blendshape over the frames both found a face (* one of the 12 key shapes):");
  for (const ShapeRow& row : r.rows) {
    std::snprintf(line, sizeof line, "%s %-17s corr %s (mirrored %s)  |diff| %s  ours p5..p95 %s..%s  MP %s..%s",
                  row.key ? "*" : " ", row.name.c_str(), number(row.correlation, 6, 3).c_str(),
                  number(row.mirroredCorrelation, 6, 3).c_str(), number(row.meanAbsDiff, 0, 3).c_str(),
                  number(row.oursP5, 0, 2).c_str(), number(row.oursP95, 0, 2).c_str(), number(row.refP5, 0, 2).c_str(),
                  number(row.refP95, 0, 2).c_str());
    add(line);
  }
  if (!r.notInReference.empty()) {
    std::string names;
    for (const auto& name : r.notInReference) names += " " + name;
    add("not in the reference:" + names);
  }
  std::snprintf(line, sizeof line, "mean key correlation %s over %d shapes (nan = a flat curve)",
                number(r.meanKeyCorrelation, 0, 3).c_str(), r.keyCorrelations);
  add(line);
  std::string mainNames, ratios;
  for (const char* name : kMainShapes) mainNames += std::string(mainNames.empty() ? "" : " ") + name;
  for (double ratio : r.mainRangeRatios) ratios += std::string(ratios.empty() ? "" : " ") + number(ratio, 0, 2);
  std::snprintf(line, sizeof line, "main shapes (%s): min correlation %s, range ratios ours/MP (p5..p95 spread) %s, min %s",
                mainNames.c_str(), number(r.minMainCorrelation, 0, 3).c_str(), ratios.c_str(),
                number(r.minMainRangeRatio, 0, 2).c_str());
  add(line);
  for (const BlinkSide& blink : r.blinks) {
    std::snprintf(line, sizeof line, "blinks %-5s: MediaPipe events %d, caught %d, ours without one %d", blink.side.c_str(),
                  blink.events, blink.caught, blink.oursWithoutOne);
    add(line);
  }
  std::string gaze;
  for (double c : r.gazeCorrelations) gaze += std::string(gaze.empty() ? "" : " ") + number(c, 0, 2);
  std::snprintf(line, sizeof line, "gaze (eyeLook In/Out/Up/Down L/R): correlations %s, mean %s (nan: our curve is flat)",
                gaze.c_str(), number(r.meanGazeCorrelation, 0, 3).c_str());
  add(line);
  std::snprintf(line, sizeof line, "jitter ours %s%%  MediaPipe %s%%; distance to MediaPipe median %s%% (inner 51: %s%%)",
                number(100 * r.jitterOurs, 0, 3).c_str(), number(100 * r.jitterRef, 0, 3).c_str(),
                number(100 * r.medianDistance, 0, 2).c_str(), number(100 * r.medianInnerDistance, 0, 2).c_str());
  add(line);
  return text;
}

// ---- the figure ----

namespace {

struct Curve {
  std::vector<double> ours, theirs;
};

void drawText(cv::Mat& image, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour, int thickness = 1) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

}  // namespace

void plot(const Recording& ours, const Reference& reference, const Report& report, const std::string& pngFile) {
  const auto& common = report.common;
  auto oursValue = [&](std::int64_t frame, const std::string& name) {
    const auto& weights = ours.blendshapes.at(frame);
    const auto found = weights.find(name);
    return found == weights.end() ? 0.0 : found->second;
  };
  struct Panel {
    std::string title;
    std::function<double(std::int64_t, bool)> value;  // (frame, ours?)
    bool signedRange;
  };
  auto shape = [&](std::vector<std::string> names) {
    return [&, names](std::int64_t frame, bool isOurs) {
      double sum = 0;
      for (const auto& name : names) sum += isOurs ? oursValue(frame, name) : reference.score(frame, name);
      return sum / static_cast<double>(names.size());
    };
  };
  // Gaze towards the subject's right: the left eye in, the right eye out; up minus down.
  auto horizontal = [&](std::int64_t frame, bool isOurs) {
    auto v = [&](const char* name) { return isOurs ? oursValue(frame, name) : reference.score(frame, name); };
    return (v("eyeLookInLeft") + v("eyeLookOutRight") - v("eyeLookOutLeft") - v("eyeLookInRight")) / 2;
  };
  auto vertical = [&](std::int64_t frame, bool isOurs) {
    auto v = [&](const char* name) { return isOurs ? oursValue(frame, name) : reference.score(frame, name); };
    return (v("eyeLookUpLeft") + v("eyeLookUpRight") - v("eyeLookDownLeft") - v("eyeLookDownRight")) / 2;
  };
  const std::vector<Panel> panels = {
      {"jawOpen", shape({"jawOpen"}), false},
      {"mouthSmile (mean of Left, Right)", shape({"mouthSmileLeft", "mouthSmileRight"}), false},
      {"eyeBlink (mean of Left, Right)", shape({"eyeBlinkLeft", "eyeBlinkRight"}), false},
      {"browInnerUp", shape({"browInnerUp"}), false},
      {"gaze horizontal (to the subject's right: (inL + outR - outL - inR) / 2)", horizontal, true},
      {"gaze vertical ((upL + upR - downL - downR) / 2)", vertical, true},
  };

  constexpr int kWidth = 1600, kHeight = 1200, kTop = 50, kLeft = 80, kRight = 30, kGap = 14;
  const int panelHeight = (kHeight - kTop - 10) / static_cast<int>(panels.size());
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar black(0, 0, 0), grey(215, 215, 215), darkGrey(110, 110, 110);
  const cv::Scalar oursColour(190, 90, 20), theirColour(20, 120, 240);  // BGR: blue, orange
  drawText(image, "dde (ours) vs MediaPipe FaceLandmarker, per frame (" + std::to_string(common.size()) + " frames both found a face)",
           {kLeft, 30}, 0.75, black, 2);
  // Legend, top right.
  const int legendX = kWidth - kRight - 360;
  cv::line(image, {legendX, 24}, {legendX + 40, 24}, oursColour, 3, cv::LINE_AA);
  drawText(image, "dde (ours)", {legendX + 48, 30}, 0.65, black, 1);
  cv::line(image, {legendX + 190, 24}, {legendX + 230, 24}, theirColour, 3, cv::LINE_AA);
  drawText(image, "MediaPipe", {legendX + 238, 30}, 0.65, black, 1);

  const double firstFrame = static_cast<double>(common.front()), lastFrame = static_cast<double>(common.back());
  const double frameSpan = std::max(1.0, lastFrame - firstFrame);
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const Panel& panel = panels[p];
    Curve curve;
    for (std::int64_t frame : common) {
      curve.ours.push_back(panel.value(frame, true));
      curve.theirs.push_back(panel.value(frame, false));
    }
    const double r = correlation(curve.ours, curve.theirs);
    double high = 0, low = 0;
    for (double v : curve.ours) high = std::max(high, v), low = std::min(low, v);
    for (double v : curve.theirs) high = std::max(high, v), low = std::min(low, v);
    if (panel.signedRange) {
      const double extent = std::max({0.1, high, -low}) * 1.1;
      high = extent, low = -extent;
    } else {
      high = std::max(0.1, std::min(1.0, high * 1.1)), low = 0;
      if (high > 0.9) high = 1.0;
    }
    const int y0 = kTop + static_cast<int>(p) * panelHeight + 26;  // plot area top, below the title
    const int y1 = kTop + (static_cast<int>(p) + 1) * panelHeight - kGap;
    const int x0 = kLeft, x1 = kWidth - kRight;
    auto toX = [&](double frame) { return x0 + static_cast<int>(std::lround((frame - firstFrame) / frameSpan * (x1 - x0))); };
    auto toY = [&](double v) { return y1 - static_cast<int>(std::lround((v - low) / (high - low) * (y1 - y0))); };
    const std::string rText = std::isnan(r) ? "n/a (a flat curve)" : number(r, 0, 3);
    drawText(image, panel.title + "    r = " + rText, {x0, y0 - 8}, 0.62, black, 1);
    // Grid: 4 horizontal divisions, frame ticks every 100 (or 50/200 as the span asks).
    for (int g = 0; g <= 4; ++g) {
      const double v = low + (high - low) * g / 4;
      const int y = toY(v);
      cv::line(image, {x0, y}, {x1, y}, std::abs(v) < 1e-12 && panel.signedRange ? darkGrey : grey, 1);
      drawText(image, number(v, 0, 2), {8, y + 5}, 0.45, darkGrey);
    }
    const double step = frameSpan > 2000 ? 200 : frameSpan > 600 ? 100 : frameSpan > 150 ? 50 : 10;
    for (double f = std::ceil(firstFrame / step) * step; f <= lastFrame; f += step) {
      const int x = toX(f);
      cv::line(image, {x, y0}, {x, y1}, grey, 1);
      drawText(image, std::to_string(static_cast<long long>(f)), {x - 12, y1 + 13}, 0.4, darkGrey);
    }
    cv::rectangle(image, {x0, y0}, {x1, y1}, darkGrey, 1);
    // The curves; a gap in the frames both found a face breaks them.
    auto drawCurve = [&](const std::vector<double>& values, const cv::Scalar& colour) {
      for (std::size_t i = 1; i < values.size(); ++i) {
        if (common[i] != common[i - 1] + 1) continue;
        cv::line(image, {toX(static_cast<double>(common[i - 1])), toY(values[i - 1])},
                 {toX(static_cast<double>(common[i])), toY(values[i])}, colour, 2, cv::LINE_AA);
      }
    };
    drawCurve(curve.theirs, theirColour);
    drawCurve(curve.ours, oursColour);
  }
  drawText(image, "frame", {kWidth / 2 - 20, kHeight - 4}, 0.5, darkGrey);
  if (!cv::imwrite(pngFile, image)) throw std::runtime_error("cannot write the plot " + pngFile);
}

}  // namespace dde::compare
