// New training faces by expression transfer: a fitted photo re-rendered with another
// expression. The photo is warped through its own fitted 3D face: every pixel the face mesh
// covers under the new expression takes the colour of the same mesh point under the fitted
// one (per-triangle affine, nearest surface wins); the rest of the photo stays. The new face
// keeps the photo's identity, pose, camera and displacements D; its landmarks are the model's
// under the new expression plus D.
//
// Why: the 946 training photos hardly smile or raise their brows (docs/expressions.md), so
// the regressor shrinks those expressions. Only shapes that move the skin over what the photo
// already shows are drawn (smiles, brows): opening a closed mouth or shutting an eye would
// need pixels the photo does not have.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fit_cache.h"

namespace dde::fitting {

struct SynthesizedFace {
  FittedFace face;  // name: the photo's with "#expression<k>"
  cv::Mat image;    // CV_8UC1, the (possibly mirrored) photo with the new expression
};

// The photo of `face` (gray, already flipped when face.mirrored) with expression `target`.
SynthesizedFace transferExpression(const face::FaceModel& model, const FittedFace& face, const cv::Mat& gray,
                                   const Eigen::VectorXd& target, int index);

// Which shapes the random expressions change.
struct SynthesisShapes {
  bool smiles = true;  // mouthSmile_L/R (and cheekSquint at half), symmetric or lopsided one
                       // time in three; only on closed mouths (fitted jawOpen <= 0.15)
  bool brows = true;   // raised (browInnerUp, browOuterUp) three times in four, else lowered
};

// A random expression for a copy of `fitted`: a smile, brows, or both (with both kinds on),
// each at 0.3-1.0; the fitted weights of the other shapes stay. With both kinds an open mouth
// gets brows; with smiles alone its copy keeps the fitted expression.
Eigen::VectorXd randomExpression(const face::FaceModel& model, const Eigen::VectorXd& fitted, std::mt19937& random,
                                 const SynthesisShapes& shapes = {});

// A grid to look at: per face the photo and its synthesized copy side by side, cropped about
// the landmarks, with the landmarks in green (cells `cellSize` px square, `columns` pairs a row).
cv::Mat synthesisSheet(const std::vector<const FittedFace*>& originals, const std::vector<cv::Mat>& originalImages,
                       const std::vector<SynthesizedFace>& synthesized, int columns = 4, int cellSize = 200);

}  // namespace dde::fitting
