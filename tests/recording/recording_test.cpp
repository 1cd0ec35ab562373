// The JSON-lines recorder: the format parses and holds what was tracked, lines are on disk as
// soon as the frame is processed, and a full disk is a clear error that keeps earlier frames.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <cmath>
#include <fstream>
#include <limits>

#include "framework/testing/node_runner.h"
#include "nodes/types/video_frame.h"
#include "nodes/recording/jsonl.h"

#include <opencv2/imgcodecs.hpp>

namespace dde::recording {
namespace {

namespace fs = std::filesystem;

tracking::FaceTracks sampleFrame(std::int64_t index, int faces) {
  tracking::FaceTracks tracks{index, index * 0.04, {}};
  for (int f = 0; f < faces; ++f) {
    tracking::FaceTrack face;
    face.id = 7 + f;
    face.user = 3 + f;
    for (int k = 0; k < tracking::kLandmarkCount; ++k) face.landmarks.row(k) << 100.25 + k, 50.5 - k;
    face.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
    face.translation = {1.5, -2, 55};
    face.focal = 612.5;
    face.blendshapes[face::kArkitCount - 1] = 0.125;  // tongueOut, the last name
    face.blendshapes[0] = 1.0 / 3;
    face.keyframe = f == 0;
    face.confidence = f == 0 ? 0.96875 : 0.25;
    face.leftEye = {true, {120.5, 40.25}, 0.125, -0.0625};
    face.rightEye = {f == 0, {f == 0 ? 80.75 : 0.0, f == 0 ? 41.5 : 0.0}, f == 0 ? -1.0 / 3 : 0.0, 0.0};
    tracks.faces.push_back(face);
  }
  return tracks;
}

std::vector<std::string> readLines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// JSON is a subset of YAML's flow style, so yaml-cpp parses each line.
TEST(Jsonl, ALineParsesAndHoldsEveryField) {
  const std::string line = toJsonLine(sampleFrame(12, 2));
  EXPECT_EQ(line.find('\n'), std::string::npos);
  const YAML::Node frame = YAML::Load(line);
  EXPECT_EQ(frame["frame"].as<int>(), 12);
  EXPECT_DOUBLE_EQ(frame["time"].as<double>(), 0.48);
  ASSERT_EQ(frame["faces"].size(), 2u);
  const YAML::Node face = frame["faces"][0];
  EXPECT_EQ(face["id"].as<int>(), 7);
  EXPECT_EQ(face["user"].as<int>(), 3);
  ASSERT_EQ(face["landmarks"].size(), 68u);
  EXPECT_DOUBLE_EQ(face["landmarks"][67][0].as<double>(), 167.25);
  EXPECT_DOUBLE_EQ(face["landmarks"][67][1].as<double>(), -16.5);
  EXPECT_NEAR(face["rotation"][0].as<double>(), std::cos(0.15), 1e-15);
  EXPECT_NEAR(face["rotation"][2].as<double>(), std::sin(0.15), 1e-15);
  EXPECT_DOUBLE_EQ(face["translation"][2].as<double>(), 55);
  EXPECT_DOUBLE_EQ(face["focal"].as<double>(), 612.5);
  ASSERT_EQ(face["blendshapes"].size(), 52u);
  EXPECT_DOUBLE_EQ(face["blendshapes"]["eyeBlinkLeft"].as<double>(), 1.0 / 3);  // round trip
  EXPECT_DOUBLE_EQ(face["blendshapes"]["tongueOut"].as<double>(), 0.125);
  EXPECT_DOUBLE_EQ(face["blendshapes"]["jawOpen"].as<double>(), 0);
  EXPECT_TRUE(face["keyframe"].as<bool>());
  EXPECT_FALSE(frame["faces"][1]["keyframe"].as<bool>());
  EXPECT_DOUBLE_EQ(face["confidence"].as<double>(), 0.96875);
  EXPECT_DOUBLE_EQ(frame["faces"][1]["confidence"].as<double>(), 0.25);
  // The gaze round-trips exactly: found, pupil pixel, yaw and pitch (radians).
  const YAML::Node left = face["leftEye"], right = face["rightEye"];
  EXPECT_TRUE(left["found"].as<bool>());
  ASSERT_EQ(left["pupil"].size(), 2u);
  EXPECT_EQ(left["pupil"][0].as<double>(), 120.5);
  EXPECT_EQ(left["pupil"][1].as<double>(), 40.25);
  EXPECT_EQ(left["yaw"].as<double>(), 0.125);
  EXPECT_EQ(left["pitch"].as<double>(), -0.0625);
  EXPECT_TRUE(right["found"].as<bool>());
  EXPECT_EQ(right["pupil"][0].as<double>(), 80.75);
  EXPECT_EQ(right["yaw"].as<double>(), -1.0 / 3);
  EXPECT_EQ(right["pitch"].as<double>(), 0);
  const YAML::Node unfound = frame["faces"][1]["rightEye"];
  EXPECT_FALSE(unfound["found"].as<bool>());
  EXPECT_EQ(unfound["yaw"].as<double>(), 0);
  EXPECT_EQ(frame["faces"][1].size(), face.size());  // every face has every key
}

TEST(Jsonl, NoFaceIsAnEmptyListAndNonFiniteNumbersAreNull) {
  EXPECT_EQ(toJsonLine({3, 0.125, {}}), "{\"frame\": 3, \"time\": 0.125, \"faces\": []}");
  auto tracks = sampleFrame(0, 1);
  tracks.faces[0].focal = std::nan("");
  EXPECT_TRUE(YAML::Load(toJsonLine(tracks))["faces"][0]["focal"].IsNull());
}

TEST(JsonlRecorder, WritesOneLinePerFrameInOrder) {
  const fs::path file = fs::temp_directory_path() / "dde_recording_test" / "nested" / "run.jsonl";
  fs::remove_all(file.parent_path().parent_path());
  testing::NodeRunner runner("JsonlRecorder", {{"path", file.string()}});
  for (int i = 0; i < 4; ++i) runner.push("TRACKS", sampleFrame(i, i % 2), i * 40000);
  runner.run();
  const auto lines = readLines(file);
  ASSERT_EQ(lines.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const YAML::Node frame = YAML::Load(lines[i]);
    EXPECT_EQ(frame["frame"].as<int>(), i);
    EXPECT_EQ(frame["faces"].size(), static_cast<std::size_t>(i % 2));
  }
  fs::remove_all(file.parent_path().parent_path());
}

// Every number a face can carry, made non-finite on one frame (issue 31: a hand over the
// face made eyeBlinkLeft NaN).
void poison(tracking::FaceTracks& tracks) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  tracks.seconds = nan;
  tracking::FaceTrack& face = tracks.faces[0];
  face.blendshapes[0] = nan;   // eyeBlinkLeft
  face.blendshapes[1] = -inf;  // eyeLookDownLeft
  face.landmarks(3, 0) = nan;
  face.rotation.x() = nan;
  face.translation.z() = inf;
  face.focal = nan;
  face.confidence = inf;
  face.leftEye.yaw = nan;
  face.rightEye.opening = nan;
}

TEST(JsonlRecorder, NonFiniteValuesHoldTheTracksLastValueAreNamedInHeldAndNeverLeaveAsNull) {
  const fs::path file = fs::temp_directory_path() / "dde_recording_test_finite" / "run.jsonl";
  fs::remove_all(file.parent_path());
  testing::NodeRunner runner("JsonlRecorder", {{"path", file.string()}});
  runner.push("TRACKS", sampleFrame(5, 1), 0);
  auto bad = sampleFrame(6, 1);
  poison(bad);
  runner.push("TRACKS", bad, 1);
  auto fresh = sampleFrame(7, 1);  // a new track: nothing to hold, the neutral values
  fresh.faces[0].id = 30;
  poison(fresh);
  runner.push("TRACKS", fresh, 2);
  runner.run();
  const auto lines = readLines(file);
  ASSERT_EQ(lines.size(), 3u);
  for (const std::string& line : lines) {
    for (const char* word : {"nan", "inf", "NaN", "Infinity"}) EXPECT_EQ(line.find(word), std::string::npos) << line;
    // The only null left is "opening": not measured, as the format documents.
    std::string rest = line;
    for (std::size_t at; (at = rest.find("\"opening\": null")) != std::string::npos;) rest.erase(at, 15);
    EXPECT_EQ(rest.find("null"), std::string::npos) << line;
  }
  const YAML::Node first = YAML::Load(lines[0])["faces"][0];
  EXPECT_FALSE(first["held"]) << "a face with every value read has no \"held\"";
  const YAML::Node frame = YAML::Load(lines[1]);
  EXPECT_DOUBLE_EQ(frame["time"].as<double>(), 0.2);  // frame 5's
  const YAML::Node held = frame["faces"][0];
  EXPECT_EQ(held["held"].as<std::vector<std::string>>(),
            (std::vector<std::string>{"eyeBlinkLeft", "eyeLookDownLeft", "landmarks", "rotation", "translation", "focal",
                                      "confidence", "leftEye", "rightEye"}));
  EXPECT_DOUBLE_EQ(held["blendshapes"]["eyeBlinkLeft"].as<double>(), 1.0 / 3);  // frame 5's
  EXPECT_DOUBLE_EQ(held["blendshapes"]["eyeLookDownLeft"].as<double>(), 0);
  EXPECT_DOUBLE_EQ(held["landmarks"][3][0].as<double>(), 103.25);
  EXPECT_DOUBLE_EQ(held["landmarks"][3][1].as<double>(), 47.5);  // the finite half stays
  EXPECT_NEAR(held["rotation"][2].as<double>(), std::sin(0.15), 1e-15);
  EXPECT_DOUBLE_EQ(held["translation"][2].as<double>(), 55);
  EXPECT_DOUBLE_EQ(held["focal"].as<double>(), 612.5);
  EXPECT_DOUBLE_EQ(held["confidence"].as<double>(), 0);  // never held: unsure
  EXPECT_FALSE(held["leftEye"]["found"].as<bool>());
  EXPECT_EQ(held["leftEye"]["yaw"].as<double>(), 0);
  EXPECT_TRUE(held["rightEye"]["found"].as<bool>());
  EXPECT_TRUE(held["rightEye"]["opening"].IsNull());
  const YAML::Node neutral = YAML::Load(lines[2])["faces"][0];
  EXPECT_EQ(neutral["id"].as<int>(), 30);
  EXPECT_DOUBLE_EQ(neutral["blendshapes"]["eyeBlinkLeft"].as<double>(), 0);
  EXPECT_DOUBLE_EQ(neutral["landmarks"][3][0].as<double>(), 0);
  EXPECT_DOUBLE_EQ(neutral["rotation"][0].as<double>(), 1);  // identity
  EXPECT_DOUBLE_EQ(neutral["rotation"][1].as<double>(), 0);
  EXPECT_DOUBLE_EQ(neutral["translation"][2].as<double>(), 0);
  EXPECT_DOUBLE_EQ(neutral["focal"].as<double>(), 0);
  EXPECT_EQ(neutral["held"].size(), 9u);
  fs::remove_all(file.parent_path());
}

TEST(JsonlRecorder, AFullDiskStopsWithAMessageNamingTheFile) {
  testing::NodeRunner runner("JsonlRecorder", {{"path", "/dev/full"}});
  runner.push("TRACKS", sampleFrame(0, 1), 0);
  try {
    runner.run();
    FAIL() << "expected an error";
  } catch (const std::exception& error) {
    EXPECT_STREQ(error.what(),
                 "cannot write recording /dev/full after 0 frames: No space left on device "
                 "(the frames before are kept)");
  }
}

TEST(JsonlRecorder, AnUncreatablePathFailsAtOpen) {
  testing::NodeRunner runner("JsonlRecorder", {{"path", "/proc/dde-no-such-dir/run.jsonl"}});
  runner.push("TRACKS", sampleFrame(0, 0), 0);
  try {
    runner.run();
    FAIL() << "expected an error";
  } catch (const std::exception& error) {
    EXPECT_EQ(std::string(error.what()).rfind("cannot create recording /proc/dde-no-such-dir/run.jsonl: ", 0), 0u)
        << error.what();
  }
}

}  // namespace
}  // namespace dde::recording

namespace dde::recording {
namespace {

TEST(FrameWriter, WritesEveryNthFrameByItsIndex) {
  const fs::path folder = fs::temp_directory_path() / "dde_frame_writer";
  fs::remove_all(folder);
  testing::NodeRunner runner("FrameWriter", {{"path", (folder / "shot_%04d.png").string()}, {"every", "2"}, {"first", "1"}});
  for (int i = 0; i < 6; ++i)
    runner.push("FRAME", capture::VideoFrame{cv::Mat(8, 12, CV_8UC3, cv::Scalar(i * 40, 0, 0)), i, i * 0.04}, i * 40000);
  runner.run();
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"shot_0001.png", "shot_0003.png", "shot_0005.png"}));
  const cv::Mat third = cv::imread((folder / "shot_0005.png").string());
  EXPECT_EQ(third.at<cv::Vec3b>(0, 0)[0], 200);
  fs::remove_all(folder);
}

TEST(FrameWriter, APatternWithoutOneFrameNumberIsRejected) {
  for (const std::string pattern : {"out/shot.png", "out/%s.png", "out/%d_%d.png", "out/%5x.png"})
    EXPECT_THROW(testing::NodeRunner("FrameWriter", {{"path", pattern}}).run(), std::invalid_argument) << pattern;
}

}  // namespace
}  // namespace dde::recording
