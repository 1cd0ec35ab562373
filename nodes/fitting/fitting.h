// Fitting the DDE unknowns to 2D landmarks (paper §4.1 "Training data preparation", reused by
// §5.2 re-fitting and §4.2 first frame): given the landmarks S of one image, or of several
// images of one person taken by one camera, find (f, u; e, R, t) minimising
//
//   E = Σ_images Σ_k |d_k|²  +  σ²·|u|²  +  σ²·w_e·|e|²,   d_k = s_k − Π_f(R·(B(u)e)[v_k] + t)
//
// with e in [0,1]. σ is the assumed landmark noise (FitOptions::noiseFraction of the face
// size), which makes σ²|u|² the Gaussian prior u ~ N(0, I) of ICT's pre-scaled identity modes
// (MAP estimate); the small w_e term only keeps expressions no landmark sees (eyeLook*) at 0.
//
// Method. For a fixed focal length: coordinate descent, each sweep
//   1. re-selects the contour vertices for the current pose (the visible silhouette, via
//      face::LandmarkEvaluator::bindings),
//   2. the pose (R, t) of each image: Levenberg-Marquardt on the 6 pose parameters,
//   3. the expression e of each image: Gauss-Newton steps whose linearised problem is a
//      bounded linear least squares in e (exact box-constrained QP by projected Gauss-Seidel),
//   4. the shared identity u: one regularised linear least squares over all images;
// until the energy stops decreasing. The focal length is searched on a log scale (a coarse
// scan, then golden section, in place of the paper's binary search) between camera distances
// FitOptions::minDistance..maxDistance, warm-starting each fit from the nearest f tried.
// The first pose comes from an affine (scaled orthographic) fit of the mean face's internal
// landmarks, so any yaw the model's contour supports starts in the right basin.
//
// What one image can and cannot determine: pose, expression and the visible identity are well
// constrained; f is only observable through perspective foreshortening, which is comparable
// to the label noise once the face is farther than ~10 face widths, so far-away faces end on
// the maxDistance bound (Fit::focalAtBound) and their f is a guess (tests/fitting measures it).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "nodes/dataset/dataset.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"

namespace dde::fitting {

// One image: its 68 labelled landmarks and its camera's principal point (pixels).
struct Observation {
  dataset::Landmarks points;
  Eigen::Vector2d principalPoint = Eigen::Vector2d::Zero();
};

// The per-image part of the fit: the DDE shape vector P = (e, R, t, D).
struct ShapeFit {
  Eigen::VectorXd expression;         // e, 53 weights in [0,1]
  face::RigidPose pose;               // R, t (model → camera, centimetres)
  dataset::Landmarks displacement;    // D: labelled minus projected landmarks, pixels
  face::LandmarkBindings bindings{};  // vertex choice used (contour for this pose)
  double meanResidual = 0;            // mean |d_k|, pixels
};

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

// The fit of the mirrored image (x → width−1−x, principal point mirrored the same way)
// expressed from a fit of the original: the expression with _L/_R swapped and the pose
// reflected in the camera's x = 0 plane (R → M·R·M, t → M·t, M = diag(−1, 1, 1)). The
// identity is not mirrored (ICT's modes are not left/right symmetric); tests use these to
// compare a fit of mirrored landmarks with the mirror of a fit.
Eigen::VectorXd mirrorExpression(const face::FaceModel& model, const Eigen::VectorXd& expression);
face::RigidPose mirrorPose(const face::RigidPose& pose);

}  // namespace dde::fitting
