// 3D face profiling (Zhu et al., CVPR 2016, "Face Alignment Across Large Poses", which built
// 300W-LP from 300-W this way): new training faces at other head poses. The photo is warped
// through its own fitted 3D face turned about the head's centre (face_warp.h): the face
// follows the mesh, the background moves smoothly with the face's edge and stays still at the
// image border. The head is only turned further the way it already faces (either way when
// nearly frontal), so the side that comes into view is the one the photo shows obliquely,
// never the hidden far side. The new face keeps identity, expression and camera; its
// landmarks are the model's under the new pose, the contour from the new silhouette and the
// internal points plus the photo's displacements D.
#pragma once

#include <random>

#include <opencv2/core.hpp>

#include "nodes/face_model/face_model.h"
#include "nodes/fitting/expression_synthesis.h"
#include "nodes/fitting/fit_cache.h"

namespace dde::fitting {

// Where a head faces in the camera: yaw > 0 towards the image's +x, pitch > 0 up (−y),
// radians.
struct HeadAngles {
  double yaw = 0, pitch = 0;
};
HeadAngles headAngles(const Eigen::Quaterniond& rotation);

struct ProfileRange {
  double maxYaw = 45 * 3.14159265358979323846 / 180;    // the issue's ±45°
  double maxPitch = 20 * 3.14159265358979323846 / 180;  // ±20°
};

// A new pose for a copy of `face`: |yaw| uniform between the photo's and maxYaw, on the side
// the face already turns to (faces within 5° of frontal: either side), pitch uniform in
// ±maxPitch.
HeadAngles randomProfile(const FittedFace& face, std::mt19937& random, const ProfileRange& range = {});

// The photo of `face` (gray, already flipped when face.mirrored) with the head turned to
// `target`.
SynthesizedFace rotateFace(const face::FaceModel& model, const FittedFace& face, const cv::Mat& gray,
                           const HeadAngles& target, int index);

}  // namespace dde::fitting
