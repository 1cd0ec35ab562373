// Fitting the DDE unknowns to 2D landmarks (paper §4.1 "Training data preparation", reused by
// §5.2 re-fitting and §4.2 first frame): given the landmarks S of one image, or of several
// images of one person taken by one camera, find (f, u; e, R, t) minimising
//
//   E = Σ_images [ Σ_k |d_k|² + σ²·w_e·|e|² + Σ_j λ_j·e_j ] + σ²·|u|²,   λ_j = w_s·σ·|J_j|
//   d_k = s_k − Π_f(R·(B(u)e)[v_k] + t),   e in [0,1]
//
// σ is the assumed landmark noise (FitOptions::noiseFraction of the face size, or
// noisePixels), which makes σ²|u|² the Gaussian prior u ~ N(0, I) of ICT's pre-scaled
// identity modes (a MAP estimate). The sparsity term Σ λ_j·e_j keeps the fit from spreading
// small weights over look-alike shapes; the small w_e·|e|² damps the rest. λ_j is scaled by
// |J_j|, how far expression j at full weight moves the 68 landmarks in this image (pixels:
// the frontal mean face's landmark motion times the face's pixels per centimetre,
// face::expressionSparsityWeights): e_j then switches on when the landmarks' evidence for it
// — the residual projected on its direction — exceeds w_s/2 noise standard deviations, the
// same bar for a smile (mouth corners move ~0.1 of the eye distance) as for jawOpen (several
// times more). A bar of w_s·σ² for every shape (w_s = 100, as before) let jawOpen on at 0.7σ
// of evidence but a smile only at 2.9σ, a blink at 6.4σ, a brow at 9σ on a 200 px face: the
// training fits had no smiles, blinks or raised brows (docs/expressions.md). Real labels
// are several σ off the model (mean residual ~7 px), so the bar is set low (w_s = 0.5).
// The shapes landmarks cannot tell (FaceModel::landmarkExpressionBounds: eyeLook*,
// cheekPuff) are held at 0.
//
// Method, for a fixed focal length: coordinate descent between the two blocks that cannot be
// optimised together — the contour vertex choice (re-selected for the current pose) and all
// continuous unknowns (every image's R, t, e and the shared u), fitted jointly by
// Levenberg-Marquardt with the choice frozen, each step a bounded QP because of e ∈ [0,1]
// (ICT's model is linear in u and e, so the Gauss-Newton model is accurate). The best state
// is kept and rounds end when it stops improving. A fresh start (affine fit of the mean face's
// internal landmarks) first runs with the priors 1000×, 100×, 10× stronger so pose settles
// before expression and identity explain details.
// Contour: while fitting, each labelled contour point is bound to the nearest point of the
// projected silhouette (it slides along the jaw line; FitOptions::slidingContour), because the
// model's arc-length sampling of the silhouette jumps by up to ~18 px for a 0.01° turn
// (measured on face_model at 45 cm, f = 800), which no descent method can follow. The result's
// D uses the model's own contour sampling, as the regressor and the runtime do.
// The focal length is searched on a log scale — a coarse scan of fresh fits, then golden
// section, in place of the paper's binary search — between camera distances
// FitOptions::minDistance..maxDistance, each fit warm-started from the nearest f tried.
//
// What one image can and cannot determine (tests/fitting measures it): pose, expression and
// the visible identity are well constrained up to ±30° yaw; f only through perspective
// foreshortening, within 10-20% for a face 30 cm away, not at all for a far face (the search
// ends on its bound: Fit::focalAtBound). At ±60° yaw the hidden half of the jaw line makes the
// contour ambiguous: pose and expression stay close, f does not.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "nodes/dataset/dataset.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/types/shape_fit.h"

namespace dde::fitting {

struct Fit {
  Eigen::VectorXd identity;           // u (shared by all images)
  double focal = 0;                   // f in pixels (shared: one camera)
  std::vector<ShapeFit> shapes;       // one per observation, same order
  double energy = 0;                  // E above at the solution
  bool focalAtBound = false;          // the search ended on its range's edge: f undetermined
  int focalEvaluations = 0;           // fits at a fixed f that the search ran
};

struct FitOptions {
  // Landmark noise σ as a fraction of the face size (larger side of the landmark box). 1%
  // is ~2 px on the 200 px faces of ../shared/data/faces, the order of 300-W's label noise.
  double noiseFraction = 0.01;
  double noisePixels = 0;             // when > 0, σ in pixels instead (e.g. synthetic noise)
  double identityPriorScale = 1.0;    // multiplies σ²|u|² (1 = the N(0, I) prior)
  double expressionPriorScale = 1.0;  // w_e
  // w_s of the sparsity term Σ λ_j·e_j, λ_j = w_s·σ·|J_j| (an L1 prior, linear since e ≥ 0):
  // a shape is switched on when the landmarks' evidence for it exceeds w_s/2 noise standard
  // deviations (see the header). Measured on the training photos (docs/expressions.md): the
  // 25 widest mouths fit mouthSmile 0.37 at 0.5, 0.31 at 1, 0.07 at 4; the 25 closed eyes
  // eyeBlink 0.45 / 0.38 / 0.05; the 25 most ordinary faces keep mouthSmile at 0.03.
  double expressionSparsity = 0.5;
  // Fixed focal length (pixels); when unset f is searched.
  std::optional<double> focal;
  // Fixed identity; when unset u is fitted.
  std::optional<Eigen::VectorXd> identity;
  // Focal search range, as the camera distance of the face in centimetres (f = distance ×
  // pixels per centimetre of the first affine fit): from a face at arm's length to a
  // telephoto shot where perspective is below the noise.
  double minDistance = 20, maxDistance = 600;
  double focalTolerance = 0.01;       // relative width of the final golden-section bracket
  // Contour landmarks slide along the projected silhouette while fitting (see fitting.cpp);
  // the result's D always uses the model's own contour sampling.
  bool slidingContour = true;
  int maxRounds = 6;                  // contour re-selection rounds per fixed f
  int maxSteps = 10;                  // joint Levenberg-Marquardt steps per round
  double relativeTolerance = 1e-4;    // stop a fixed-f fit when E improves by less
};

class Fitter {
 public:
  // The model must outlive the Fitter. Thread-safe: fit() may run on many threads at once.
  explicit Fitter(const face::FaceModel& model, FitOptions options = {});

  // Fits all observations jointly (shared u and f). Throws std::invalid_argument when
  // `images` is empty or a fixed identity has the wrong size.
  Fit fit(const std::vector<Observation>& images) const;
  Fit fit(const Observation& image) const { return fit(std::vector<Observation>{image}); }

  // Fits only the shape vector P of one image for a known camera and identity (paper §5.2
  // re-fit and §4.2 first frame). `start` warm-starts it (e.g. the previous frame).
  ShapeFit fitShape(const Observation& image, const Eigen::VectorXd& identity, double focal,
                    const ShapeFit* start = nullptr) const;

  const FitOptions& options() const { return options_; }

 private:
  const face::FaceModel* model_;
  FitOptions options_;
};

// The contour vertex choice a fit works with (FitOptions::slidingContour, and the DEM
// adapter's re-fits): the model's own choice for this pose, then each labelled contour point
// (rows 0-16 of `points`) bound to the nearest point of the projected silhouette (the chain of
// the vertices the model's samples lie between). Where a landmark sits along the jaw line —
// annotators place it loosely, and the model's arc-length sampling jumps by many pixels for a
// tiny turn, which no descent method can follow — then does not pull the pose; the
// silhouette's shape still does.
face::LandmarkBindings slidingContourBindings(const face::LandmarkEvaluator& evaluator, const Eigen::VectorXd& expression,
                                              const face::RigidPose& pose, const face::Camera& camera,
                                              const dataset::Landmarks& points);

// The fit of the mirrored image (x → width−1−x, principal point mirrored the same way)
// expressed from a fit of the original: the expression with _L/_R swapped and the pose
// reflected in the camera's x = 0 plane (R → M·R·M, t → M·t, M = diag(−1, 1, 1)). The
// identity is not mirrored (ICT's modes are not left/right symmetric); tests use these to
// compare a fit of mirrored landmarks with the mirror of a fit.
Eigen::VectorXd mirrorExpression(const face::FaceModel& model, const Eigen::VectorXd& expression);
face::RigidPose mirrorPose(const face::RigidPose& pose);

}  // namespace dde::fitting
