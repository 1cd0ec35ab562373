// DEM adaptation (paper §5.2): from the representative frames of one user, update the
// frame-invariant unknowns — the identity u, then the camera's focal length f — and re-fit
// every keyframe's shape vector under them.
//
//   1. u: fix f and each keyframe's (e, R, t) and minimise Σ_l Σ_k |s_k^l − Π(R_l·B(u)e_l + t_l)|²
//      + σ²|u|² (Gauss-Newton; σ the landmark noise, so σ²|u|² is the N(0, I) prior of ICT's
//      pre-scaled identity modes, as in fitting).
//   2. f: with u and the shape vectors fixed, minimise Eq. 10 over f. Taken literally (poses
//      fixed), Eq. 11's closed form returns the f the poses were fitted with; so f moves
//      together with the faces' distances (f → αf, t_z → α·t_z: same image size, different
//      foreshortening), a 1D search (see solveFocal).
//   3. re-fit (e, R, t) of every keyframe for the new (u, f) (fitting::Fitter::fitShape).
//
// One adaptation step runs each time the selector (keyframe_selector.h, run by the tracker)
// accepts a frame; the paper solves u and f once per step, not alternating to convergence
// (its time budget). Not thread-safe: the asynchronous DemAdaptation node owns one per user.
#pragma once

#include <memory>
#include <vector>

#include "nodes/adaptation/keyframe_selector.h"
#include "nodes/fitting/fitting.h"

namespace dde::adaptation {

struct Calibration {
  Eigen::VectorXd identity;  // u
  double focal = 0;          // f, pixels
  int steps = 0;             // adaptation steps that produced it (0: the initial guess)
};

struct AdapterOptions {
  double noiseFraction = 0.01;  // σ as a fraction of the face size, as fitting::FitOptions
  int identityIterations = 3;   // Gauss-Newton steps for u per adaptation step (measured:
                                // the third changes the landmark error by < 1%)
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
    fitting::ShapeFit shape;
  };
  void adapt();
  void solveIdentity();
  void solveFocal();
  double focalEnergy(double scale) const;
  void refitKeyframes();

  const face::FaceModel& model_;
  AdapterOptions options_;
  fitting::Fitter fitter_;
  Calibration calibration_;
  std::vector<Keyframe> keyframes_;
  std::unique_ptr<face::LandmarkEvaluator> evaluator_;  // for the current identity
};

}  // namespace dde::adaptation
