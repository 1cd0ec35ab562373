// EyeReading: what the paper does not do, the eyes. Each eye's gaze from its pupil
// (nodes/eyes/gaze.h), placed by the frame's model points and landmarks, gives the ARKit
// eyeLook* weights (landmark fits hold them at 0); with an eyelid model each eye's opening and
// lower lid are read from its pixels (nodes/eyes/eyelid.h) and set eyeBlink and eyeSquint,
// since the regressed lid landmarks hardly move on a blink or a squint. eyeBlink is where the
// measured opening lies between the user model's own openings with that eye's blink at 0 and
// at 1 (the frame's other weights and pose). The measurement's bias differs between a person's
// two eyes, so each eye's opening is divided by its share of the two eyes' median ratios to the
// model over the last opening_history frames of the user; the common level, which drifts with
// the eyes, stays. eyeSquint is where the measured lower lid lies between the user's relaxed
// face (every weight 0) and the same with that eye's squint at 1, in the frame's pose: the
// lower lid's whole rise, whichever weights of the fit also raise it (the measurements:
// docs/expressions.md, stages 8 and 16).
//   YAML: - {name: eyes, type: EyeReading}
//         edges: check.TRACKS -> eyes.TRACKS; eyes.TRACKS -> select.TRACKS
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <optional>

#include "framework/node.h"
#include "nodes/eyes/eyelid.h"
#include "nodes/eyes/gaze.h"
#include "nodes/eyes/pupil.h"
#include "nodes/face_model/face_model.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

class EyeReadingNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("the eyes: gaze (eyeLook*) from the pupils, eyeBlink and eyeSquint from the lids' pixels")
        .input<FaceTracks>("TRACKS", "the tracked faces")
        .output<FaceTracks>("TRACKS", "the faces with their eyes' gaze, opening and eyeLook*/eyeBlink/eyeSquint weights")
        .param<std::string>("eyelid_model", "models/eyelids.bin",
                            "the eyelid reader that sets eyeBlink and eyeSquint from the eyes' pixels; empty: both "
                            "from the expression")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<std::int64_t>("opening_history", 1800, "frames of measured / model lid opening that balance the eyes")
        .range(1, 1000000);
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    blink_ = {faceModel_->expressionIndex("eyeBlink_L"), faceModel_->expressionIndex("eyeBlink_R")};
    arkitBlink_ = {face::arkitIndex("eyeBlinkLeft"), face::arkitIndex("eyeBlinkRight")};
    squint_ = {faceModel_->expressionIndex("eyeSquint_L"), faceModel_->expressionIndex("eyeSquint_R")};
    arkitSquint_ = {face::arkitIndex("eyeSquintLeft"), face::arkitIndex("eyeSquintRight")};
    history_ = static_cast<int>(params.get<std::int64_t>("opening_history"));
    const std::string eyelidPath = params.get<std::string>("eyelid_model");
    if (!eyelidPath.empty()) eyelids_ = std::make_unique<eyes::EyelidModel>(eyes::EyelidModel::load(eyelidPath));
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
    if (!eyelids_) return;
    // Each eye's blink and squint move that eye only, so one face with both at 0 and one with
    // both at 1 give the two eyes' model values at once.
    auto modelImage = [&](Eigen::VectorXd e, const std::array<int, 2>& both, double weight) {
      e[both[0]] = e[both[1]] = weight;
      return state.evaluator->evaluate(e, shape.pose, state.camera, &state.bindings).image;
    };
    const Eigen::Matrix2Xd openImage = modelImage(shape.expression, blink_, 0),
                           shutImage = modelImage(shape.expression, blink_, 1);
    // The relaxed face (every weight 0), and the same with the squints at 1.
    const Eigen::VectorXd relaxed = Eigen::VectorXd::Zero(shape.expression.size());
    const Eigen::Matrix2Xd relaxedImage = modelImage(relaxed, squint_, 0), squintedImage = modelImage(relaxed, squint_, 1);
    std::array<double, 2> open{}, shut{};
    std::array<std::optional<double>, 2> squint;
    for (const int side : {0, 1}) {
      const bool left = side == 0;
      EyeGaze& eye = left ? face.leftEye : face.rightEye;
      const auto reading = eyelids_->read(gray, eyes::eyeLandmarks(points, left), left);
      if (reading) {
        eye.opening = reading->opening;
        squint[side] = eyes::weightBetween(reading->lowerLid, eyes::lowerLidDepth(eyes::eyeLandmarks(relaxedImage, left)),
                                           eyes::lowerLidDepth(eyes::eyeLandmarks(squintedImage, left)));
      }
      open[side] = eyes::landmarkOpening(eyes::eyeLandmarks(openImage, left));
      shut[side] = eyes::landmarkOpening(eyes::eyeLandmarks(shutImage, left));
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
      const double weight = eyes::weightBetween(*eye.opening / share[side], open[side], shut[side]);
      if (std::isfinite(weight)) face.blendshapes[arkitBlink_[side]] = weight;
      if (squint[side]) face.blendshapes[arkitSquint_[side]] = *squint[side];
    }
  }

  std::shared_ptr<const face::FaceModel> faceModel_;
  std::unique_ptr<eyes::EyelidModel> eyelids_;
  std::array<int, 2> blink_{}, arkitBlink_{};    // eyeBlink in e and in the ARKit weights, left / right
  std::array<int, 2> squint_{}, arkitSquint_{};  // eyeSquint, the same
  int history_ = 1800;
  std::map<int, Ratios> ratios_;  // by track id
};
DDE_NODE(EyeReading, EyeReadingNode);

}  // namespace
}  // namespace dde::tracking
