// Post-processing of the regressed shape vector (paper §4.3): minimise
//
//   E_tot = E_fit + w_reg·E_reg + w_tm·E_tm      (paper: w_reg = 5, w_tm = 1)
//   E_fit = Σ_k ‖Π(R·B e + t)_(v_k) − s_k‖² + σ²|e|² + λ·e
//                                                 the regressed 2D landmarks S = {s_k}, with the
//                                                 training fits' expression priors (fitting.h)
//   E_reg = ‖P − P̄‖²                              P̄: the regressed shape vector
//   E_tm  = ‖P^(t−2) − 2P^(t−1) + P‖²             the two previous outputs
//
// over P = (e, R, t) with e in [0,1] (the shapes landmarks cannot tell held at 0:
// FaceModel::landmarkExpressionBounds), by L-BFGS-B (LBFGSpp); D then follows as S minus
// the projection. The contour vertex choice is held at the regressed shape's.
//
// E_fit carries the priors of the fits the regressor was trained on, so that the e it gives
// the regressed landmarks means what e meant in training: the same landmark evidence switches
// a shape on. e has its own w_reg, the paper's 5 again since the mouth is read from the pixels
// (nodes/eyes/mouth_shape.h): with the DDE regressor's own mouth, which hardly shows the
// sample clips' subtle smiles, 5 drew the smile to 0 and 50 was kept; with the read mouth, 5
// lets the landmarks move e five times as far as 50 did, and the key shapes gain
// (docs/expressions.md, stage 14). The regression still decides most of e.
//
// Units: E_fit is in pixels². The parts of P are not (e is unitless, R radians, t cm), so
// E_reg and E_tm weigh each coordinate by its effect on the landmarks: the squared norm of its
// Jacobian column over the 68 points (pixels² per unit²), measured at the regressed pose.
// Every term is then "squared pixels of landmark motion" like E_fit, and the paper's weights
// 5 and 1 keep their meaning whatever the face's size in the image.
#pragma once

#include "nodes/face_model/landmarks.h"
#include "nodes/types/shape_vector.h"

namespace dde::postprocess {

struct PostProcessOptions {
  double regularizationWeight = 5.0;  // w_reg of the pose (R, t), paper §4.3
  double temporalWeight = 1.0;        // w_tm of the pose, paper §4.3
  double expressionRegularizationWeight = 5.0;  // w_reg of the expression e (measured: docs/expressions.md)
  double expressionTemporalWeight = 1.0;        // w_tm of the expression e
  // The training fits' expression priors (fitting::FitOptions): landmark noise σ as a fraction
  // of the face size (the landmark box's larger side) and the sparsity w_s.
  double noiseFraction = 0.01;
  double expressionSparsity = 0.5;
  int maxIterations = 40;             // measured: converges in 10-25 on the sample clips
  // The weight of the chin contour's points 5-11 in E_fit: what tells a dropped jaw from parted
  // lips (1: every point alike).
  double chinWeight = 1;
};

struct PostProcessResult {
  tracking::ShapeVector shape;  // e in [0,1]; D = S − projection
  double energy = 0;            // E_tot at the result
  int iterations = 0;
};

class PostProcessor {
 public:
  // EVALUATOR (with the current identity) must outlive the processor.
  PostProcessor(const face::LandmarkEvaluator& evaluator, PostProcessOptions options = {});

  // regressed: P̄; landmarks: S (2 x 68, pixels); previous / beforePrevious: the outputs of
  // the two frames before (none at the start of a track: E_tm is then left out).
  PostProcessResult process(const tracking::ShapeVector& regressed, const Eigen::Matrix2Xd& landmarks,
                            const face::Camera& camera, const face::LandmarkBindings& bindings,
                            const tracking::ShapeVector* previous = nullptr,
                            const tracking::ShapeVector* beforePrevious = nullptr) const;

 private:
  const face::LandmarkEvaluator& evaluator_;
  PostProcessOptions options_;
};

}  // namespace dde::postprocess
