// DEM adaptation (paper §5.2): from the representative frames of one user, update the
// frame-invariant unknowns — the identity u and the camera's focal length f — and re-fit
// every keyframe's shape vector (e, R, t) under them.
//
// The paper solves u (fixed f and shapes), then f (Eq. 11, closed form), then re-fits the
// shapes, once per step. Taken literally that cannot converge: with the poses fixed, Eq. 11
// returns the f they were fitted with, and u alone absorbs the focal error (docs/tuning.md).
// f is told apart only by perspective, and the identity's depth, the faces' distances and
// f trade against each other along a long, flat valley that alternating blocks crawl along.
// So each step solves them together: Levenberg-Marquardt on
//
//   E = Σ_l [ |s_l − Π_f(R_l·B(u)e_l + t_l)|² + σ_e,l²|e_l|² + λ_l·e_l ] + σ̄²|u|² [+ focal prior],  e ∈ [0,1]
//
// over (u, log f) and every keyframe's (ω, t, e) at once — fitting::Fitter's energy (λ_l its
// sparsity prior, w_s·σ_e,l·|J|, with the adapter's own w_s), solved with a Schur complement over the
// keyframes' blocks (cost linear in the keyframes) — in `rounds` rounds that each first
// re-bind the contour landmarks to the nearest silhouette point (fitting's sliding contour).
// Each translation is solved for as (t_x/t_z, t_y/t_z, log(t_z/f)), which makes the valley a
// straight line.
// Then, as the paper, every keyframe's P is re-fitted under the new (u, f) with
// fitting::Fitter::fitShape and fitting's own priors, so that the vectors the selector gets
// back compare with the tracker's. σ is the landmark noise, so σ²|u|² is the N(0, I) prior
// of ICT's pre-scaled identity modes (as fitting): set it to the tracker's noise.
//
// One adaptation step runs each time the selector (keyframe_selector.h, run by the tracker)
// accepts a frame. Not thread-safe: the asynchronous DemAdaptation node owns one per user.
#pragma once

#include <vector>

#include "nodes/adaptation/keyframe_selector.h"
#include "nodes/fitting/fitting.h"
#include "nodes/types/adaptation_packets.h"

namespace dde::adaptation {

struct AdapterOptions {
  // Landmark noise σ, as fitting::FitOptions: it weighs the identity's N(0, I) prior (σ²|u|²)
  // (and the focal prior) against the landmark error.
  double noiseFraction = 0.01;  // of the face size
  double noisePixels = 0;       // when > 0, σ in pixels instead (e.g. synthetic noise)
  // σ_e of the expression priors (σ_e²|e_l|², λ_l = w_s·σ_e·|J|) in the joint solve and the
  // re-fit, as a fraction of the face size: fitting's and post-processing's, so that a
  // keyframe's e is as free as in tracking. At the tracker's larger σ (DemAdaptation's
  // landmark_noise) they held the keyframes' e down, each frame its own prior against one for
  // the identity they share, and the identity took the representative frames' smiles and open
  // mouths (docs/expressions.md, stage 15). With noisePixels, σ_e = σ.
  double expressionNoiseFraction = fitting::FitOptions{}.noiseFraction;
  // w_s of the expressions' sparsity prior λ = w_s·σ_e·|J| in the joint solve, as
  // fitting::FitOptions::expressionSparsity (whose default the re-fit uses). A strong prior
  // pulls e down and biases f.
  double expressionSparsity = 0.5;
  // Contour re-selection + joint solve per step, and when a solve stops (the trade of accuracy
  // against time per step: docs/tuning.md).
  int rounds = 2;
  // Levenberg-Marquardt steps per round at most: the solve rarely meets the tolerance, and more
  // steps cost time without moving f (docs/tuning.md).
  int iterations = 12;
  double relativeTolerance = 1e-5;  // a round ends when a step lowers the energy by less
  // A prior on the focal length, Σ_l σ_l²·((log f − log focalPrior) / focalSpread)², off
  // while focalPrior is 0. The perspective cue is a few pixels, and real landmarks' errors
  // are not independent noise: the model's mismatch pulls f the same way in every keyframe,
  // so the prior counts once per keyframe and does not fade as they accumulate. Without it f
  // wandered to weak perspective on the sample clips (docs/tuning.md).
  double focalPrior = 0;     // pixels
  double focalSpread = 0.3;  // standard deviation of log f
};

class DemAdapter {
 public:
  // The model must outlive the adapter. `initial` is the starting calibration (the mean
  // identity and the first frame's focal-length search, paper §5 "Initialization").
  DemAdapter(const face::FaceModel& model, Calibration initial, AdapterOptions options = {});

  // Adds a representative frame (one the selector accepted): its landmarks and the shape
  // vector tracking gave it under the current calibration; then runs one adaptation step.
  void addKeyframe(const fitting::Observation& image, const fitting::ShapeFit& tracked);

  const Calibration& calibration() const { return calibration_; }
  int keyframeCount() const { return static_cast<int>(keyframes_.size()); }
  // V = (R, e) of every keyframe as last re-fitted: the selector's new set (paper §5.2, "the
  // PCA space for frame selection is updated accordingly").
  std::vector<Eigen::VectorXd> keyframeVectors() const;

  // The camera is shared by all users of one camera: another user's adaptation moved f.
  // The keyframes' distances move with it (same image size, see solveFocal).
  void setFocal(double focal);

  // A new user: forget the keyframes, the identity back to the mean; the focal length stays
  // (the camera did not change).
  void reset();

 private:
  struct Keyframe {
    fitting::Observation image;
    fitting::ShapeFit shape;   // P as last re-fitted (fitting::Fitter::fitShape)
    fitting::ShapeFit solved;  // (e, R, t) of the joint solve, its next start
    Eigen::VectorXd target;   // the landmarks as the Jacobians' 136-vector
    double sigma2 = 0;        // σ² of its landmarks (the identity prior's share)
    double expressionSigma2 = 0;  // σ_e² of its expression prior
    Eigen::VectorXd sparsity; // λ of its sparsity prior (face::expressionSparsityWeights)
  };
  void adapt();
  void rebindContours();
  void solveJointly();
  double keyframeEnergy(const face::LandmarkEvaluator& evaluator, const Keyframe& keyframe,
                        const fitting::ShapeFit& shape, double focal) const;

  const face::FaceModel& model_;
  AdapterOptions options_;
  fitting::Fitter refitter_;
  Calibration calibration_;
  std::vector<Keyframe> keyframes_;
};

}  // namespace dde::adaptation
