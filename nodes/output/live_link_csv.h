// The CSV layout of Unreal's Live Link Face app exports ("take" CSV files), so a recording
// imports wherever Live Link Face recordings do (Blender, MotionBuilder, Unreal importers):
//
//   Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,...,TongueOut,HeadYaw,HeadPitch,
//   HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,RightEyeRoll
//   00:00:01:04.500,61,0.02,...
//
// Columns: the 52 ARKit blendshapes in Live Link's CapitalCase order (Unreal's
// ELiveLinkAppleARKitFaceBlendShape: note JawRight before JawLeft and MouthRight before
// MouthLeft, unlike Apple's list), then 9 rotations; BlendShapeCount is their number, 61.
// A last column, Confidence, is ours (FaceTrack::confidence, in [0, 1]); importers that read
// the curves by name or by position up to BlendShapeCount pass over it.
// Some exports spell the second column "BlendshapeCount"; readers match it
// case-insensitively or by position.
//
// Timecode: HH:MM:SS:FF.fff at an integer frame rate, from the frame's presentation time:
// FF is the frame within the second, .fff the fraction of a frame (Unreal's sub-frame), so
// t = HH·3600 + MM·60 + SS + (FF + 0.fff) / fps. Hours are not wrapped at 24.
//
// Rotations (an assumption: Live Link Face's own units are not documented; radians are what
// its exported values look like): HeadYaw/Pitch/Roll in radians, Unity/ARKit-style Euler
// angles of the head rotation in the avatar frame of vmc.h (R = Ry(yaw)·Rx(pitch)·Rz(roll)):
// yaw > 0 turns to the subject's right, pitch > 0 nods down, roll > 0 tilts toward the
// subject's left shoulder; 0 for a frontal face. Left/RightEyeYaw/Pitch/Roll are the eyes'
// rotations relative to the head (FaceTrack::leftEye / rightEye) in the same convention and
// frame as the head's (Live Link Face documents no sign convention for them either): yaw > 0
// looks to the subject's right, pitch > 0 looks down, roll is always 0. So a gaze of
// tracking::EyeGaze's (yaw, pitch), whose signs are the other way round, is written as
// (-yaw, -pitch, 0); an eye whose pupil was not found is written as 0, 0, 0.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "nodes/types/face_track.h"

namespace dde::output {

inline constexpr int kLiveLinkCurveCount = 61;  // 52 blendshapes + 3 head + 6 eye angles

// The 61 curve names in column order.
const std::array<std::string_view, kLiveLinkCurveCount>& liveLinkCurveNames();
// The header line (the curves, then Confidence), without a newline.
std::string liveLinkHeader();
// SECONDS (>= 0) as a timecode at FPS frames per second (FPS >= 1).
std::string liveLinkTimecode(double seconds, int fps);
// Head yaw, pitch, roll in radians (see the top of this file).
std::array<double, 3> headYawPitchRoll(const Eigen::Quaterniond& rotation);
// An eye's yaw, pitch, roll in radians for the CSV (see the top of this file).
std::array<double, 3> eyeYawPitchRoll(const tracking::EyeGaze& eye);
// One row for FACE at SECONDS, without a newline. Numbers are shortest round-trip decimals.
std::string liveLinkRow(const tracking::FaceTrack& face, double seconds, int fps);

}  // namespace dde::output
