// The VMC protocol (Virtual Motion Capture, https://protocol.vmc.info) over OSC/UDP, as
// VSeeFace, VNyan, Warudo and other VMC receivers read it. One frame is one OSC bundle:
//
//   /VMC/Ext/Blend/Val   s:name f:value      × 52, ARKit names (eyeBlinkLeft ... tongueOut)
//   /VMC/Ext/Blend/Apply                     after the values: the receiver applies them
//   /VMC/Ext/Bone/Pos    s:"Head" f:px py pz f:qx qy qz qw
//   /VMC/Ext/Bone/Pos    s:"LeftEye" f:0 0 0 f:qx qy qz qw      then "RightEye" likewise
//   /DDE/Confidence      f:value             the face's confidence in [0, 1] (FaceTrack::confidence);
//                                            not part of VMC: receivers ignore addresses they do not know
//
// Axes. The tracker's head pose maps model space to an OpenCV camera (x image-right, y down,
// z forward, centimetres; model space is the face seen frontally: x the subject's left, y
// down, z into the head, see face_model.h). A Unity humanoid bone is left-handed with x the
// avatar's right, y up, z out of its face, metres. The avatar's axes are therefore the
// model's negated (x → -x, y → -y, z → -z): a point reflection, which turns right-handed into
// left-handed and leaves every rotation matrix unchanged (P·R·P⁻¹ = R for P = -I), so the
// quaternion's components pass through as they are (nodding down is +x in both; turning to
// the subject's left is -y in both, as Unity's +y turns right). Position: the head's offset
// from where it was on the first frame sent, negated and in metres (receivers usually apply
// only bone rotations; this keeps a receiver that applies positions at the rest pose).
//
// Eyes. LeftEye and RightEye (Unity's humanoid eye bones, children of Head) carry the eyes'
// rotations relative to the head (FaceTrack::leftEye / rightEye), as local rotations with
// position 0: face::eyeRotation(yaw, pitch) in model axes, passed through like the head's
// (P·R·P⁻¹ = R), so a gaze towards the subject's left is a negative turn about Unity's y and
// a gaze up a negative turn about its x. An eye whose pupil was not found is sent at rest.
//
// Mirror: the avatar moves like the subject's mirror image: left and right blendshapes swap
// and the pose is reflected across the avatar's x = 0 plane (position x → -x; quaternion
// (x, y, z, w) → (x, -y, -z, w): turning and tilting change direction, nodding does not).
// The eyes are reflected the same way and swap bones: the subject's left eye drives the
// avatar's RightEye.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "nodes/types/face_track.h"

typedef void* lo_address;  // liblo's opaque handle (lo_types.h)

namespace dde::output {

// The head bone in Unity's axes (see the top of this file).
struct VmcHead {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // metres
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

// The two eye bones' local rotations in Unity's axes (see the top of this file).
struct VmcEyes {
  Eigen::Quaterniond left = Eigen::Quaterniond::Identity();   // the LeftEye bone
  Eigen::Quaterniond right = Eigen::Quaterniond::Identity();  // the RightEye bone
};

// FACE's gaze as the VMC eye bones (rest for an eye whose pupil was not found).
VmcEyes toVmcEyes(const tracking::FaceTrack& face);
// The eyes reflected across the avatar's x = 0 plane, left and right bones swapped.
VmcEyes mirrored(const VmcEyes& eyes);

// FACE's pose as the VMC head bone; ORIGIN is the camera-space translation (cm) the position
// is measured from.
VmcHead toVmcHead(const tracking::FaceTrack& face, const Eigen::Vector3d& origin);
// The head reflected across the avatar's x = 0 plane.
VmcHead mirrored(const VmcHead& head);
// The ARKit name sent for blendshape INDEX; MIRROR swaps Left and Right.
std::string_view vmcBlendName(int index, bool mirror);

// Sends frames to one VMC receiver. Never throws after construction and never waits for a
// receiver: UDP has no connection, and a failed send is counted, not raised.
class VmcClient {
 public:
  // Throws std::invalid_argument for an empty host or a port outside 1..65535.
  VmcClient(const std::string& host, int port);
  ~VmcClient();
  VmcClient(const VmcClient&) = delete;
  VmcClient& operator=(const VmcClient&) = delete;

  // Sends one frame as one bundle (the eyes as given, mirrored with MIRROR like the rest).
  // Returns false (and remembers why) when the send failed.
  bool send(const std::array<double, face::kArkitCount>& blendshapes, const VmcHead& head, double confidence, bool mirror,
            const VmcEyes& eyes = {});

  std::int64_t sent() const { return sent_; }
  std::int64_t failed() const { return failed_; }
  const std::string& lastError() const { return lastError_; }

 private:
  lo_address address_ = nullptr;
  std::int64_t sent_ = 0, failed_ = 0;
  std::string lastError_;
};

}  // namespace dde::output
