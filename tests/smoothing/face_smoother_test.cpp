// The One Euro smoothing of tracked faces (nodes/smoothing/face_smoother.h): a still face's
// noise falls, a moving face is followed without falling behind, a blink passes, a new track or
// user starts afresh, and the OneEuroFilter node checks its parameters.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "framework/testing/node_runner.h"
#include "nodes/smoothing/face_smoother.h"

namespace dde::smoothing {
namespace {

constexpr double kFps = 25;

// A face of 68 points on a circle of radius 50 px about (x, 200): eye corners 36 and 45 apart.
tracking::FaceTrack faceAt(double x, int id = 1, std::uint64_t user = 1) {
  tracking::FaceTrack face;
  face.id = id;
  face.user = user;
  for (int k = 0; k < tracking::kLandmarkCount; ++k)
    face.landmarks.row(k) << x + 50 * std::cos(0.1 * k), 200 + 50 * std::sin(0.1 * k);
  face.landmarks.row(36) << x - 30, 180;
  face.landmarks.row(45) << x + 30, 180;
  return face;
}

tracking::FaceTracks frame(int index, std::vector<tracking::FaceTrack> faces) {
  tracking::FaceTracks tracks;
  tracks.frame = index;
  tracks.seconds = index / kFps;
  tracks.faces = std::move(faces);
  return tracks;
}

TEST(FaceSmoother, AStillFacesNoiseFallsByAQuarterOrMore) {
  FaceSmoother smoother;
  std::mt19937 random(1);
  std::normal_distribution<double> noise(0, 0.5);  // px, per coordinate
  double rawError = 0, smoothError = 0;
  for (int i = 0; i < 200; ++i) {
    tracking::FaceTrack face = faceAt(300);
    const tracking::Landmarks2d truth = face.landmarks;
    face.landmarks += tracking::Landmarks2d::NullaryExpr([&](Eigen::Index, Eigen::Index) { return noise(random); });
    const auto out = smoother.smooth(frame(i, {face}));
    if (i < 20) continue;
    rawError += (face.landmarks - truth).rowwise().norm().mean();
    smoothError += (out.faces[0].landmarks - truth).rowwise().norm().mean();
  }
  EXPECT_LT(smoothError, 0.75 * rawError);
}

TEST(FaceSmoother, AMovingFaceIsFollowedWithinAFrame) {
  FaceSmoother smoother;
  const double speed = 8;  // px a frame: 0.13 eye distances, 3.3 a second
  double x = 0, behind = 0;
  for (int i = 0; i < 50; ++i) {
    x = 100 + speed * i;
    const auto out = smoother.smooth(frame(i, {faceAt(x)}));
    behind = x - out.faces[0].landmarks.col(0).mean() + faceAt(0).landmarks.col(0).mean();
  }
  EXPECT_GT(behind, 0);
  EXPECT_LT(behind, speed) << "more than a frame behind";
}

TEST(FaceSmoother, ABlinkPassesAndEyesThatWereNotFoundStayAsTheyAre) {
  FaceSmoother smoother;
  const int blink = face::arkitIndex("eyeBlinkLeft");
  std::vector<double> out;
  for (int i = 0; i < 40; ++i) {
    tracking::FaceTrack face = faceAt(300);
    face.blendshapes[blink] = i >= 20 && i < 25 ? 1.0 : 0.0;
    face.leftEye.found = true;
    face.leftEye.yaw = i < 20 ? 0.0 : 0.2;
    face.rightEye.found = false;
    face.rightEye.yaw = 0.3;  // not a gaze: kept as it came
    const auto smoothed = smoother.smooth(frame(i, {face})).faces[0];
    out.push_back(smoothed.blendshapes[blink]);
    EXPECT_EQ(smoothed.rightEye.yaw, 0.3);
    if (i > 20) EXPECT_GT(smoothed.leftEye.yaw, 0.0);
  }
  EXPECT_GT(*std::max_element(out.begin() + 20, out.begin() + 25), 0.8) << "the blink was smoothed away";
  EXPECT_LT(out[30], 0.2) << "the blink lingers";
}

TEST(FaceSmoother, ANewTrackOrUserStartsAfresh) {
  FaceSmoother smoother;
  for (int i = 0; i < 10; ++i) smoother.smooth(frame(i, {faceAt(100)}));
  // Another user on the same track, another track, and the same track after a long gap: each
  // is taken as it is.
  EXPECT_DOUBLE_EQ(smoother.smooth(frame(10, {faceAt(400, 1, 2)})).faces[0].landmarks(0, 0), faceAt(400).landmarks(0, 0));
  EXPECT_DOUBLE_EQ(smoother.smooth(frame(11, {faceAt(600, 2, 3)})).faces[0].landmarks(0, 0), faceAt(600).landmarks(0, 0));
  EXPECT_DOUBLE_EQ(smoother.smooth(frame(40, {faceAt(200, 2, 3)})).faces[0].landmarks(0, 0), faceAt(200).landmarks(0, 0));
}

TEST(OneEuroFilterNode, SmoothsTheTracksAndRejectsBadParameters) {
  testing::NodeRunner runner("OneEuroFilter", {{"min_cutoff", "1"}, {"beta", "0"}});
  runner.push("TRACKS", frame(0, {faceAt(100)}), 0).push("TRACKS", frame(1, {faceAt(110)}), 1);
  runner.run();
  const auto out = runner.values<tracking::FaceTracks>("TRACKS");
  ASSERT_EQ(out.size(), 2u);
  const double moved = out[1].faces[0].landmarks(0, 0) - out[0].faces[0].landmarks(0, 0);
  EXPECT_GT(moved, 0);
  EXPECT_LT(moved, 10);
  for (const auto& [key, value] : {std::pair{"min_cutoff", "0"}, {"beta", "-1"}, {"expression_min_cutoff", "-2"}})
    EXPECT_THROW(testing::NodeRunner("OneEuroFilter", {{key, value}}), std::invalid_argument) << key << " = " << value;
}

}  // namespace
}  // namespace dde::smoothing
