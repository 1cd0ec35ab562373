// The tracker's regression stage: each track's landmarks S and shape vector P on this frame,
// from where the track was on the frame before (TrackStart's output). Two node types with the
// same ports, so either can stand in the graph:
// - DdeRegression: the paper (§4.2). The DDE regressor from the previous frame's shape vector
//   under the user's identity and the camera's focal length; K guesses averaged.
// - Cpr2dRegression: the 2D landmark regressor from the previous frame's landmark box, then a
//   fit of (e, R, t) to its landmarks under (u, f) (fitting::Fitter::fitShape, warm-started).
//   Its D is a fit residual that grows with the pose: TrackCheck then skips the new-user test.
// The frame's image comes with the tracks (TrackState::gray).
//   YAML: - {name: regress, type: DdeRegression}
//         edges: start.TRACKS -> regress.TRACKS; regress.TRACKS -> post.TRACKS
#include <tbb/parallel_for.h>

#include "framework/node.h"
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fitting.h"
#include "nodes/regression/dde_regressor.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

// Runs `regress` on every face of the frame, in parallel across faces.
template <class Regress>
FaceTracks regressEach(const FaceTracks& in, Regress regress) {
  FaceTracks out = in;
  tbb::parallel_for(std::size_t{0}, out.faces.size(), [&](std::size_t i) {
    FaceTrack& face = out.faces[i];
    auto state = editState(face);
    regress(face, *state);
    face.state = std::move(state);
  });
  return out;
}

class DdeRegressionNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("DDE regression (paper 4.2): each face's shape vector from the previous frame's")
        .input<FaceTracks>("TRACKS", "the tracks to regress (TrackStart's)")
        .output<FaceTracks>("TRACKS", "the regressed landmarks, pose and expression")
        .param<std::string>("model", "models/dde.bin", "the DDE regressor")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<std::int64_t>("guesses", 0, "K guesses regressed per face and frame; 0: the model's")
        .range(0, 1000)
        .param<bool>("parallel_guesses", false,
                     "regress a face's K guesses on several cores (worth it when cores are idle: on 2 cores, with "
                     "detection and adaptation beside it, it measured a worse p99)");
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    regressor_ = std::make_unique<regression::DdeModel>(
        regression::DdeModel::load(params.get<std::string>("model"), faceModel_.get()));
    arkit_ = std::make_unique<face::ArkitMapping>(faceModel_->expressionNames());
    const auto guesses = params.get<std::int64_t>("guesses");
    guesses_ = guesses > 0 ? static_cast<int>(guesses) : -1;
    parallel_ = params.get<bool>("parallel_guesses");
  }

  void process(ProcessContext& ctx) override {
    ctx.emit("TRACKS", regressEach(ctx.get<FaceTracks>("TRACKS"), [&](FaceTrack& face, TrackState& state) {
      if (!state.previous) throw std::invalid_argument("face " + std::to_string(face.id) + " has no previous shape");
      const auto regressed =
          regressor_->regress(state.gray, *state.previous, state.evaluator, state.camera, guesses_, -1, parallel_);
      state.shape = regressed.shape;
      state.bindings = state.evaluator->bindings(regressed.shape.expression, regressed.shape.pose, state.camera);
      state.regressedDisplacements = true;
      face.landmarks = regressed.landmarks.transpose();
      publishShape(face, state.shape, *arkit_);
    }));
  }

 private:
  std::shared_ptr<const face::FaceModel> faceModel_;
  std::unique_ptr<regression::DdeModel> regressor_;
  std::unique_ptr<face::ArkitMapping> arkit_;
  int guesses_ = -1;
  bool parallel_ = false;
};
DDE_NODE(DdeRegression, DdeRegressionNode);

class Cpr2dRegressionNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("2D landmark regression and a shape fit: each face's shape vector without the DDE regressor")
        .input<FaceTracks>("TRACKS", "the tracks to regress (TrackStart's)")
        .output<FaceTracks>("TRACKS", "the regressed landmarks and the fitted pose and expression")
        .param<std::string>("landmark_model", "models/cpr2d.bin", "the 2D landmark regressor")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<std::int64_t>("guesses", 5, "guesses of the 2D regressor per face and frame")
        .range(1, 1000);
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    landmarks_ = regression::LandmarkModel2d::shared(params.get<std::string>("landmark_model"));
    fitter_ = std::make_unique<fitting::Fitter>(*faceModel_);
    arkit_ = std::make_unique<face::ArkitMapping>(faceModel_->expressionNames());
    guesses_ = static_cast<int>(params.get<std::int64_t>("guesses"));
  }

  void process(ProcessContext& ctx) override {
    ctx.emit("TRACKS", regressEach(ctx.get<FaceTracks>("TRACKS"), [&](FaceTrack& face, TrackState& state) {
      const regression::Points2d found = landmarks_->predict(state.gray, regression::boundingBox(face.landmarks), guesses_);
      const fitting::ShapeFit fit =
          fitter_->fitShape({found, state.camera.principalPoint}, state.evaluator->identity(), state.camera.focal,
                            state.previousFit ? &*state.previousFit : nullptr);
      state.previousFit = fit;
      state.bindings = fit.bindings;
      state.shape = toShapeVector(fit);
      state.regressedDisplacements = false;
      face.landmarks = found;
      publishShape(face, state.shape, *arkit_);
    }));
  }

 private:
  std::shared_ptr<const face::FaceModel> faceModel_;
  std::shared_ptr<const regression::LandmarkModel2d> landmarks_;
  std::unique_ptr<fitting::Fitter> fitter_;
  std::unique_ptr<face::ArkitMapping> arkit_;
  int guesses_ = 5;
};
DDE_NODE(Cpr2dRegression, Cpr2dRegressionNode);

}  // namespace
}  // namespace dde::tracking
