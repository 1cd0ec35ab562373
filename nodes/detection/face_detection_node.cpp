// FaceDetection: face boxes, only when they are needed (paper §4.2: detection for the first
// frame and a lost track), by YuNet (default) or Viola-Jones (nodes/detection/face_detector.h).
// It searches when TrackCheck asks (a loop edge: exactly what the previous frame's tracks
// need; TrackCheck's search_interval), and on every frame without that edge or on the first.
// Boxes are mapped to the 2D regressor's landmark-box convention by the centre shift and size
// ratio `dde train` learnt for the detector (on turned heads a better start than placing the
// mean shape on YuNet's five points: README).
//   YAML: - {name: detect, type: FaceDetection, params: {max_faces: 1}}
//         edges: source.FRAME -> detect.FRAME; loop: check.SEARCH -> detect.SEARCH
#include "framework/node.h"
#include "nodes/types/video_frame.h"
#include "nodes/detection/face_detector.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/types/face_detections.h"

namespace dde::tracking {
namespace {

class FaceDetectionNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("face boxes (YuNet or Viola-Jones) on the frames the tracker asks for")
        .input<capture::VideoFrame>("FRAME", "the video frames")
        .optionalInput<SearchRequest>("SEARCH", "whether to search this frame (TrackCheck's, a loop edge); "
                                                "none: search")
        .output<FaceDetections>("FACES", "face boxes in the landmark-box convention (searched or not)")
        .param<std::int64_t>("max_faces", 1, "boxes emitted at most, the largest first (as the tracker's max_faces)")
        .range(1, 64)
        .param<std::string>("detector", "yunet", "yunet (a CNN, finds turned and small faces) or viola-jones (Haar)")
        .choices({"yunet", "viola-jones"})
        .param<std::string>("detector_model", "",
                            "the detector's model file; empty: $DDE_DATA_DIR/detectors/"
                            "face_detection_yunet_2022mar.onnx, or Debian's Haar cascade")
        .param<std::string>("landmark_model", "models/cpr2d.bin",
                            "the 2D landmark regressor whose box convention the boxes are mapped to");
  }

  void open(const NodeParams& params) override {
    maxFaces_ = params.get<std::int64_t>("max_faces");
    const std::string kind = params.get<std::string>("detector");
    const auto detector = detection::detectorKind(kind);
    if (!detector) throw std::runtime_error("detector: expected yunet or viola-jones, got '" + kind + "'");
    const std::string landmarkModel = params.get<std::string>("landmark_model");
    // Held while the node lives, so the tracker naming the same file shares this copy.
    landmarkModel_ = regression::LandmarkModel2d::shared(landmarkModel);
    mapping_ = *detector == detection::DetectorKind::YuNet ? landmarkModel_->yunetMapping : landmarkModel_->violaJonesMapping;
    if (!mapping_.calibrated)
      throw std::runtime_error(landmarkModel + " has no " + kind + " box mapping: run dde train --config "
                               "models/cpr2d.yaml --out " + landmarkModel + " --calibrate-only");
    detector_ = detection::makeDetector(*detector, params.get<std::string>("detector_model"));
  }

  void process(ProcessContext& ctx) override {
    const auto& frame = ctx.get<capture::VideoFrame>("FRAME");
    FaceDetections out;
    out.searched = !ctx.has("SEARCH") || ctx.get<SearchRequest>("SEARCH").search;
    if (out.searched) {
      std::vector<detection::DetectedFace> faces = detector_->detect(detector_->readsGray() ? frame.grayImage() : frame.image);  // the largest first
      if (static_cast<std::int64_t>(faces.size()) > maxFaces_) faces.resize(static_cast<std::size_t>(maxFaces_));
      for (const detection::DetectedFace& face : faces) out.boxes.push_back(mapping_.toLandmarkBox(face.box));
    }
    ctx.emit("FACES", std::move(out));
  }

 private:
  std::int64_t maxFaces_ = 1;
  std::shared_ptr<const regression::LandmarkModel2d> landmarkModel_;
  regression::DetectorBoxMapping mapping_;
  std::unique_ptr<detection::FaceDetector> detector_;
};
DDE_NODE(FaceDetection, FaceDetectionNode);

}  // namespace
}  // namespace dde::tracking
