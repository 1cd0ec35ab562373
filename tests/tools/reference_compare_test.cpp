// `dde compare --reference` (tools/dde/reference_compare.h): a MediaPipe FaceLandmarker CSV and
// a JSON-lines tracking, both synthetic and written here, whose correlations, spreads, blink
// events, gaze, distance and jitter are known by hand; and the errors on broken files.
#include "tools/dde/reference_compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

namespace {

using namespace dde::compare;
namespace fs = std::filesystem;

// MediaPipe's blendshape columns, in its order (no tongueOut).
const std::vector<std::string> kNames = {
    "_neutral", "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight", "cheekPuff",
    "cheekSquintLeft", "cheekSquintRight", "eyeBlinkLeft", "eyeBlinkRight", "eyeLookDownLeft", "eyeLookDownRight",
    "eyeLookInLeft", "eyeLookInRight", "eyeLookOutLeft", "eyeLookOutRight", "eyeLookUpLeft", "eyeLookUpRight",
    "eyeSquintLeft", "eyeSquintRight", "eyeWideLeft", "eyeWideRight", "jawForward", "jawLeft", "jawOpen", "jawRight",
    "mouthClose", "mouthDimpleLeft", "mouthDimpleRight", "mouthFrownLeft", "mouthFrownRight", "mouthFunnel",
    "mouthLeft", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthPressLeft", "mouthPressRight", "mouthPucker",
    "mouthRight", "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthSmileLeft",
    "mouthSmileRight", "mouthStretchLeft", "mouthStretchRight", "mouthUpperUpLeft", "mouthUpperUpRight",
    "noseSneerLeft", "noseSneerRight"};
constexpr int kFrames = 20;
constexpr int kMeshPoints = 478;

fs::path tempFile(const std::string& name) {
  return fs::temp_directory_path() / ("dde_refcmp_" + std::to_string(::getpid()) + "_" + name);
}

std::string header() {
  std::string text = "frame,ms,face";
  for (const auto& name : kNames) text += "," + name;
  for (int i = 0; i < kMeshPoints; ++i) text += ",x" + std::to_string(i) + ",y" + std::to_string(i);
  return text;
}

// MediaPipe's curves: jawOpen f/19; mouthSmileRight f/19 and mouthSmileLeft its reverse (its
// Left/Right the other way round from ours); eyeBlinkLeft 0.9 on frames 5-6, eyeBlinkRight 0.8
// on frame 10; eyeLookInLeft f/19; all else 0. Mesh point i at (i, 2i).
std::map<std::string, double> theirShapes(int f) {
  const double ramp = f / 19.0;
  return {{"jawOpen", ramp}, {"mouthSmileRight", ramp}, {"mouthSmileLeft", 1 - ramp},
          {"eyeBlinkLeft", f == 5 || f == 6 ? 0.9 : 0.0}, {"eyeBlinkRight", f == 10 ? 0.8 : 0.0},
          {"eyeLookInLeft", ramp}};
}

std::string referenceText() {
  std::ostringstream text;
  text.precision(17);
  text << header() << "\n";
  for (int f = 0; f < kFrames; ++f) {
    const auto shapes = theirShapes(f);
    text << f << "," << 40 * f << ",0";
    for (const auto& name : kNames) text << "," << (shapes.count(name) ? shapes.at(name) : 0.0);
    for (int i = 0; i < kMeshPoints; ++i) text << "," << i << "," << 2 * i;
    text << "\n";
    if (f == 3) {  // a second face, to be ignored
      text << f << "," << 40 * f << ",1";
      for (std::size_t i = 0; i < kNames.size() + 2 * kMeshPoints; ++i) text << ",0.5";
      text << "\n";
    }
  }
  text << "20,800,-1" << std::string(kNames.size() + 2 * kMeshPoints, ',') << "\n";  // no face
  return text.str();
}

void writeText(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }
void writeGzip(const fs::path& file, const std::string& text) {
  gzFile gz = gzopen(file.c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  gzclose(gz);
}

// Ours: jawOpen 2f/19, mouthSmileLeft f/19 (so MediaPipe's mouthSmileLeft correlates -1, its
// mirrored +1), eyeBlinkLeft 1 on frames 7 and 15, eyeLookInLeft f/19, the rest 0; landmarks
// MediaPipe's (mapped) moved by -d, +d, -d, ... in x. Frame 21 has no face.
double kD = 0;  // set from the inter-ocular distance
std::string recordingText(const Reference& reference) {
  std::ostringstream text;
  text.precision(17);
  for (int f = 0; f < kFrames; ++f) {
    const double ramp = f / 19.0;
    const Points& points = reference.landmarks.at(f);
    const double dx = f % 2 ? kD : -kD;
    text << "{\"frame\": " << f << ", \"time\": " << f * 0.04 << ", \"faces\": [{\"id\": 0, \"landmarks\": [";
    for (int k = 0; k < 68; ++k) text << (k ? ", " : "") << "[" << points(k, 0) + dx << ", " << points(k, 1) << "]";
    text << "], \"blendshapes\": {\"jawOpen\": " << 2 * ramp << ", \"mouthSmileLeft\": " << ramp
         << ", \"mouthSmileRight\": 0, \"eyeBlinkLeft\": " << (f == 7 || f == 15 ? 1 : 0)
         << ", \"eyeLookInLeft\": " << ramp << ", \"tongueOut\": 0}}]}\n";
  }
  text << "{\"frame\": 21, \"time\": 0.84, \"faces\": []}\n";
  return text.str();
}

struct Files {
  fs::path csv = tempFile("ref.csv"), gz = tempFile("ref.csv.gz"), jsonl = tempFile("tracks.jsonl");
  Files() {
    writeText(csv, referenceText());
    writeGzip(gz, referenceText());
    const Reference reference = readReference(csv.string());
    const Points& p = reference.landmarks.at(0);
    kD = 0.05 * (p.row(36) - p.row(45)).norm();
    writeText(jsonl, recordingText(reference));
  }
  ~Files() {
    fs::remove(csv), fs::remove(gz), fs::remove(jsonl);
  }
};

const ShapeRow& row(const Report& report, const std::string& name) {
  for (const auto& r : report.rows)
    if (r.name == name) return r;
  throw std::runtime_error("no row " + name);
}

// Pearson's r of the spikes: ours 1 on 2 frames, theirs HEIGHT on COUNT other frames, of 20.
double spikeCorrelation(double height, int count) {
  const double n = kFrames, ma = 2 / n, mb = height * count / n;
  const double cov = -n * ma * mb, va = 2 - n * ma * ma, vb = count * height * height - n * mb * mb;
  return cov / std::sqrt(va * vb);
}

TEST(ReferenceCompare, NumpyLinearPercentileAndPearson) {
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 50), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 0), 1);
  EXPECT_DOUBLE_EQ(percentile({4, 1, 3, 2}, 100), 4);
  EXPECT_NEAR(percentile({0, 10}, 5), 0.5, 1e-12);
  EXPECT_NEAR(percentile({0, 10, 20}, 95), 19, 1e-12);
  EXPECT_TRUE(std::isnan(percentile({}, 50)));
  EXPECT_NEAR(correlation({1, 2, 3}, {2, 4, 6.5}), 0.99794, 1e-5);
  EXPECT_NEAR(correlation({1, 2, 3}, {3, 2, 1}), -1, 1e-12);
  EXPECT_TRUE(std::isnan(correlation({1, 2, 3}, {5, 5, 5})));
  EXPECT_EQ(mirrored("eyeBlinkLeft"), "eyeBlinkRight");
  EXPECT_EQ(mirrored("mouthSmileRight"), "mouthSmileLeft");
  EXPECT_EQ(mirrored("jawOpen"), "jawOpen");
}

TEST(ReferenceCompare, ReadsPlainAndGzipTheSame) {
  Files files;
  const Reference plain = readReference(files.csv.string()), packed = readReference(files.gz.string());
  ASSERT_EQ(plain.names, kNames);
  EXPECT_EQ(plain.scores.size(), static_cast<std::size_t>(kFrames));  // face 1 and the face -1 row skipped
  EXPECT_EQ(packed.names, plain.names);
  ASSERT_EQ(packed.scores.size(), plain.scores.size());
  for (const auto& [frame, scores] : plain.scores) {
    EXPECT_EQ(packed.scores.at(frame), scores);
    EXPECT_EQ(packed.landmarks.at(frame), plain.landmarks.at(frame));
  }
  EXPECT_DOUBLE_EQ(plain.score(5, "eyeBlinkLeft"), 0.9);
  // iBUG 36 is mesh point 33, iBUG 3 the midpoint of 132 and 58 (mesh point i at (i, 2i)).
  EXPECT_DOUBLE_EQ(plain.landmarks.at(0)(36, 0), 33);
  EXPECT_DOUBLE_EQ(plain.landmarks.at(0)(36, 1), 66);
  EXPECT_DOUBLE_EQ(plain.landmarks.at(0)(3, 0), 95);
  EXPECT_DOUBLE_EQ(plain.landmarks.at(0)(3, 1), 190);
}

TEST(ReferenceCompare, ScoresKnownCurves) {
  Files files;
  const Recording ours = readRecording(files.jsonl.string());
  const Report report = score(ours, readReference(files.gz.string()));
  EXPECT_EQ(report.oursFrames, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(report.refFrames, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(report.common.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(report.rows.size(), 51u);  // every name but _neutral
  EXPECT_EQ(report.notInReference, std::vector<std::string>{"tongueOut"});

  const ShapeRow& jaw = row(report, "jawOpen");
  EXPECT_TRUE(jaw.key);
  EXPECT_NEAR(jaw.correlation, 1, 1e-12);
  EXPECT_NEAR(jaw.refP5, 0.05, 1e-12);   // numpy: index 0.05 * 19 of 0/19 .. 19/19
  EXPECT_NEAR(jaw.refP95, 0.95, 1e-12);
  EXPECT_NEAR(jaw.oursP5, 0.1, 1e-12);
  EXPECT_NEAR(jaw.oursP95, 1.9, 1e-12);
  EXPECT_NEAR(jaw.meanAbsDiff, 0.5, 1e-12);  // mean of f/19 over 0..19
  const ShapeRow& smile = row(report, "mouthSmileLeft");
  EXPECT_NEAR(smile.correlation, -1, 1e-12);
  EXPECT_NEAR(smile.mirroredCorrelation, 1, 1e-12);
  EXPECT_TRUE(std::isnan(row(report, "mouthSmileRight").correlation));  // ours flat
  EXPECT_FALSE(row(report, "cheekPuff").key);
  const ShapeRow& blink = row(report, "eyeBlinkLeft");
  EXPECT_NEAR(blink.correlation, spikeCorrelation(0.9, 2), 1e-12);
  EXPECT_NEAR(blink.mirroredCorrelation, spikeCorrelation(0.8, 1), 1e-12);

  // Key shapes not flat: jawOpen 1, mouthSmileLeft 1 (mirrored), eyeBlinkLeft (the larger).
  const double blinkBest = std::max(spikeCorrelation(0.9, 2), spikeCorrelation(0.8, 1));
  EXPECT_EQ(report.keyCorrelations, 3);
  EXPECT_NEAR(report.meanKeyCorrelation, (2 + blinkBest) / 3, 1e-12);
  EXPECT_NEAR(report.minMainCorrelation, blinkBest, 1e-12);
  // Spread ratios, MAIN order: jawOpen 1.9-0.1 / 0.9; eyeBlinkLeft 1 / 0.9; eyeBlinkRight 0 /
  // 0.04 (its one 0.8 is 5% of the way into p95); mouthSmileLeft 0.9/0.9; mouthSmileRight 0.
  ASSERT_EQ(report.mainRangeRatios.size(), 5u);
  EXPECT_NEAR(report.mainRangeRatios[0], 2, 1e-12);
  EXPECT_NEAR(report.mainRangeRatios[1], 1 / 0.9, 1e-12);
  EXPECT_NEAR(report.mainRangeRatios[2], 0, 1e-12);
  EXPECT_NEAR(report.mainRangeRatios[3], 1, 1e-12);
  EXPECT_NEAR(report.mainRangeRatios[4], 0, 1e-12);
  EXPECT_NEAR(report.minMainRangeRatio, 0, 1e-12);

  // MediaPipe's blinks (either name) rise on frames 5 and 10; ours (Left) on 7, caught the one
  // on 5, and on 15, where MediaPipe has none. Ours (Right) never blinks.
  EXPECT_EQ(report.blinks[0].side, "Left");
  EXPECT_EQ(report.blinks[0].events, 2);
  EXPECT_EQ(report.blinks[0].caught, 1);
  EXPECT_EQ(report.blinks[0].oursWithoutOne, 1);
  EXPECT_EQ(report.blinks[1].events, 2);
  EXPECT_EQ(report.blinks[1].caught, 0);
  EXPECT_EQ(report.blinks[1].oursWithoutOne, 0);

  ASSERT_EQ(report.gazeCorrelations.size(), 8u);
  EXPECT_NEAR(report.gazeCorrelations[0], 1, 1e-12);  // eyeLookInLeft
  for (std::size_t i = 1; i < 8; ++i) EXPECT_TRUE(std::isnan(report.gazeCorrelations[i]));
  EXPECT_NEAR(report.meanGazeCorrelation, 1, 1e-12);

  // Every point d = 5% of the eye distance off; alternating +-d, the 5-frame average is +-d/5
  // away, so our jitter is 4/5 of 5%; MediaPipe's static face has none.
  EXPECT_NEAR(report.medianDistance, 0.05, 1e-12);
  EXPECT_NEAR(report.medianInnerDistance, 0.05, 1e-12);
  EXPECT_NEAR(report.jitterOurs, 0.04, 1e-12);
  EXPECT_NEAR(report.jitterRef, 0, 1e-12);

  const std::string text = format(report);
  EXPECT_NE(text.find("frames: ours 20, MediaPipe 20, both 20\n"), std::string::npos) << text;
  EXPECT_NE(text.find("* jawOpen           corr  1.000 (mirrored  1.000)  |diff| 0.500  ours p5..p95 0.10..1.90  MP 0.05..0.95\n"),
            std::string::npos) << text;
  EXPECT_NE(text.find("* mouthSmileRight   corr    nan (mirrored    nan)"), std::string::npos) << text;
  EXPECT_NE(text.find("  cheekPuff         corr    nan"), std::string::npos) << text;
  EXPECT_NE(text.find("mean key correlation 0.641 over 3 shapes"), std::string::npos) << text;
  EXPECT_NE(text.find("range ratios ours/MP (p5..p95 spread) 2.00 1.11 0.00 1.00 0.00, min 0.00"), std::string::npos) << text;
  EXPECT_NE(text.find("blinks Left : MediaPipe events 2, caught 1, ours without one 1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("blinks Right: MediaPipe events 2, caught 0, ours without one 0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("correlations 1.00 nan nan nan nan nan nan nan, mean 1.000"), std::string::npos) << text;
  EXPECT_NE(text.find("jitter ours 4.000%  MediaPipe 0.000%; distance to MediaPipe median 5.00% (inner 51: 5.00%)"),
            std::string::npos) << text;
}

TEST(ReferenceCompare, PlotsA1600x1200Png) {
  Files files;
  const Recording ours = readRecording(files.jsonl.string());
  const Reference reference = readReference(files.csv.string());
  const fs::path png = tempFile("plot.png");
  plot(ours, reference, score(ours, reference), png.string());
  const cv::Mat image = cv::imread(png.string());
  fs::remove(png);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1600);
  EXPECT_EQ(image.rows, 1200);
}

std::string errorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ReferenceCompare, BrokenReferencesNameTheFileAndLine) {
  const fs::path bad = tempFile("bad.csv");
  std::string text = referenceText();
  // Line 3 (frame 1): its jawOpen becomes "abc".
  std::size_t line3 = text.find('\n', text.find('\n') + 1) + 1;
  std::size_t jaw = line3;
  for (int comma = 0; comma < 3 + 25; ++comma) jaw = text.find(',', jaw) + 1;
  text.replace(jaw, text.find(',', jaw) - jaw, "abc");
  writeText(bad, text);
  EXPECT_EQ(errorOf([&] { readReference(bad.string()); }), bad.string() + ":3: column jawOpen holds 'abc', not a number");

  writeText(bad, header() + "\n0,0,0,0.5\n");
  EXPECT_EQ(errorOf([&] { readReference(bad.string()); }),
            bad.string() + ":2: a row of 4 fields, the header has " + std::to_string(3 + kNames.size() + 2 * kMeshPoints));

  writeText(bad, "frame,ms,face,jawOpen\n0,0,0,0.5\n");
  EXPECT_NE(errorOf([&] { readReference(bad.string()); }).find(bad.string() + ":1: not a MediaPipe FaceLandmarker header"),
            std::string::npos);

  writeText(bad, "");
  EXPECT_EQ(errorOf([&] { readReference(bad.string()); }), "the MediaPipe file " + bad.string() + " is empty");

  // A gzip file cut short.
  const fs::path gz = tempFile("cut.csv.gz");
  writeGzip(gz, referenceText());
  fs::resize_file(gz, fs::file_size(gz) / 2);
  const std::string cut = errorOf([&] { readReference(gz.string()); });
  EXPECT_EQ(cut.rfind(gz.string() + ": cannot be decompressed after line ", 0), 0u) << cut;

  fs::remove(bad), fs::remove(gz);
  EXPECT_EQ(errorOf([] { readReference("/nonexistent/ref.csv.gz"); }), "cannot read the MediaPipe file /nonexistent/ref.csv.gz");
}

TEST(ReferenceCompare, BrokenTrackingNamesTheFileAndLine) {
  const fs::path bad = tempFile("bad.jsonl");
  writeText(bad, "{\"frame\": 0, \"faces\": []}\n{\"frame\": 1, \"faces\": [{\"landmarks\": [[1, 2]]}]}\n");
  EXPECT_EQ(errorOf([&] { readRecording(bad.string()); }), bad.string() + ":2: a face without 68 landmarks");
  fs::remove(bad);
}

// The command line: the report on stdout, a missing reference as one line on stderr, status 1.
struct CliRun {
  int status;
  std::string out;
};
CliRun dde(const std::string& arguments) {
  const fs::path out = tempFile("cli_out");
  const std::string command = std::string(DDE_BINARY_DIR) + "/dde " + arguments + " > " + out.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(out);
  std::ostringstream text;
  text << in.rdbuf();
  fs::remove(out);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

TEST(ReferenceCompare, CommandLine) {
  Files files;
  const fs::path png = tempFile("cli.png");
  const CliRun run = dde("compare --tracks " + files.jsonl.string() + " --reference " + files.gz.string() + " --plot " + png.string());
  EXPECT_EQ(run.status, 0) << run.out;
  EXPECT_NE(run.out.find("blinks Left : MediaPipe events 2, caught 1, ours without one 1"), std::string::npos) << run.out;
  EXPECT_TRUE(fs::exists(png));
  fs::remove(png);

  const CliRun missing = dde("compare --tracks " + files.jsonl.string() + " --reference /nonexistent/ref.csv");
  EXPECT_EQ(missing.status, 1);
  EXPECT_EQ(missing.out, "dde compare: cannot read the MediaPipe file /nonexistent/ref.csv\n");

  const CliRun noPeer = dde("compare --tracks " + files.jsonl.string());
  EXPECT_EQ(noPeer.status, 2);
  EXPECT_EQ(noPeer.out.rfind("dde compare: --tracks and at least one of --video and --reference are required\n", 0), 0u);
}

}  // namespace
