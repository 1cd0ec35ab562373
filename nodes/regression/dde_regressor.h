// The DDE regressor (paper §4): the generic boosted regressor with the DDE shape vector
// P = (e, R, t, D) as its target, regressed for a known identity u and camera Q, and the
// runtime regression of §4.2 (K guesses from the nearest training shapes, averaged).
//
// Target vector (ShapeLayout): e (53) | ω (3, rotation vector of R) | t (3, cm) | D (136, px).
// Rotation is carried as a rotation vector so that guesses, increments and averages are
// plain vector sums ("R + ΔR" of the paper).
//
// Target scaling (algorithm-notes: "the parts have different units"). The ferns store and
// the trainer compares increments in one unit for every part — centimetres of landmark
// motion at the face (pixels / s, with s = f / t_z the face's pixels per centimetre):
//   e_j : × a_j, the RMS landmark motion of expression j at full weight on the mean face,
//         then × w_E (targets.expression_weight);
//   ω   : × r, the RMS distance of the landmarks from the model origin (the rotation centre);
//   t_x, t_y : cm as they are (1 cm moves every landmark by s px = 1 cm at the face);
//   t_z : × r / t_z (a relative depth change scales the face about its centre);
//   D   : / s, then × w_D (targets.displacement_weight, models/dde.yaml).
// The in-image parts (t_x, t_y and every d_k) are then turned into the head's frame (the
// image direction of its x axis), as ESR learns 2D increments in the similarity frame of the
// mean shape: a fern's output then means the same on a tilted face.
// So an increment of 1 in any coordinate moves landmarks by about 1 cm (D: w_D cm), E_tr (Eq. 7)
// weighs the parts by their visible effect, and the model does not depend on the image resolution.
// Why w_D < 1: the 136 displacements of a training pair (another face's D^r against its own)
// carry ~99% of the residual's square in plain cm, so each stage's target basis and the
// correlation-based feature choice served D alone and the regressor never moved R or t; in
// tracking the displacements then absorbed the head's turns and the landmarks drifted off the
// face (models/dde.md). With w_D = 0.3 the pose is learnt and tracking stays on the face.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"
#include "nodes/regression/boosted_regressor.h"
#include "nodes/regression/shape_placement.h"
#include "nodes/types/shape_vector.h"

namespace dde::regression {

struct ShapeLayout {
  static constexpr int kExpression = 0;
  static constexpr int kRotation = face::kExpressionCount;  // 53
  static constexpr int kTranslation = kRotation + 3;
  static constexpr int kDisplacement = kTranslation + 3;
  static constexpr int kSize = kDisplacement + 2 * face::kLandmarkCount;  // 195
};

Eigen::VectorXd encodeShape(const tracking::ShapeVector& shape);
tracking::ShapeVector decodeShape(const Eigen::VectorXd& target);

// The per-part units of the header comment, measured on the face model.
struct TargetScales {
  Eigen::VectorXd expression;  // w_E·a_j, cm per unit weight (a_j floored so no column is zero)
  double radius = 8.0;         // r, cm
  double displacementWeight = 1.0;  // w_D: the displacements' share of the ferns' unit

  static TargetScales measure(const face::FaceModel& model, double displacementWeight, double expressionWeight = 1.0);
};

// The 2D landmarks S = Π(R·(B(u)e)[v_k] + t) + D of a shape vector.
Eigen::Matrix2Xd shapeLandmarks(const face::LandmarkEvaluator& user, const face::Camera& camera,
                                const tracking::ShapeVector& shape, const face::LandmarkBindings& bindings);

// Where a shape vector meets one image for one identity, camera and frozen vertex choice
// (paper §4.1: the v_k of a training pair stay fixed during regression).
class DdePlacement : public ShapePlacement {
 public:
  DdePlacement(std::shared_ptr<const face::LandmarkEvaluator> user, face::Camera camera,
               const face::LandmarkBindings& bindings, std::shared_ptr<const TargetScales> scales);
  AnchorPoints anchors(const Eigen::VectorXd& estimate) const override;
  Eigen::VectorXd toLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& delta) const override;
  Eigen::VectorXd fromLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& local) const override;

 private:
  Eigen::VectorXd unitsPerCentimetre(const Eigen::VectorXd& estimate) const;  // local = delta ⊙ this
  Eigen::Matrix2d headRoll(const Eigen::VectorXd& estimate) const;            // head frame → image axes
  std::shared_ptr<const face::LandmarkEvaluator> user_;
  face::Camera camera_;
  face::LandmarkEvaluator::LinearLandmarks landmarks_;  // B(u)·e under the fixed v_k
  std::shared_ptr<const TargetScales> scales_;
};

// A training shape vector kept in the model for the runtime guesses (§4.2): its expression,
// displacements (cm at the face, D / s) and its 2D shape S with the centroid removed, in cm
// at the face (S / s), for the nearest-shape distance.
struct TrainingShape {
  Eigen::VectorXf expression;    // 53
  Eigen::Matrix2Xf displacement; // 2 × 68, D / s
  Eigen::Matrix2Xf shape;        // 2 × 68, (S − centroid) / s
};

class DdeModel {
 public:
  static constexpr std::uint32_t kFormatVersion = 2;  // 2: the displacement weight w_D

  BoostedRegressor regressor;
  std::shared_ptr<const TargetScales> scales;
  std::vector<TrainingShape> shapes;
  int defaultGuesses = 10;             // K
  int identityCount = 0;               // of the face model it was trained with
  std::uint64_t trainingFingerprint = 0;

  // The K guesses of §4.2 from the previous frame's shape vector: that shape vector itself,
  // then the K − 1 training shapes nearest to it (distance: RMS of centroid-aligned 2D shapes
  // in cm at the face), each with its expression and displacements (at this face's scale)
  // and the previous pose. Not the paper's rotation of the nearest training shape: with it
  // the guesses were 12-40% NME off on training faces, with the previous pose 3-5%.
  std::vector<tracking::ShapeVector> guesses(const tracking::ShapeVector& previous, const face::LandmarkEvaluator& user,
                                             const face::Camera& camera, int count) const;

  struct Result {
    tracking::ShapeVector shape;  // P̂: the average of the regressed guesses
    Eigen::Matrix2Xd landmarks;   // the average of their 2D landmarks S (each under its own v_k)
  };
  // One frame's regression (§4.2): every guess regressed (in parallel when cores are free,
  // `parallel`), the results averaged. `gray` is CV_8UC1. count −1: defaultGuesses.
  Result regress(const cv::Mat& gray, const tracking::ShapeVector& previous,
                                const std::shared_ptr<const face::LandmarkEvaluator>& user,
                                const face::Camera& camera, int count = -1, int stageCount = -1,
                                bool parallel = true) const;

  void save(const std::filesystem::path& file) const;
  // Throws BinaryFileError naming the file when it is missing, corrupt, of another version or
  // made for a face model with another identity count (`model`, when given).
  static DdeModel load(const std::filesystem::path& file, const face::FaceModel* model = nullptr);

  // Gathers the training shapes' 2D shapes into one matrix for guesses(); call after filling
  // `shapes` (load() does).
  void indexShapes();

 private:
  Eigen::MatrixXf shapeColumns_;  // 136 x shapes.size(): TrainingShape::shape, one per column
};

// The face's pixels per centimetre, s = f / t_z.
double faceScale(const face::Camera& camera, const tracking::ShapeVector& shape);

// The camera a DDE regression of a still photo assumes, with no video to adapt it from: focal
// length 10 face sizes (the larger side of `faceBox`; the median of the training fits),
// principal point at the image centre.
face::Camera stillPhotoCamera(const cv::Rect2d& faceBox, const cv::Size& image);

}  // namespace dde::regression
