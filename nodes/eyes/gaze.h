// Gaze: each eye's rotation relative to the head from its pupil in the frame, and ARKit's
// eyeLook* weights from it. The DDE paper does not track the eyes; this is the project's own.
//
// Eyeball model. Each eye is a sphere about its centre of rotation, placed relative to the
// eye's corner landmarks (39/36 and 42/45) in model space and scaled with the corner distance,
// so it follows the tracked identity; the constants were measured once on ICT-FaceKit's
// generic neutral mesh (tests/eyes/measure_ict_eyes.py prints them). The visible pupil lies on
// a sphere of radius kPupilRadius about that centre.
//
// Gaze from a pupil. The pupil's view ray (pinhole camera) is intersected with the pupil
// sphere of the posed eyeball (the near intersection; a ray that misses takes the sphere's
// point closest to it), the centre-to-pupil direction is turned into the head (model) frame,
// and yaw/pitch are read in tracking::EyeGaze's convention (yaw > 0 towards the subject's left
// = +x, pitch > 0 up = −y) relative to ICT's neutral eye, whose pupil direction is 6.8° out and
// 0.5° up from the centre: the neutral face looks straight ahead.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "nodes/eyes/pupil.h"
#include "nodes/face_model/arkit.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/types/face_track.h"

namespace dde::eyes {

// Measured on ICT's generic_neutral_mesh.obj, subject's left eye (the right one mirrors x):
// eye corners 42/45 (vertices 3742, 3721) 2.687 cm apart, midpoint (3.152, -3.342, -8.900);
// eyeball centre = centre of a sphere least-squares fitted to the back of the eyeball shell
// (vertices 21451-22220 with z > centre - 0.3, three rounds), radius 1.523 cm: at
// (3.101, -3.603, -7.868); pupil = centroid of the 260 iris vertices PupilDilate_L moves.
inline constexpr double kCornerWidth = 2.687;  // cm, ICT neutral, corner to corner
// Eyeball centre minus the corner midpoint (model axes, cm, at kCornerWidth; x for the left
// eye, negated for the right one).
inline constexpr double kCentreOffset[3] = {-0.0505, -0.2604, 1.0311};
inline constexpr double kEyeballRadius = 1.523;  // cm: the sclera sphere (for drawing/tests)
inline constexpr double kPupilRadius = 1.608;    // cm: centre to the pupil centroid
// ICT's neutral pupil direction from the centre: yaw (outwards for each eye) and pitch.
inline constexpr double kRestYaw = 0.1195;    // rad (6.85°), outwards (+ for the left eye)
inline constexpr double kRestPitch = 0.0088;  // rad (0.51°), up

// An eyeball posed in the model: centre (model space, cm) and pupil-sphere radius.
struct EyeballPlacement {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double pupilRadius = kPupilRadius;
};

// From the 68 model-space landmark points (3 x 68, LandmarkEvaluator::modelPoints).
EyeballPlacement placeEyeball(const Eigen::Matrix3Xd& modelLandmarks, bool leftEye);

// The gaze of an eye whose pupil is at `pupil` (frame pixels). found = true. With the frame's
// 68 landmarks (2 x 68) the eyeball is first slid parallel to the image plane until the
// model's eye-corner midpoint projects onto the landmarks' one: the 2D landmarks (which carry
// DDE's displacements) place the eye more closely than the rigid pose does.
tracking::EyeGaze gazeFromPupil(const Eigen::Vector2d& pupil, bool leftEye,
                                const face::RigidPose& pose, const face::Camera& camera,
                                const Eigen::Matrix3Xd& modelLandmarks,
                                const Eigen::Matrix2Xd* landmarks = nullptr);

// The pupil in the frame for a gaze (the inverse of gazeFromPupil, for tests and drawing).
Eigen::Vector2d pupilFromGaze(double yaw, double pitch, bool leftEye, const face::RigidPose& pose,
                              const face::Camera& camera, const Eigen::Matrix3Xd& modelLandmarks);

// Both steps: locatePupil on the eye's landmarks (2 x 68 frame pixels), then gazeFromPupil.
// found = false (angles 0) when no pupil was found; `observation`, when given, receives the
// pupil locator's result.
tracking::EyeGaze locateGaze(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, bool leftEye,
                             const face::RigidPose& pose, const face::Camera& camera,
                             const Eigen::Matrix3Xd& modelLandmarks,
                             EyeObservation* observation = nullptr,
                             const PupilOptions& options = {});
// The same with the tracker's 68 x 2 landmarks.
tracking::EyeGaze locateGaze(const cv::Mat& gray, const tracking::Landmarks2d& landmarks, bool leftEye,
                             const face::RigidPose& pose, const face::Camera& camera,
                             const Eigen::Matrix3Xd& modelLandmarks,
                             EyeObservation* observation = nullptr,
                             const PupilOptions& options = {});

// The eye rotation at which an eyeLook weight reaches 1, radians. ICT's eyeLook*_L/R shapes do
// not move the eyeball vertices at all (ICT turns the eyeballs outside its blendshapes); they
// turn the lid parts that lie on the eyeball (occlusion and lacrimal meshes) about its centre
// by In 6.1°, Out 5.7°, Up 7.6°, Down 14.7° (tests/eyes/measure_ict_eyes.py). Lids follow the
// eye about 1:1 only in downgaze, so: Down 15°; Up 15°; In and Out 20°, which is also the
// middle of MediaPipe's scale on the sample clips (least squares of its (Out - In) on our yaw
// and back: 14-31° per unit weight).
struct EyeLookRange {
  double in, out, up, down;
};
EyeLookRange defaultEyeLookRange();

// ARKit's eight eyeLook{In,Out,Up,Down}{Left,Right} entries of `arkit` (order of
// face::arkitNames(); the other entries are left alone) from the two eyes' gazes, each in
// [0, 1]. The subject's left eye: yaw > 0 (towards its left) is eyeLookOutLeft, yaw < 0
// eyeLookInLeft; the right eye: yaw > 0 is eyeLookInRight, yaw < 0 eyeLookOutRight; pitch > 0
// is eyeLookUp*, < 0 eyeLookDown*. Eyes turn together, and the measured angles of one eye are
// noisy, so both eyes get the mean of the found eyes' angles; an eye that was not found takes
// the other's; neither found: all eight 0.
void eyeLookWeights(const tracking::EyeGaze& left, const tracking::EyeGaze& right,
                    std::array<double, face::kArkitCount>& arkit,
                    const EyeLookRange& range = defaultEyeLookRange());

}  // namespace dde::eyes
