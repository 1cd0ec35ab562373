// TrackStart: track management before regression. It carries the previous frame's tracks
// (TrackCheck's output over a loop edge) into this frame with the latest calibration from
// adaptation, and starts tracks from face boxes:
// - a box that no track covers is a new face: the 2D landmark regressor's landmarks in it and a
//   shape vector fitted to them under the user's identity and the camera's focal length (paper
//   §4.2, first frame), which the regression then starts from on the same frame;
// - a box that only partly overlaps its best track (IoU above 0.1, below confirm_overlap), and
//   that no other box confirms, means the track slid off the face without being lost (a
//   collapsed or shifted shape TrackCheck cannot see): the box restarts it (the overlaps
//   measured: docs/tuning.md).
// A track that starts after one was lost or restarted takes over that track's user, identity
// and |D| history (most often the same person turned away a moment); a track TrackCheck
// marked as a new user gets a new user number and the mean identity.
//   YAML: - {name: start, type: TrackStart, params: {max_faces: 1}}
//         edges: source.FRAME -> start.FRAME; detect.FACES -> start.FACES;
//                loop: check.TRACKS -> start.PREVIOUS; back: adapt.CALIBRATION -> start.CALIBRATION
#include <algorithm>
#include <map>

#include "framework/node.h"
#include "nodes/types/adaptation_packets.h"
#include "nodes/types/video_frame.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fitting.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/types/face_detections.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

class TrackStartNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("track management: carries the tracks into the frame, starts and restarts them from face boxes")
        .input<capture::VideoFrame>("FRAME", "the video frames")
        .optionalInput<FaceDetections>("FACES", "face boxes (FaceDetection) to start tracks from")
        .optionalInput<FaceTracks>("PREVIOUS", "the previous frame's tracks (TrackCheck's, a loop edge)")
        .optionalInput<adaptation::Calibrations>("CALIBRATION", "the latest adaptation result (a back edge)")
        .output<FaceTracks>("TRACKS", "the tracks to regress on this frame (with its gray image), with last "
                                      "frame's landmarks")
        .param<std::int64_t>("max_faces", 1, "faces tracked at once")
        .range(1, 64)
        .param<double>("focal", 0.0, "focal length in pixels until adaptation estimates it; 0: the image width "
                                     "(a ~53 degree horizontal field of view, a common webcam)")
        .range(0, std::nullopt)
        .param<double>("confirm_overlap", 0.5,
                       "IoU of a track's landmark box and a face box that confirms the track; less restarts it")
        .range(0, 1)
        .param<std::int64_t>("landmark_guesses", 5, "guesses of the 2D regressor that starts a track")
        .range(1, 1000)
        .param<std::string>("landmark_model", "models/cpr2d.bin", "the 2D landmark regressor that starts tracks")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote");
  }

  void open(const NodeParams& params) override {
    faceModel_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    landmarks_ = regression::LandmarkModel2d::shared(params.get<std::string>("landmark_model"));
    fitter_ = std::make_unique<fitting::Fitter>(*faceModel_);
    meanIdentity_ =
        std::make_shared<face::LandmarkEvaluator>(*faceModel_, Eigen::VectorXd::Zero(faceModel_->identityCount()));
    maxFaces_ = static_cast<int>(params.get<std::int64_t>("max_faces"));
    initialFocal_ = params.get<double>("focal");
    confirmOverlap_ = params.get<double>("confirm_overlap");
    landmarkGuesses_ = static_cast<int>(params.get<std::int64_t>("landmark_guesses"));
  }

  void process(ProcessContext& ctx) override {
    const auto& frame = ctx.get<capture::VideoFrame>("FRAME");
    const cv::Mat gray = frame.grayImage();
    if (gray.size() != imageSize_) {
      imageSize_ = gray.size();
      principalPoint_ = {0.5 * (gray.cols - 1), 0.5 * (gray.rows - 1)};
      if (focalSteps_ == 0) focal_ = initialFocal_ > 0 ? initialFocal_ : gray.cols;
    }
    const adaptation::Calibrations* calibrations =
        ctx.has("CALIBRATION") ? &ctx.get<adaptation::Calibrations>("CALIBRATION") : nullptr;
    double distanceScale = 1;
    if (calibrations && calibrations->focalSteps > focalSteps_ && calibrations->focal > 0) {
      // Same image size under the new focal length: the faces' distances scale with it.
      distanceScale = calibrations->focal / focal_;
      focal_ = calibrations->focal;
      focalSteps_ = calibrations->focalSteps;
    }
    static const std::vector<adaptation::UserCalibration> noUsers;
    std::vector<FaceTrack> tracks = carriedTracks(ctx, gray, calibrations ? calibrations->users : noUsers, distanceScale);
    if (ctx.has("FACES")) startFromBoxes(gray, ctx.get<FaceDetections>("FACES").boxes, tracks);

    seeded_.clear();
    for (const FaceTrack& track : tracks) seeded_[track.id] = track;
    FaceTracks out;
    out.frame = frame.index;
    out.seconds = frame.seconds;
    out.faces = std::move(tracks);
    ctx.emit("TRACKS", std::move(out));
  }

 private:
  // Last frame's surviving tracks on this frame, each starting from its final shape vector,
  // under the users' latest identities and the camera's focal length; the tracks seeded last
  // frame that did not survive leave their users for the next new track.
  std::vector<FaceTrack> carriedTracks(const ProcessContext& ctx, const cv::Mat& gray,
                                       const std::vector<adaptation::UserCalibration>& users, double distanceScale) {
    std::vector<FaceTrack> tracks;
    if (ctx.has("PREVIOUS"))
      for (const FaceTrack& previous : ctx.get<FaceTracks>("PREVIOUS").faces) {
        if (!seeded_.count(previous.id)) continue;  // not one of ours
        FaceTrack track = previous;
        auto state = editState(previous);
        state->beforePrevious = std::move(state->previous);
        state->previous = state->shape;
        if (state->newUser) {
          track.user = nextUser_++;
          state->newUser = false;
          state->calibrationSteps = 0;
          state->evaluator = meanIdentity_;
          state->displacementHistory.clear();
          state->spikeFrames = 0;
          state->previousFit.reset();
        }
        state->previous->pose.translation.z() *= distanceScale;
        if (state->beforePrevious) state->beforePrevious->pose.translation.z() *= distanceScale;
        for (const auto& user : users)
          if (track.user == user.user && user.calibration.steps > state->calibrationSteps) {
            state->evaluator = std::make_shared<face::LandmarkEvaluator>(*faceModel_, user.calibration.identity);
            state->calibrationSteps = user.calibration.steps;
          }
        state->camera = {focal_, principalPoint_};
        state->gray = gray;
        track.focal = focal_;
        track.state = std::move(state);
        tracks.push_back(std::move(track));
      }
    for (const auto& [id, seed] : seeded_)
      if (std::none_of(tracks.begin(), tracks.end(), [&](const FaceTrack& t) { return t.id == id; }))
        rememberLostUser(seed);
    return tracks;
  }

  void startFromBoxes(const cv::Mat& gray, const std::vector<cv::Rect2d>& boxes, std::vector<FaceTrack>& tracks) {
    auto iou = [&](const FaceTrack& t, const cv::Rect2d& box) {
      return detection::overlap(regression::boundingBox(t.landmarks), box);
    };
    for (const cv::Rect2d& box : boxes) {
      auto best = std::max_element(tracks.begin(), tracks.end(),
                                   [&](const FaceTrack& a, const FaceTrack& b) { return iou(a, box) < iou(b, box); });
      const double bestOverlap = best == tracks.end() ? 0.0 : iou(*best, box);
      if (bestOverlap >= confirmOverlap_) continue;
      if (bestOverlap > 0.1) {
        const bool confirmedElsewhere = std::any_of(boxes.begin(), boxes.end(), [&](const cv::Rect2d& other) {
          return iou(*best, other) >= confirmOverlap_;
        });
        if (confirmedElsewhere) continue;
        rememberLostUser(*best);
        tracks.erase(best);
      } else if (static_cast<int>(tracks.size()) >= maxFaces_) {
        continue;
      }
      if (auto started = startTrack(gray, box)) tracks.push_back(std::move(*started));
    }
  }

  std::optional<FaceTrack> startTrack(const cv::Mat& gray, const cv::Rect2d& box) {
    FaceTrack track;
    auto state = std::make_shared<TrackState>();
    if (!lostUsers_.empty()) {
      const TrackState& lost = *lostUsers_.back().state;
      track.user = lostUsers_.back().user;
      state->calibrationSteps = lost.calibrationSteps;
      state->evaluator = lost.evaluator;
      state->displacementHistory = lost.displacementHistory;
      lostUsers_.pop_back();
    } else {
      track.user = nextUser_++;
      state->evaluator = meanIdentity_;
    }
    state->model = faceModel_;
    state->camera = {focal_, principalPoint_};
    state->gray = gray;
    const regression::Points2d points = landmarks_->predictReboxed(gray, box, 2, landmarkGuesses_);
    if (!(dataset::interOcularDistance(points) > 2.0)) return std::nullopt;
    const fitting::ShapeFit fit = fitter_->fitShape({points, principalPoint_}, state->evaluator->identity(), focal_);
    state->previous = toShapeVector(fit);
    track.id = nextTrackId_++;
    track.landmarks = points;
    track.focal = focal_;
    track.state = std::move(state);
    return track;
  }

  // A lost or restarted track's user and state, for the next track to start.
  void rememberLostUser(const FaceTrack& track) {
    lostUsers_.push_back({track.user, track.state});
    if (static_cast<int>(lostUsers_.size()) > maxFaces_) lostUsers_.erase(lostUsers_.begin());
  }

  std::shared_ptr<const face::FaceModel> faceModel_;
  std::shared_ptr<const regression::LandmarkModel2d> landmarks_;
  std::unique_ptr<fitting::Fitter> fitter_;
  std::shared_ptr<const face::LandmarkEvaluator> meanIdentity_;
  int maxFaces_ = 1, landmarkGuesses_ = 5;
  double initialFocal_ = 0, confirmOverlap_ = 0.5;
  struct LostUser {
    std::uint64_t user;
    std::shared_ptr<const TrackState> state;
  };
  std::vector<LostUser> lostUsers_;       // most recent last
  std::map<int, FaceTrack> seeded_;       // the tracks emitted last frame, by id
  int nextTrackId_ = 0;
  std::uint64_t nextUser_ = 1;
  double focal_ = 0;
  int focalSteps_ = 0;
  Eigen::Vector2d principalPoint_ = Eigen::Vector2d::Zero();
  cv::Size imageSize_;
};
DDE_NODE(TrackStart, TrackStartNode);

}  // namespace
}  // namespace dde::tracking
