// EyeReading: what the paper does not do, the eyes. Each eye's gaze from its pupil
// (nodes/eyes/gaze.h), placed by the frame's model points and landmarks, gives the ARKit
// eyeLook* weights (landmark fits hold them at 0); with an eyelid model each eye's opening is
// read from its pixels (nodes/eyes/eyelid.h) and sets eyeBlink, since the regressed lid
// landmarks hardly move on a blink. eyeBlink is where the measured opening lies between the
// user model's own openings with that eye's blink at 0 and at 1 (the frame's other weights
// and pose). The measurement's bias differs between a person's two eyes, so each eye's opening
// is divided by its share of the two eyes' median ratios to the model over the last
// opening_history frames of the user; the common level, which drifts with the eyes, stays
// (the measurements: models/expressions.md). With a mouth model (nodes/eyes/mouth.h) the
// mouth's inner-lip opening is read from its pixels too and sets jawOpen: the one-parameter fit
// of jawOpen to it, the frame's other weights and pose kept (the regressed inner lips follow a
// wide-open mouth at half its amplitude: models/teacher.md), or with mouth_lips jawOpen and the
// lips' opening fitted together to it and the tracked chin. Off by default: it lifts the
// talking clips' jaw and lowers the expressive ones' (models/expressions.md, stage 13).
//   YAML: - {name: eyes, type: EyeReading}
//         edges: check.TRACKS -> eyes.TRACKS; eyes.TRACKS -> select.TRACKS
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <vector>

#include <Eigen/Cholesky>

#include "framework/node.h"
#include "nodes/eyes/eyelid.h"
#include "nodes/eyes/gaze.h"
#include "nodes/eyes/mouth.h"
#include "nodes/eyes/pupil.h"
#include "nodes/face_model/face_model.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

class EyeReadingNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("the eyes: gaze (eyeLook*) from the pupils, eyeBlink from the lids' pixels, jawOpen from the mouth's with a mouth model")
        .input<FaceTracks>("TRACKS", "the tracked faces")
        .output<FaceTracks>("TRACKS", "the faces with their eyes' gaze, opening and eyeLook*/eyeBlink weights")
        .param<std::string>("eyelid_model", "models/eyelids.bin",
                            "the eye-opening regressor that sets eyeBlink from the eyes' pixels; empty: eyeBlink "
                            "from the expression")
        .param<std::string>("mouth_model", "",
                            "the mouth-opening reader that sets jawOpen from the mouth's pixels (dde train --config "
                            "models/mouth.yaml); empty: jawOpen from the expression")
        .param<bool>("mouth_lips", false,
                     "with mouth_model: the lips may part without the jaw: jawOpen and the lips' opening "
                     "(mouthUpperUp and mouthLowerDown, one increment) fitted to the measured opening and the chin "
                     "landmark; false: jawOpen alone to the opening")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<std::int64_t>("opening_history", 1800, "frames of measured / model lid opening that balance the eyes")
        .range(1, 1000000);
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    blink_ = {faceModel_->expressionIndex("eyeBlink_L"), faceModel_->expressionIndex("eyeBlink_R")};
    arkitBlink_ = {face::arkitIndex("eyeBlinkLeft"), face::arkitIndex("eyeBlinkRight")};
    history_ = static_cast<int>(params.get<std::int64_t>("opening_history"));
    const std::string eyelidPath = params.get<std::string>("eyelid_model");
    if (!eyelidPath.empty()) eyelids_ = std::make_unique<eyes::EyelidModel>(eyes::EyelidModel::load(eyelidPath));
    const std::string mouthPath = params.get<std::string>("mouth_model");
    if (!mouthPath.empty()) {
      mouth_ = std::make_unique<eyes::MouthModel>(eyes::MouthModel::load(mouthPath));
      jaw_ = faceModel_->expressionIndex("jawOpen");
      arkitJaw_ = face::arkitIndex("jawOpen");
      lips_ = params.get<bool>("mouth_lips");
      for (const char* name : {"mouthUpperUp_L", "mouthUpperUp_R", "mouthLowerDown_L", "mouthLowerDown_R"})
        lipShapes_.push_back(faceModel_->expressionIndex(name));
    }
  }

  void process(ProcessContext& ctx) override {
    FaceTracks out = ctx.get<FaceTracks>("TRACKS");
    ratios_ = keptPerUser(ratios_, out.faces, [](std::uint64_t user) { return Ratios{user, {}}; });
    for (FaceTrack& face : out.faces) read(face, ratios_.at(face.id));
    ctx.emit("TRACKS", std::move(out));
  }

 private:
  struct Ratios {  // a user's measured / model lid openings, left and right eye
    std::uint64_t user = 0;
    std::array<std::deque<double>, 2> eyes;
  };

  void read(FaceTrack& face, Ratios& ratios) const {
    const TrackState& state = stateOf(face);
    const cv::Mat& gray = state.gray;
    const ShapeVector& shape = state.shape;
    const Eigen::Matrix2Xd points = face.landmarks.transpose();
    const Eigen::Matrix3Xd modelPoints = state.evaluator->modelPoints(shape.expression, state.bindings);
    face.leftEye = eyes::locateGaze(gray, points, true, shape.pose, state.camera, modelPoints);
    face.rightEye = eyes::locateGaze(gray, points, false, shape.pose, state.camera, modelPoints);
    eyes::eyeLookWeights(face.leftEye, face.rightEye, face.blendshapes);
    if (mouth_) readMouth(face, state, points);
    if (!eyelids_) return;
    std::array<double, 2> open{}, shut{};
    for (const int side : {0, 1}) {
      const bool left = side == 0;
      EyeGaze& eye = left ? face.leftEye : face.rightEye;
      eye.opening = eyelids_->opening(gray, eyes::eyeLandmarks(points, left), left);
      auto modelOpening = [&](double weight) {
        Eigen::VectorXd e = shape.expression;
        e[blink_[side]] = weight;
        return eyes::landmarkOpening(
            eyes::eyeLandmarks(state.evaluator->evaluate(e, shape.pose, state.camera, &state.bindings).image, left));
      };
      open[side] = modelOpening(0), shut[side] = modelOpening(1);
      if (!eye.opening || !(open[side] > 1e-6)) continue;
      std::deque<double>& history = ratios.eyes[side];
      history.push_back(*eye.opening / open[side]);
      if (static_cast<int>(history.size()) > history_) history.pop_front();
    }
    // A median of 0 (an eye read shut on most frames: a hand over it) balances nothing: its
    // share would be 0, and a shut reading over it 0 / 0.
    bool balanced = std::min(ratios.eyes[0].size(), ratios.eyes[1].size()) >= 30;
    const double left = balanced ? historyMedian(ratios.eyes[0]) : 1.0,
                 right = balanced ? historyMedian(ratios.eyes[1]) : 1.0;
    balanced = balanced && left > 1e-6 && right > 1e-6 && std::isfinite(left) && std::isfinite(right);
    const std::array<double, 2> share =
        balanced ? std::array<double, 2>{std::sqrt(left / right), std::sqrt(right / left)} : std::array<double, 2>{1, 1};
    for (const int side : {0, 1}) {
      const EyeGaze& eye = side == 0 ? face.leftEye : face.rightEye;
      if (!eye.opening || !std::isfinite(*eye.opening)) continue;  // the expression's eyeBlink stays
      const double weight = eyes::blinkWeight(*eye.opening / share[side], open[side], shut[side]);
      if (std::isfinite(weight)) face.blendshapes[arkitBlink_[side]] = weight;
    }
  }

  // jawOpen: the weight whose model inner-lip opening (this frame's other weights and pose) is
  // the one read from the mouth's pixels; where none can be read, the expression's stays.
  void readMouth(FaceTrack& face, const TrackState& state, const Eigen::Matrix2Xd& points) const {
    const auto measured = mouth_->opening(state.gray, eyes::mouthLandmarks(points));
    if (!measured || !std::isfinite(*measured)) return;
    const ShapeVector& shape = state.shape;
    const double weight = lips_ ? jawAndLips(*measured, state, points) : eyes::jawWeight(*measured, [&](double w) {
      Eigen::VectorXd e = shape.expression;
      e[jaw_] = w;
      return eyes::mouthOpening(
          eyes::mouthLandmarks(state.evaluator->evaluate(e, shape.pose, state.camera, &state.bindings).image));
    });
    if (std::isfinite(weight)) face.blendshapes[arkitJaw_] = weight;
  }

  // jawOpen j and a lip increment l (added to mouthUpperUp and mouthLowerDown) minimising
  // ((opening - measured) / σo)² + ((chin - tracked chin) / σc)² + weak priors on j - j0 and l,
  // the chin being landmark 8 against 33 along the face's "down" (perpendicular to the eye
  // line) over the eye distance: lips parting without the chin dropping go to the lips. σo is
  // the reading's error on the check clips' labels (0.02-0.07), σc above the tracked chin's
  // (0.02-0.03 within a clip; 0.03 cost the sample clips' jaw: stage 13). Gauss-Newton with
  // numeric derivatives (the model is nearly linear in e), bounds by clamping.
  double jawAndLips(double measured, const TrackState& state, const Eigen::Matrix2Xd& points) const {
    constexpr double kSigmaOpening = 0.05, kSigmaChin = 0.05, kSigmaPrior = 0.5;
    const ShapeVector& shape = state.shape;
    const Eigen::Vector2d eyeLine = points.col(45) - points.col(36);
    const double iod = eyeLine.norm();
    if (!(iod > 1)) return shape.expression[jaw_];
    const Eigen::Vector2d down = Eigen::Vector2d(-eyeLine.y(), eyeLine.x()) / iod;
    const double chinTracked = (points.col(8) - points.col(33)).dot(down) / iod;
    const double j0 = shape.expression[jaw_];
    auto observe = [&](double j, double l) {
      Eigen::VectorXd e = shape.expression;
      e[jaw_] = j;
      for (const int k : lipShapes_) e[k] = std::min(1.0, e[k] + l);
      const Eigen::Matrix2Xd image = state.evaluator->evaluate(e, shape.pose, state.camera, &state.bindings).image;
      return Eigen::Vector2d(eyes::mouthOpening(eyes::mouthLandmarks(image)),
                             (image.col(8) - image.col(33)).dot(down) / iod);
    };
    const Eigen::Vector2d target(measured, chinTracked), sigma(kSigmaOpening, kSigmaChin);
    double j = j0, l = 0;
    for (int iteration = 0; iteration < 2; ++iteration) {
      constexpr double h = 0.05;
      const Eigen::Vector2d f = observe(j, l);
      Eigen::Matrix2d J;
      J.col(0) = (observe(j + h, l) - f) / h;
      J.col(1) = (observe(j, l + h) - f) / h;
      const Eigen::Matrix2d A = sigma.cwiseInverse().asDiagonal() * J;
      const Eigen::Vector2d r = (target - f).cwiseQuotient(sigma);
      Eigen::Matrix2d normal = A.transpose() * A;
      normal.diagonal().array() += 1 / (kSigmaPrior * kSigmaPrior);
      const Eigen::Vector2d right = A.transpose() * r - Eigen::Vector2d(j - j0, l) / (kSigmaPrior * kSigmaPrior);
      const Eigen::Vector2d step = normal.ldlt().solve(right);
      if (!step.allFinite()) break;
      j = std::clamp(j + step[0], 0.0, 1.0);
      l = std::clamp(l + step[1], 0.0, 1.0);
    }
    return j;
  }

  std::shared_ptr<const face::FaceModel> faceModel_;
  std::unique_ptr<eyes::MouthModel> mouth_;
  int jaw_ = -1, arkitJaw_ = -1;  // jawOpen in e and in the ARKit weights
  bool lips_ = false;
  std::vector<int> lipShapes_;  // mouthUpperUp_L/R, mouthLowerDown_L/R in e
  std::unique_ptr<eyes::EyelidModel> eyelids_;
  std::array<int, 2> blink_{}, arkitBlink_{};  // eyeBlink in e and in the ARKit weights, left / right
  int history_ = 1800;
  std::map<int, Ratios> ratios_;  // by track id
};
DDE_NODE(EyeReading, EyeReadingNode);

}  // namespace
}  // namespace dde::tracking
