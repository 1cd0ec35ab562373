// LandmarkFitTracker: a face tracker made of the pieces that exist today — Viola-Jones
// detection when no face is tracked, the 2D CPR landmark regressor started from the previous
// frame's landmarks, and a fit of the DDE shape vector (e, R, t) to them under a fixed
// identity and focal length (both found on the first frame by the fitting module's search).
// It is the paper's first-frame path (§4.2) run on every frame, not the DDE regression of
// §4.2 with adaptation, which will replace it; its output (FaceTracks) is the same.
//   YAML: - {name: track, type: LandmarkFitTracker, params: {landmark_model: models/cpr2d.bin}}
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>

#include "framework/node.h"
#include "nodes/capture/frame.h"
#include "nodes/detection/face_detector.h"
#include "nodes/face_model/arkit.h"
#include "nodes/fitting/fitting.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/tracking/face_track.h"

namespace dde::tracking {
namespace {

class LandmarkFitTrackerNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("tracks one face: detection when lost, 2D landmark regression, 3D shape fit")
        .input<capture::VideoFrame>("FRAME", "the video frames")
        .output<FaceTracks>("TRACKS", "the tracked face (or none) per frame")
        .param<std::string>("landmark_model", "models/cpr2d.bin", "the 2D landmark regressor (dde train)")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<std::int64_t>("guesses", 5, "initial guesses the landmark regressor averages")
        .param<double>("lost_residual", 0.06,
                       "a frame whose mean landmark-to-model distance exceeds this fraction of the face size loses the track");
  }

  void open(const NodeParams& params) override {
    landmarks_ = regression::LandmarkModel2d::load(params.get<std::string>("landmark_model"));
    const std::string faceModelPath = params.get<std::string>("face_model");
    faceModel_ = std::make_unique<face::FaceModel>(
        face::FaceModel::load(faceModelPath.empty() ? face::defaultModelPath() : std::filesystem::path(faceModelPath)));
    fitter_ = std::make_unique<fitting::Fitter>(*faceModel_);
    arkit_ = std::make_unique<face::ArkitMapping>(faceModel_->expressionNames());
    detector_ = std::make_unique<detection::FaceDetector>();
    guesses_ = static_cast<int>(params.get<std::int64_t>("guesses"));
    lostResidual_ = params.get<double>("lost_residual");
  }

  void process(ProcessContext& ctx) override {
    const auto& frame = ctx.get<capture::VideoFrame>("FRAME");
    FaceTracks tracks{frame.index, frame.seconds, {}};
    cv::Mat gray;
    cv::cvtColor(frame.image, gray, cv::COLOR_BGR2GRAY);

    std::optional<regression::Points2d> points;
    if (previous_) {
      points = landmarks_.predict(gray, regression::boundingBox(previousPoints_), guesses_);
    } else if (auto box = detect(gray)) {
      points = landmarks_.predictReboxed(gray, *box, 2, guesses_);
    }
    if (points) {
      fitting::Observation observation;
      observation.points = *points;
      observation.principalPoint = {0.5 * (frame.image.cols - 1), 0.5 * (frame.image.rows - 1)};
      if (!calibrated_) calibrate(observation);
      const fitting::ShapeFit shape = fitter_->fitShape(observation, identity_, focal_, previous_ ? &*previous_ : nullptr);
      const double size = (points->colwise().maxCoeff() - points->colwise().minCoeff()).maxCoeff();
      if (shape.meanResidual <= lostResidual_ * size) {
        previous_ = shape;
        previousPoints_ = *points;
        tracks.faces.push_back(toTrack(shape, *points));
      } else {
        previous_.reset();  // detect again on the next frame
      }
    } else {
      previous_.reset();
    }
    ctx.emit("TRACKS", std::move(tracks));
  }

 private:
  std::optional<cv::Rect2d> detect(const cv::Mat& gray) const {
    const auto faces = detector_->detect(gray);
    if (faces.empty()) return std::nullopt;
    return landmarks_.detectorMapping.calibrated ? landmarks_.detectorMapping.toLandmarkBox(faces.front()) : faces.front();
  }
  // The first face seen: search the focal length and fit the identity (paper §5,
  // "Initialization"); both stay fixed afterwards.
  void calibrate(const fitting::Observation& observation) {
    const fitting::Fit fit = fitter_->fit(observation);
    identity_ = fit.identity;
    focal_ = fit.focal;
    calibrated_ = true;
    spdlog::info("tracker: focal length {:.0f} px from the first face{}", focal_,
                 fit.focalAtBound ? " (at the search bound: the face is too far for perspective to tell)" : "");
  }
  FaceTrack toTrack(const fitting::ShapeFit& shape, const regression::Points2d& points) const {
    FaceTrack track;
    track.id = 0;
    track.landmarks = points;
    track.rotation = shape.pose.rotation;
    track.translation = shape.pose.translation;
    track.focal = focal_;
    track.blendshapes = arkit_->toArkit(shape.expression);
    return track;
  }

  regression::LandmarkModel2d landmarks_;
  std::unique_ptr<face::FaceModel> faceModel_;
  std::unique_ptr<fitting::Fitter> fitter_;
  std::unique_ptr<face::ArkitMapping> arkit_;
  std::unique_ptr<detection::FaceDetector> detector_;
  int guesses_ = 5;
  double lostResidual_ = 0.06;
  bool calibrated_ = false;
  Eigen::VectorXd identity_;
  double focal_ = 0;
  std::optional<fitting::ShapeFit> previous_;
  regression::Points2d previousPoints_;
};
DDE_NODE(LandmarkFitTracker, LandmarkFitTrackerNode);

}  // namespace
}  // namespace dde::tracking
