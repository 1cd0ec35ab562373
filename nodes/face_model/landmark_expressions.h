// Which expressions a fit to the 68 landmarks may use. ICT's eyeLook* shapes turn the eyeball
// and move the eyelids a little with it; the landmarks see only the lids, so a landmark fit
// uses eyeLookDown to close an eye and eyeLookIn to narrow a face (measured on the training
// photos: models/expressions.md) where the face blinks or smiles. Gaze comes from the pupils
// (nodes/eyes), so every landmark fit — the training fits, post-processing, adaptation —
// holds the eyeLook* weights at 0.
#pragma once

#include <Eigen/Core>

#include "nodes/face_model/face_model.h"

namespace dde::face {

// Per expression of the model, the upper bound of its weight in a landmark fit: 1, or 0 for
// the shapes the landmarks cannot tell (eyeLook*).
Eigen::VectorXd landmarkExpressionBounds(const FaceModel& model);

}  // namespace dde::face
