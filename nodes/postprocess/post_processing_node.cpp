// PostProcessing: the paper's §4.3 on each face. The regressed shape vector refined against
// the regressed landmarks (E_fit), held near the regression (E_reg) and near the two frames
// before (E_tm), with e kept in [0, 1]; nodes/postprocess/postprocessor.h. The mouth's
// landmarks 48-67 are first read from the frame's pixels at the regressed corners
// (nodes/eyes/mouth_shape.h), where the DDE regressor is least precise; the landmarks out are
// those the fit took, the pose and the blendshapes the refined ones.
//   YAML: - {name: post, type: PostProcessing}
//         edges: regress.TRACKS -> post.TRACKS; post.TRACKS -> check.TRACKS
#include <tbb/parallel_for.h>

#include "framework/node.h"
#include "nodes/eyes/mouth_shape.h"
#include "nodes/face_model/face_model.h"
#include "nodes/postprocess/postprocessor.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

class PostProcessingNode : public Node {
 public:
  static void contract(NodeContract& c) {
    const postprocess::PostProcessOptions defaults;
    c.summary("DDE post-processing (paper 4.3): each face's shape vector refined, e in [0, 1]")
        .input<FaceTracks>("TRACKS", "the regressed tracks")
        .output<FaceTracks>("TRACKS", "the tracks with the refined pose and expression")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<double>("pose_regularization", defaults.regularizationWeight,
                       "w_reg of the pose: how far R and t are held at the regressed ones (the paper's 5)")
        .range(0, 1e6)
        .param<double>("pose_temporal", defaults.temporalWeight,
                       "w_tm of the pose: how far R and t are held near the two frames before (the paper's 1)")
        .range(0, 1e6)
        .param<double>("expression_regularization", defaults.expressionRegularizationWeight,
                       "w_reg of the expression, how far e is held at the regressed e against the landmarks "
                       "(docs/expressions.md)")
        .range(0, 1e6)
        .param<double>("expression_temporal", defaults.expressionTemporalWeight,
                       "w_tm of the expression: how far e is held near the two frames before")
        .range(0, 1e6)
        .param<double>("chin_weight", defaults.chinWeight,
                       "the weight of the regressed chin contour's points 5-11 in E_fit")
        .range(0, 1e6)
        .param<std::string>("mouth_shape_model", "models/mouth_shape.bin",
                            "the mouth-shape reader (dde train --config models/mouth_shape.yaml) whose mouth, read "
                            "from the frame at the regressed corners, the fit and the output landmarks take; empty: "
                            "the regressed mouth")
        .param<double>("mouth_shape_share", 1.0,
                       "with mouth_shape_model: the read mouth's share of the mouth landmarks 48-67 (0: the "
                       "regressed ones, 1: the read ones)")
        .range(0, 1);
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    arkit_ = std::make_unique<face::ArkitMapping>(faceModel_->expressionNames());
    options_.regularizationWeight = params.get<double>("pose_regularization");
    options_.temporalWeight = params.get<double>("pose_temporal");
    options_.expressionRegularizationWeight = params.get<double>("expression_regularization");
    options_.expressionTemporalWeight = params.get<double>("expression_temporal");
    options_.chinWeight = params.get<double>("chin_weight");
    const std::string shapePath = params.get<std::string>("mouth_shape_model");
    if (!shapePath.empty()) {
      mouthShape_ = std::make_unique<eyes::MouthShapeModel>(eyes::MouthShapeModel::load(shapePath));
      mouthShapeShare_ = params.get<double>("mouth_shape_share");
    }
  }

  void process(ProcessContext& ctx) override {
    FaceTracks out = ctx.get<FaceTracks>("TRACKS");
    tbb::parallel_for(std::size_t{0}, out.faces.size(), [&](std::size_t i) {
      FaceTrack& face = out.faces[i];
      auto state = editState(face);
      const postprocess::PostProcessor post(*state->evaluator, options_);
      Eigen::Matrix2Xd landmarks = face.landmarks.transpose();
      if (mouthShape_) {
        if (const auto read = mouthShape_->read(state->gray, eyes::mouthLandmarks(landmarks))) {
          landmarks.middleCols<20>(48) += mouthShapeShare_ * (*read - landmarks.middleCols<20>(48));
          face.landmarks = landmarks.transpose();
        }
      }
      state->shape = post.process(state->shape, landmarks, state->camera, state->bindings,
                                  state->previous ? &*state->previous : nullptr,
                                  state->beforePrevious ? &*state->beforePrevious : nullptr)
                         .shape;
      publishShape(face, state->shape, *arkit_);
      face.state = std::move(state);
    });
    ctx.emit("TRACKS", std::move(out));
  }

 private:
  std::shared_ptr<const face::FaceModel> faceModel_;
  std::unique_ptr<face::ArkitMapping> arkit_;
  postprocess::PostProcessOptions options_;
  std::unique_ptr<eyes::MouthShapeModel> mouthShape_;  // the reader of the mouth's landmarks; none: the regressed
  double mouthShapeShare_ = 1;
};
DDE_NODE(PostProcessing, PostProcessingNode);

}  // namespace
}  // namespace dde::tracking
