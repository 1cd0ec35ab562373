// FaceTracker: the tracker of face_tracker.h as a node. Face boxes come from a FaceDetection
// node; representative frames go to the asynchronous DemAdaptation node, whose calibrations
// come back over a back edge, so tracking never waits for adaptation.
//   YAML: - {name: track, type: FaceTracker, params: {regressor: dde, max_faces: 1}}
//         edges: source.FRAME -> track.FRAME; detect.FACES -> track.FACES;
//                track.KEYFRAMES -> adapt.KEYFRAMES; back: adapt.CALIBRATION -> track.CALIBRATION
#include <opencv2/imgproc.hpp>

#include "framework/node.h"
#include "nodes/adaptation/adaptation_packets.h"
#include "nodes/capture/frame.h"
#include "nodes/tracking/face_tracker.h"
#include "nodes/tracking/face_detections.h"

namespace dde::tracking {
namespace {

class FaceTrackerNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("tracks faces: DDE regression, post-processing, representative frames (paper Fig. 2)")
        .input<capture::VideoFrame>("FRAME", "the video frames")
        .optionalInput<FaceDetections>("FACES", "face boxes (FaceDetection) to start tracks from")
        .optionalInput<adaptation::Calibrations>("CALIBRATION", "the latest adaptation result (a back edge)")
        .output<FaceTracks>("TRACKS", "the tracked faces (or none) per frame")
        .output<adaptation::Keyframes>("KEYFRAMES", "representative frames for adaptation")
        .param<std::string>("regressor", "dde",
                            "where each frame's landmarks come from: dde (the paper's DDE regression and "
                            "post-processing) or cpr2d (the 2D regressor and a shape fit; see face_tracker.h)")
        .choices({"dde", "cpr2d"})
        .param<std::string>("model", "models/dde.bin", "the DDE regressor (regressor: dde)")
        .param<std::string>("landmark_model", "models/cpr2d.bin", "the 2D regressor (starts every track)")
        .param<std::string>("eyelid_model", "models/eyelids.bin",
                            "the eye-opening regressor that sets eyeBlink from the eyes' pixels; empty: eyeBlink "
                            "from the regressed expression")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<std::int64_t>("max_faces", 1, "faces tracked at once")
        .range(1, 64)
        .param<std::int64_t>("guesses", 0, "DDE: K guesses regressed per face and frame; 0: the model's")
        .range(0, 1000)
        .param<double>("focal", 0.0, "focal length in pixels until adaptation estimates it; 0: the image width")
        .range(0, std::nullopt)
        .param<double>("lost_displacement", 0.15,
                       "a face whose mean displacement exceeds this x the eye-corner distance is lost")
        .range(0, 100)
        .param<std::string>("appearance_model", "models/appearance.bin",
                            "the face check behind each face's confidence; empty: confidence from the displacements")
        .param<double>("lost_confidence", 0.5,
                       "a track whose confidence stays below this for lost_frames frames ends (and a new track "
                       "below it on its first frame is never reported)")
        .range(0, 1)
        .param<std::int64_t>("lost_frames", 2, "frames in a row below lost_confidence that end a track")
        .range(1, 1000)
        .param<double>("expression_regularization", postprocess::PostProcessOptions{}.expressionRegularizationWeight,
                       "DDE post-processing: w_reg of the expression, how far e is held at the regressed e against "
                       "the landmarks (the pose keeps the paper's 5; models/expressions.md)")
        .range(0, 1e6)
        .param<bool>("parallel_guesses", false,
                     "regress a face's K guesses on several cores (worth it when cores are idle: on 2 cores, with "
                     "detection and adaptation beside it, it measured a worse p99)");
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    FaceTrackerOptions options;
    const std::string source = params.get<std::string>("regressor");
    if (source == "dde") {
      options.source = LandmarkSource::Dde;
      regressor_ = std::make_unique<regression::DdeModel>(
          regression::DdeModel::load(params.get<std::string>("model"), faceModel_.get()));
    } else {  // cpr2d (the parameter's choices)
      options.source = LandmarkSource::Cpr2d;
    }
    landmarks_ = regression::LandmarkModel2d::shared(params.get<std::string>("landmark_model"));
    options.maxFaces = static_cast<int>(params.get<std::int64_t>("max_faces"));
    const auto guesses = params.get<std::int64_t>("guesses");
    options.guesses = guesses > 0 ? static_cast<int>(guesses) : -1;
    options.initialFocal = params.get<double>("focal");
    options.lostDisplacement = params.get<double>("lost_displacement");
    options.lostConfidence = params.get<double>("lost_confidence");
    options.lostFrames = static_cast<int>(params.get<std::int64_t>("lost_frames"));
    const std::string appearancePath = params.get<std::string>("appearance_model");
    if (!appearancePath.empty())
      appearance_ = std::make_unique<appearance::FaceAppearanceModel>(appearance::FaceAppearanceModel::load(appearancePath));
    options.parallelGuesses = params.get<bool>("parallel_guesses");
    options.postprocess.expressionRegularizationWeight = params.get<double>("expression_regularization");
    const std::string eyelidPath = params.get<std::string>("eyelid_model");
    if (!eyelidPath.empty()) eyelids_ = std::make_unique<eyes::EyelidModel>(eyes::EyelidModel::load(eyelidPath));
    tracker_ = std::make_unique<FaceTracker>(*faceModel_, regressor_.get(), *landmarks_, options, eyelids_.get(),
                                             appearance_.get());
  }

  void process(ProcessContext& ctx) override {
    if (ctx.has("CALIBRATION")) tracker_->setCalibrations(ctx.get<adaptation::Calibrations>("CALIBRATION"));
    const auto& frame = ctx.get<capture::VideoFrame>("FRAME");
    const cv::Mat gray = frame.grayImage();
    static const std::vector<cv::Rect2d> none;
    const auto& boxes = ctx.has("FACES") ? ctx.get<FaceDetections>("FACES").boxes : none;
    auto result = tracker_->track(gray, frame.index, frame.seconds, boxes);
    if (!result.keyframes.samples.empty()) ctx.emit("KEYFRAMES", std::move(result.keyframes));
    ctx.emit("TRACKS", std::move(result.tracks));
  }

 private:
  std::shared_ptr<const face::FaceModel> faceModel_;
  std::unique_ptr<regression::DdeModel> regressor_;
  std::shared_ptr<const regression::LandmarkModel2d> landmarks_;
  std::unique_ptr<eyes::EyelidModel> eyelids_;
  std::unique_ptr<appearance::FaceAppearanceModel> appearance_;
  std::unique_ptr<FaceTracker> tracker_;
};
DDE_NODE(FaceTracker, FaceTrackerNode);

}  // namespace
}  // namespace dde::tracking
