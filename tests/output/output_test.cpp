// The output nodes: VMC bundles received by a real OSC server on loopback (names, argument
// types, values, order), a sender with nobody listening that never blocks or throws, and
// the Live Link Face CSV (exact header, one row per tracked frame, values that parse back,
// a clear error on a full disk).
#include <gtest/gtest.h>
#include <lo/lo.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "framework/testing/node_runner.h"
#include "nodes/face_model/face_model.h"
#include "nodes/output/live_link_csv.h"
#include "nodes/output/vmc.h"

namespace dde::output {
namespace {

namespace fs = std::filesystem;

int arkitIndex(std::string_view name) {
  const auto& names = face::arkitNames();
  for (int i = 0; i < face::kArkitCount; ++i)
    if (names[i] == name) return i;
  throw std::logic_error("no ARKit name " + std::string(name));
}

tracking::FaceTrack sampleFace(int id, double jawOpen) {
  tracking::FaceTrack face;
  face.id = id;
  face.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));  // nods down
  face.translation = {1.5, -2, 55};
  face.focal = 600;
  face.blendshapes[arkitIndex("jawOpen")] = jawOpen;
  face.blendshapes[arkitIndex("eyeBlinkLeft")] = 0.25;
  face.blendshapes[arkitIndex("mouthLeft")] = 0.125;
  face.confidence = 0.875;
  // Both eyes look to the subject's left and up; the left eye a little further.
  face.leftEye = {true, {330, 200}, 0.25, 0.125, {}};
  face.rightEye = {true, {290, 201}, 0.1875, 0.125, {}};
  return face;
}

// The direction Unity's forward (+z) points after a bone rotation (x, y, z, w components).
Eigen::Vector3d unityForward(const std::vector<float>& bone) {
  const Eigen::Quaterniond q(bone[6], bone[3], bone[4], bone[5]);
  return q.normalized() * Eigen::Vector3d::UnitZ();
}

tracking::FaceTracks frameWith(std::int64_t index, std::vector<tracking::FaceTrack> faces) {
  return {index, index / 30.0, std::move(faces)};
}

// --- VMC ------------------------------------------------------------------------------

struct Received {
  std::string path, types;
  std::string name;              // first argument when it is a string
  std::vector<float> floats;
};

// A real OSC server on a free loopback port; collects every message, bundles unpacked.
// The kernel picks the port ("0"): liblo's own pick (no port) draws from an unseeded rand(),
// so every test process would get the same port, and parallel tests would hear each other.
class OscReceiver {
 public:
  OscReceiver() {
    server_ = lo_server_new_with_proto("0", LO_UDP, nullptr);
    if (!server_) throw std::runtime_error("cannot open an OSC server");
    lo_server_add_method(server_, nullptr, nullptr, &OscReceiver::onMessage, this);
    sockaddr_storage address{};
    socklen_t length = sizeof address;
    if (getsockname(lo_server_get_socket_fd(server_), reinterpret_cast<sockaddr*>(&address), &length) != 0)
      throw std::runtime_error("cannot read the OSC server's port");
    port_ = ntohs(address.ss_family == AF_INET6 ? reinterpret_cast<sockaddr_in6*>(&address)->sin6_port
                                                : reinterpret_cast<sockaddr_in*>(&address)->sin_port);
  }
  ~OscReceiver() { lo_server_free(server_); }
  int port() const { return port_; }
  // Receives until nothing arrives for 200 ms.
  const std::vector<Received>& drain() {
    while (lo_server_recv_noblock(server_, 200) > 0) {}
    return messages_;
  }

 private:
  static int onMessage(const char* path, const char* types, lo_arg** argv, int argc, lo_message, void* self) {
    Received message{path, types, "", {}};
    // liblo's lo_arg pointers are only 4-byte aligned (OSC's alignment), less than the
    // union's: read the bytes, never the union's members (UBSan flags those).
    for (int i = 0; i < argc; ++i) {
      if (types[i] == 's' && i == 0) message.name = reinterpret_cast<const char*>(argv[i]);
      if (types[i] == 'f') {
        float value;
        std::memcpy(&value, argv[i], sizeof value);
        message.floats.push_back(value);
      }
    }
    static_cast<OscReceiver*>(self)->messages_.push_back(message);
    return 0;
  }
  lo_server server_ = nullptr;
  int port_ = 0;
  std::vector<Received> messages_;
};

TEST(VmcSender, ALoopbackReceiverGetsTheValuesThenApplyThenTheHeadBone) {
  OscReceiver receiver;
  testing::NodeRunner runner("VmcSender", {{"port", std::to_string(receiver.port())}});
  runner.push("TRACKS", frameWith(0, {sampleFace(4, 0.75)}), 0);
  runner.run();
  const auto& messages = receiver.drain();
  ASSERT_EQ(messages.size(), 57u);  // 52 values, Apply, Head, LeftEye, RightEye, Confidence
  for (int i = 0; i < face::kArkitCount; ++i) {
    EXPECT_EQ(messages[i].path, "/VMC/Ext/Blend/Val");
    EXPECT_EQ(messages[i].types, "sf");
    EXPECT_EQ(messages[i].name, face::arkitNames()[i]);
  }
  EXPECT_EQ(messages[arkitIndex("jawOpen")].floats, std::vector<float>{0.75f});
  EXPECT_EQ(messages[arkitIndex("eyeBlinkLeft")].floats, std::vector<float>{0.25f});
  EXPECT_EQ(messages[arkitIndex("tongueOut")].floats, std::vector<float>{0.0f});
  EXPECT_EQ(messages[52].path, "/VMC/Ext/Blend/Apply");
  EXPECT_EQ(messages[52].types, "");
  const Received& head = messages[53];
  EXPECT_EQ(head.path, "/VMC/Ext/Bone/Pos");
  EXPECT_EQ(head.types, "sfffffff");
  EXPECT_EQ(head.name, "Head");
  ASSERT_EQ(head.floats.size(), 7u);
  // First frame: at the rest position. A nod down is +x in Unity too (vmc.h).
  for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(head.floats[k], 0);
  EXPECT_NEAR(head.floats[3], std::sin(0.1), 1e-6);
  EXPECT_NEAR(head.floats[4], 0, 1e-6);
  EXPECT_NEAR(head.floats[5], 0, 1e-6);
  EXPECT_NEAR(head.floats[6], std::cos(0.1), 1e-6);
  // The eye bones: local rotations at position 0. Unity's forward turns towards the avatar's
  // left (-x: the subject's left) and up (+y) by the gaze's yaw and pitch.
  const char* eyeNames[2] = {"LeftEye", "RightEye"};
  const tracking::EyeGaze gazes[2] = {sampleFace(4, 0).leftEye, sampleFace(4, 0).rightEye};
  for (int e = 0; e < 2; ++e) {
    const Received& eye = messages[54 + e];
    EXPECT_EQ(eye.path, "/VMC/Ext/Bone/Pos");
    EXPECT_EQ(eye.types, "sfffffff");
    EXPECT_EQ(eye.name, eyeNames[e]);
    ASSERT_EQ(eye.floats.size(), 7u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(eye.floats[k], 0);
    const Eigen::Vector3d forward = unityForward(eye.floats);
    EXPECT_NEAR(std::atan2(-forward.x(), forward.z()), gazes[e].yaw, 1e-6) << eyeNames[e];
    EXPECT_NEAR(std::asin(forward.y()), gazes[e].pitch, 1e-6) << eyeNames[e];
    const Eigen::Quaterniond expected(face::eyeRotation(gazes[e].yaw, gazes[e].pitch));
    EXPECT_NEAR(eye.floats[3], expected.x(), 1e-6);
    EXPECT_NEAR(eye.floats[4], expected.y(), 1e-6);
    EXPECT_NEAR(eye.floats[5], expected.z(), 1e-6);
    EXPECT_NEAR(eye.floats[6], expected.w(), 1e-6);
  }
  EXPECT_EQ(messages[56].path, "/DDE/Confidence");
  EXPECT_EQ(messages[56].floats, std::vector<float>{0.875f});
}

TEST(VmcSender, AnEyeWithoutAPupilIsSentAtRest) {
  OscReceiver receiver;
  auto face = sampleFace(0, 0);
  face.rightEye = {};
  testing::NodeRunner runner("VmcSender", {{"port", std::to_string(receiver.port())}});
  runner.push("TRACKS", frameWith(0, {face}), 0);
  runner.run();
  const auto& messages = receiver.drain();
  ASSERT_EQ(messages.size(), 57u);
  EXPECT_EQ(messages[55].name, "RightEye");
  EXPECT_EQ(messages[55].floats, (std::vector<float>{0, 0, 0, 0, 0, 0, 1}));
  EXPECT_NE(messages[54].floats[6], 1.0f);  // the left eye still turns
}

TEST(VmcSender, FollowsTheChosenFaceSkipsFramesAndMovesTheHeadInMetres) {
  OscReceiver receiver;
  testing::NodeRunner runner("VmcSender", {{"port", std::to_string(receiver.port())}, {"face", "9"}, {"send_every", "2"}});
  auto moved = sampleFace(9, 0.5);
  runner.push("TRACKS", frameWith(0, {sampleFace(1, 0.1), sampleFace(9, 0.5)}), 0);  // sent
  runner.push("TRACKS", frameWith(1, {sampleFace(1, 0.1)}), 1);                      // no face 9
  runner.push("TRACKS", frameWith(2, {sampleFace(9, 0.6)}), 2);                      // skipped
  moved.translation += Eigen::Vector3d(10, 20, -5);                                   // cm, camera
  runner.push("TRACKS", frameWith(3, {moved}), 3);                                    // sent
  runner.run();
  const auto& messages = receiver.drain();
  ASSERT_EQ(messages.size(), 2 * 57u);
  EXPECT_EQ(messages[arkitIndex("jawOpen")].floats[0], 0.5f);
  EXPECT_EQ(messages[57 + arkitIndex("jawOpen")].floats[0], 0.5f);
  // Camera x right / y down / z forward → avatar x -, y -, z - (metres).
  const auto& head = messages[57 + 53].floats;
  EXPECT_NEAR(head[0], -0.10, 1e-6);
  EXPECT_NEAR(head[1], -0.20, 1e-6);
  EXPECT_NEAR(head[2], 0.05, 1e-6);
}

TEST(VmcSender, MirrorSwapsLeftAndRightAndReflectsTheTurn) {
  OscReceiver receiver;
  auto face = sampleFace(0, 0);
  face.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  testing::NodeRunner runner("VmcSender", {{"port", std::to_string(receiver.port())}, {"mirror", "true"}});
  runner.push("TRACKS", frameWith(0, {face}), 0);
  runner.run();
  const auto& messages = receiver.drain();
  ASSERT_EQ(messages.size(), 57u);
  EXPECT_EQ(messages[arkitIndex("eyeBlinkLeft")].name, "eyeBlinkRight");
  EXPECT_EQ(messages[arkitIndex("eyeBlinkLeft")].floats[0], 0.25f);
  EXPECT_EQ(messages[arkitIndex("mouthLeft")].name, "mouthRight");
  EXPECT_EQ(messages[arkitIndex("jawOpen")].name, "jawOpen");
  EXPECT_NEAR(messages[53].floats[4], -std::sin(0.15), 1e-6);  // the turn reverses
  // The eyes are mirrored too: the avatar's LeftEye follows the subject's right eye and
  // looks to the avatar's right (+x) where the subject looked to their left; up stays up.
  ASSERT_EQ(messages[54].name, "LeftEye");
  ASSERT_EQ(messages[55].name, "RightEye");
  const Eigen::Vector3d left = unityForward(messages[54].floats), right = unityForward(messages[55].floats);
  EXPECT_NEAR(std::atan2(left.x(), left.z()), face.rightEye.yaw, 1e-6);
  EXPECT_NEAR(std::atan2(right.x(), right.z()), face.leftEye.yaw, 1e-6);
  EXPECT_NEAR(std::asin(left.y()), face.rightEye.pitch, 1e-6);
  // Mirroring twice gives the eyes back.
  const VmcEyes eyes = toVmcEyes(face), twice = mirrored(mirrored(eyes));
  EXPECT_TRUE(twice.left.coeffs().isApprox(eyes.left.coeffs()));
  EXPECT_TRUE(twice.right.coeffs().isApprox(eyes.right.coeffs()));
}

TEST(VmcSender, NobodyListeningNeverBlocksOrThrows) {
  int port = 0;
  {
    OscReceiver closed;  // a port that was free a moment ago and is closed again
    port = closed.port();
  }
  testing::NodeRunner runner("VmcSender", {{"port", std::to_string(port)}});
  for (int i = 0; i < 100; ++i) runner.push("TRACKS", frameWith(i, {sampleFace(0, i / 100.0)}), i);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NO_THROW(runner.run());
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  EXPECT_EQ(runner.processCalls(), 100);
}

// Every number a face can carry, made non-finite (issue 31: a hand over the face made
// eyeBlinkLeft NaN on 48 frames, and it reached the avatar's eyelid).
tracking::FaceTrack poisoned(int id) {
  const double nan = std::nan(""), inf = std::numeric_limits<double>::infinity();
  tracking::FaceTrack face = sampleFace(id, 0.75);
  face.blendshapes[arkitIndex("eyeBlinkLeft")] = nan;
  face.blendshapes[arkitIndex("jawOpen")] = -inf;
  face.landmarks(0, 0) = nan;
  face.rotation.w() = nan;
  face.translation.x() = inf;
  face.focal = nan;
  face.confidence = nan;
  face.leftEye.pitch = inf;
  face.rightEye.pupil.x() = nan;
  return face;
}

TEST(VmcSender, NonFiniteValuesAreSentAsTheTracksLastValueOrTheNeutralOne) {
  OscReceiver receiver;
  testing::NodeRunner runner("VmcSender", {{"port", std::to_string(receiver.port())}});
  runner.push("TRACKS", frameWith(0, {sampleFace(4, 0.5)}), 0);
  runner.push("TRACKS", frameWith(1, {poisoned(4)}), 1);
  runner.push("TRACKS", frameWith(2, {poisoned(5)}), 2);  // a new track: nothing to hold
  runner.run();
  const auto& messages = receiver.drain();
  ASSERT_EQ(messages.size(), 3 * 57u);
  for (const Received& message : messages)
    for (float value : message.floats) EXPECT_TRUE(std::isfinite(value)) << message.path << " " << message.name;
  const Received* held = &messages[57];
  EXPECT_EQ(held[arkitIndex("eyeBlinkLeft")].floats, std::vector<float>{0.25f});
  EXPECT_EQ(held[arkitIndex("jawOpen")].floats, std::vector<float>{0.5f});
  EXPECT_EQ(held[53].floats, messages[53].floats);  // the head: the last pose, at the origin
  EXPECT_EQ(held[54].name, "LeftEye");
  EXPECT_EQ(held[54].floats, (std::vector<float>{0, 0, 0, 0, 0, 0, 1}));  // not found: at rest
  EXPECT_EQ(held[55].floats, (std::vector<float>{0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(held[56].floats, std::vector<float>{0.0f});  // confidence: unsure
  const Received* neutral = &messages[114];
  EXPECT_EQ(neutral[arkitIndex("eyeBlinkLeft")].floats, std::vector<float>{0.0f});
  EXPECT_EQ(neutral[arkitIndex("jawOpen")].floats, std::vector<float>{0.0f});
  EXPECT_EQ(neutral[arkitIndex("mouthLeft")].floats, std::vector<float>{0.125f});  // read: sent as it is
  ASSERT_EQ(neutral[53].floats.size(), 7u);
  EXPECT_FLOAT_EQ(neutral[53].floats[6], 1);  // identity rotation
}

TEST(VmcSender, BadParametersAreClearErrors) {
  for (const auto& [key, value, message] :
       {std::tuple{"port", "70000", "parameter 'port' of VmcSender expects a value in [1, 65535], got 70000"},
        std::tuple{"send_every", "0", "parameter 'send_every' of VmcSender expects a value >= 1, got 0"},
        std::tuple{"host", "", "host is empty"}}) {
    try {
      testing::NodeRunner runner("VmcSender", {{key, value}});
      runner.push("TRACKS", frameWith(0, {}), 0);
      runner.run();
      ADD_FAILURE() << "expected an error for " << key;
    } catch (const std::exception& error) {
      EXPECT_STREQ(error.what(), message);
    }
  }
}

// --- Live Link Face CSV ----------------------------------------------------------------

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
  return cells;
}

std::vector<std::string> readLines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(LiveLinkCsv, TheHeaderIsLiveLinkFacesColumnList) {
  EXPECT_EQ(liveLinkHeader(),
            "Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,EyeLookInLeft,EyeLookOutLeft,EyeLookUpLeft,"
            "EyeSquintLeft,EyeWideLeft,EyeBlinkRight,EyeLookDownRight,EyeLookInRight,EyeLookOutRight,EyeLookUpRight,"
            "EyeSquintRight,EyeWideRight,JawForward,JawRight,JawLeft,JawOpen,MouthClose,MouthFunnel,MouthPucker,"
            "MouthRight,MouthLeft,MouthSmileLeft,MouthSmileRight,MouthFrownLeft,MouthFrownRight,MouthDimpleLeft,"
            "MouthDimpleRight,MouthStretchLeft,MouthStretchRight,MouthRollLower,MouthRollUpper,MouthShrugLower,"
            "MouthShrugUpper,MouthPressLeft,MouthPressRight,MouthLowerDownLeft,MouthLowerDownRight,MouthUpperUpLeft,"
            "MouthUpperUpRight,BrowDownLeft,BrowDownRight,BrowInnerUp,BrowOuterUpLeft,BrowOuterUpRight,CheekPuff,"
            "CheekSquintLeft,CheekSquintRight,NoseSneerLeft,NoseSneerRight,TongueOut,HeadYaw,HeadPitch,HeadRoll,"
            "LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll,Confidence");
  EXPECT_EQ(splitCsv(liveLinkHeader()).size(), 64u);
}

TEST(LiveLinkCsv, TimecodesCountFramesAndSubFrames) {
  EXPECT_EQ(liveLinkTimecode(0, 30), "00:00:00:00.000");
  EXPECT_EQ(liveLinkTimecode(0.1, 30), "00:00:00:03.000");   // 3 frames, not 2.999...
  EXPECT_EQ(liveLinkTimecode(1.05, 30), "00:00:01:01.500");  // half-way to frame 2
  EXPECT_EQ(liveLinkTimecode(3723 + 59.0 / 60, 60), "01:02:03:59.000");
  EXPECT_EQ(liveLinkTimecode(0.9999999, 30), "00:00:01:00.000");  // rounds up into the next second
  EXPECT_THROW(liveLinkTimecode(-1, 30), std::invalid_argument);
}

TEST(LiveLinkCsv, HeadAnglesFollowTheDocumentedSigns) {
  auto angles = [](const Eigen::Vector3d& axis, double angle) {
    return headYawPitchRoll(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)));
  };
  // Turning to the subject's left moves the face's forward (-z) toward +x: a negative
  // rotation about camera y, so yaw < 0 (yaw > 0 turns right).
  auto left = angles(Eigen::Vector3d::UnitY(), -0.3);
  EXPECT_NEAR(left[0], -0.3, 1e-12);
  EXPECT_NEAR(left[1], 0, 1e-12);
  EXPECT_NEAR(angles(Eigen::Vector3d::UnitX(), 0.2)[1], 0.2, 1e-12);  // nod down
  EXPECT_NEAR(angles(Eigen::Vector3d::UnitZ(), 0.1)[2], 0.1, 1e-12);  // tilt
  // A combined rotation decomposes back into its parts.
  const Eigen::Quaterniond combined = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()) *
                                      Eigen::AngleAxisd(-0.25, Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitZ());
  const auto ypr = headYawPitchRoll(combined);
  EXPECT_NEAR(ypr[0], 0.4, 1e-12);
  EXPECT_NEAR(ypr[1], -0.25, 1e-12);
  EXPECT_NEAR(ypr[2], 0.15, 1e-12);
}

TEST(LiveLinkCsv, EyeAnglesAreTheEyeRotationInTheHeadsConvention) {
  // The eye columns decompose face::eyeRotation like the head columns decompose the head.
  for (const auto& [yaw, pitch] : {std::pair{0.3, 0.0}, {-0.3, 0.0}, {0.0, 0.3}, {0.2, -0.15}}) {
    const tracking::EyeGaze eye{true, {0, 0}, yaw, pitch, {}};
    const auto ypr = eyeYawPitchRoll(eye);
    const auto asHead = headYawPitchRoll(Eigen::Quaterniond(face::eyeRotation(yaw, pitch)));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(ypr[k], asHead[k], 1e-12) << yaw << " " << pitch << " " << k;
  }
  // Looking to the subject's left (gaze yaw > 0) is a negative yaw, like a head turned left.
  EXPECT_LT(eyeYawPitchRoll({true, {0, 0}, 0.3, 0, {}})[0], 0);
  // No pupil: zeros.
  EXPECT_EQ(eyeYawPitchRoll({false, {0, 0}, 0.3, 0.2, {}}), (std::array<double, 3>{0, 0, 0}));
}

TEST(CsvRecorder, WritesOneRowPerTrackedFrameThatParsesBack) {
  const fs::path file = fs::temp_directory_path() / "dde_output_test" / "nested" / "take.csv";
  fs::remove_all(file.parent_path().parent_path());
  testing::NodeRunner runner("CsvRecorder", {{"path", file.string()}, {"fps", "30"}});
  const int frames = 6;
  for (int i = 0; i < frames; ++i) {
    std::vector<tracking::FaceTrack> faces;
    if (i % 3 != 1) faces.push_back(sampleFace(0, i / 10.0));  // frames 1 and 4 have no face
    runner.push("TRACKS", frameWith(i, faces), i);
  }
  runner.run();
  const auto lines = readLines(file);
  ASSERT_EQ(lines.size(), 1u + 4u);
  EXPECT_EQ(lines[0], liveLinkHeader());
  const auto header = splitCsv(lines[0]);
  const std::vector<int> tracked = {0, 2, 3, 5};
  for (std::size_t r = 0; r < tracked.size(); ++r) {
    const auto cells = splitCsv(lines[r + 1]);
    ASSERT_EQ(cells.size(), header.size());
    // Timecode back to seconds: frame index at 30 fps.
    int hh, mm, ss, ff, sub;
    ASSERT_EQ(std::sscanf(cells[0].c_str(), "%d:%d:%d:%d.%d", &hh, &mm, &ss, &ff, &sub), 5);
    EXPECT_EQ(((hh * 60 + mm) * 60 + ss) * 30 + ff, tracked[r]);
    EXPECT_EQ(sub, 0);
    EXPECT_EQ(cells[1], "61");
    auto column = [&](std::string_view name) {
      for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c] == name) return std::stod(cells[c]);
      throw std::logic_error("no column " + std::string(name));
    };
    EXPECT_EQ(column("JawOpen"), tracked[r] / 10.0);  // exact: shortest round-trip decimals
    EXPECT_EQ(column("EyeBlinkLeft"), 0.25);
    EXPECT_EQ(column("MouthLeft"), 0.125);
    EXPECT_EQ(column("MouthRight"), 0);
    EXPECT_NEAR(column("HeadPitch"), 0.2, 1e-12);
    EXPECT_NEAR(column("HeadYaw"), 0, 1e-12);
    // The eyes in the head's convention: yaw > 0 to the subject's right, pitch > 0 down.
    EXPECT_EQ(column("LeftEyeYaw"), -0.25);
    EXPECT_EQ(column("LeftEyePitch"), -0.125);
    EXPECT_EQ(column("LeftEyeRoll"), 0);
    EXPECT_EQ(column("RightEyeYaw"), -0.1875);
    EXPECT_EQ(column("RightEyePitch"), -0.125);
    EXPECT_EQ(column("RightEyeRoll"), 0);
    EXPECT_EQ(column("Confidence"), 0.875);
  }
  fs::remove_all(file.parent_path().parent_path());
}

TEST(CsvRecorder, NonFiniteValuesAreWrittenAsTheTracksLastValueOrTheNeutralOne) {
  const fs::path file = fs::temp_directory_path() / "dde_output_test_finite" / "take.csv";
  fs::remove_all(file.parent_path());
  testing::NodeRunner runner("CsvRecorder", {{"path", file.string()}, {"fps", "30"}});
  runner.push("TRACKS", frameWith(0, {sampleFace(4, 0.5)}), 0);
  tracking::FaceTracks bad = frameWith(1, {poisoned(4)});
  bad.seconds = std::nan("");  // the time too: the last finite one
  runner.push("TRACKS", bad, 1);
  runner.push("TRACKS", frameWith(2, {poisoned(5)}), 2);
  runner.run();
  const auto lines = readLines(file);
  ASSERT_EQ(lines.size(), 4u);
  const auto header = splitCsv(lines[0]);
  std::vector<std::vector<double>> rows;
  for (std::size_t r = 1; r < lines.size(); ++r) {
    const auto cells = splitCsv(lines[r]);
    ASSERT_EQ(cells.size(), header.size());
    std::vector<double>& row = rows.emplace_back();
    for (std::size_t c = 1; c < cells.size(); ++c) {
      std::size_t used = 0;
      row.push_back(std::stod(cells[c], &used));
      EXPECT_EQ(used, cells[c].size()) << cells[c];
      EXPECT_TRUE(std::isfinite(row.back())) << header[c] << " row " << r << ": " << cells[c];
    }
  }
  EXPECT_EQ(splitCsv(lines[2])[0], splitCsv(lines[1])[0]);  // frame 0's timecode
  auto column = [&](int row, std::string_view name) {
    for (std::size_t c = 1; c < header.size(); ++c)
      if (header[c] == name) return rows[row][c - 1];
    throw std::logic_error("no column " + std::string(name));
  };
  EXPECT_EQ(column(1, "EyeBlinkLeft"), 0.25);
  EXPECT_EQ(column(1, "JawOpen"), 0.5);
  EXPECT_NEAR(column(1, "HeadPitch"), 0.2, 1e-12);  // the last pose
  EXPECT_EQ(column(1, "LeftEyePitch"), 0);          // not found: at rest
  EXPECT_EQ(column(1, "RightEyeYaw"), 0);
  EXPECT_EQ(column(1, "Confidence"), 0);
  EXPECT_EQ(column(2, "EyeBlinkLeft"), 0);
  EXPECT_EQ(column(2, "JawOpen"), 0);
  EXPECT_EQ(column(2, "MouthLeft"), 0.125);
  EXPECT_EQ(column(2, "HeadPitch"), 0);
  fs::remove_all(file.parent_path());
}

TEST(CsvRecorder, AFullDiskStopsWithAMessageNamingTheFile) {
  testing::NodeRunner runner("CsvRecorder", {{"path", "/dev/full"}});
  runner.push("TRACKS", frameWith(0, {sampleFace(0, 0.5)}), 0);
  try {
    runner.run();
    FAIL() << "expected an error";
  } catch (const std::exception& error) {
    EXPECT_STREQ(error.what(), "cannot write CSV /dev/full after 0 rows: No space left on device (the rows before are kept)");
  }
}

TEST(CsvRecorder, BadFpsAndUncreatablePathsAreClearErrors) {
  EXPECT_THROW(
      try { testing::NodeRunner("CsvRecorder", {{"path", "/tmp/dde_unused.csv"}, {"fps", "0"}}); } catch (
          const std::exception& error) {
        EXPECT_STREQ(error.what(), "parameter 'fps' of CsvRecorder expects a value in [1, 1000], got 0");
        throw;
      },
      std::invalid_argument);
  testing::NodeRunner badPath("CsvRecorder", {{"path", "/proc/dde-no-such-dir/take.csv"}});
  badPath.push("TRACKS", frameWith(0, {}), 0);
  try {
    badPath.run();
    FAIL() << "expected an error";
  } catch (const std::exception& error) {
    EXPECT_EQ(std::string(error.what()).rfind("cannot create CSV /proc/dde-no-such-dir/take.csv: ", 0), 0u) << error.what();
  }
}

}  // namespace
}  // namespace dde::output
