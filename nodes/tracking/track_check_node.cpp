// TrackCheck: track management after regression. It judges each face of the frame:
// - lost: its landmarks left the image or collapsed, or they are far from the face model's
//   reach (mean |D| above lost_displacement x the eye-corner distance; good tracks: 0.02-0.08,
//   docs/tuning.md), or the face check (nodes/appearance/face_appearance.h) doubts the crop they
//   place: confidence below lost_confidence on lost_frames frames in a row (the face left, was
//   cut away from or covered), or on a track's first frame (a box that is no face is never
//   reported). Two tracks on one face keep the older. Lost faces are not passed on.
// - a new user (someone else sat down while tracking continued, paper Fig. 8) shows as a spike
//   in the displacements: the previous user's identity no longer fits, so the mean |D| jumps
//   in one frame from its recent median to far above it and stays above it while the
//   regression takes the new face in. A head turn raises |D| as far, but over many frames, so
//   the frames before the jump are already above the median: the "settled" test tells the
//   two apart (docs/tuning.md). Only where D is regressed (not Cpr2dRegression's fit
//   residual). The face is marked, and TrackStart gives it a new user on the next frame.
// Its output goes on to the eyes and frame selection, and back to TrackStart over a loop edge.
// Knowing the tracks, it asks FaceDetection for a search on the next frame (another loop
// edge): while no face is tracked, and every search_interval frames while some are (15
// frames is half a second at 30 fps), for a new user entering and for a track that slid off
// its face without being lost (TrackStart restarts it from the box).
//   YAML: - {name: check, type: TrackCheck}
//         edges: post.TRACKS -> check.TRACKS;
//                loop: check.TRACKS -> start.PREVIOUS; loop: check.SEARCH -> detect.SEARCH
#include <algorithm>
#include <cmath>

#include "framework/node.h"
#include "nodes/appearance/face_appearance.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/types/face_detections.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

class TrackCheckNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("track management: ends lost tracks, gives each face a confidence, spots a new user")
        .input<FaceTracks>("TRACKS", "the regressed (and post-processed) tracks")
        .output<FaceTracks>("TRACKS", "the faces still tracked, with their confidence")
        .output<SearchRequest>("SEARCH", "whether FaceDetection searches the next frame (a loop edge)")
        .param<std::int64_t>("search_interval", 15,
                             "frames between searches while faces are tracked (new users, tracks that slid off)")
        .range(1, 100000)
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
        .param<double>("new_user_spike", 1.8, "a new user: mean |D| above this x its recent median ...")
        .range(1, 100)
        .param<double>("new_user_settled", 1.3, "... right after settled_frames frames below this x it ...")
        .range(1, 100)
        .param<std::int64_t>("settled_frames", 3, "... (a jump, not a turn) ...")
        .range(1, 1000)
        .param<double>("new_user_hold", 1.25, "... then above this x that median ...")
        .range(1, 100)
        .param<std::int64_t>("new_user_frames", 4, "... for this many frames in all")
        .range(1, 1000)
        .param<std::int64_t>("spike_history", 60, "frames of |D| history the median is taken over")
        .range(2, 100000);
  }

  void open(const NodeParams& params) override {
    lostDisplacement_ = params.get<double>("lost_displacement");
    lostConfidence_ = params.get<double>("lost_confidence");
    lostFrames_ = static_cast<int>(params.get<std::int64_t>("lost_frames"));
    newUserSpike_ = params.get<double>("new_user_spike");
    newUserSettled_ = params.get<double>("new_user_settled");
    settledFrames_ = static_cast<int>(params.get<std::int64_t>("settled_frames"));
    newUserHold_ = params.get<double>("new_user_hold");
    newUserFrames_ = static_cast<int>(params.get<std::int64_t>("new_user_frames"));
    spikeHistory_ = static_cast<int>(params.get<std::int64_t>("spike_history"));
    searchInterval_ = params.get<std::int64_t>("search_interval");
    const std::string appearancePath = params.get<std::string>("appearance_model");
    if (!appearancePath.empty())
      appearance_ = std::make_unique<appearance::FaceAppearanceModel>(appearance::FaceAppearanceModel::load(appearancePath));
  }

  void process(ProcessContext& ctx) override {
    const FaceTracks& in = ctx.get<FaceTracks>("TRACKS");
    FaceTracks out;
    out.frame = in.frame;
    out.seconds = in.seconds;
    for (const FaceTrack& face : in.faces) {
      FaceTrack checked = face;
      auto state = editState(face);
      if (!judge(checked, *state)) continue;
      // Two tracks on one face: keep the older (earlier in the list).
      const cv::Rect2d box = regression::boundingBox(checked.landmarks);
      if (std::any_of(out.faces.begin(), out.faces.end(), [&](const FaceTrack& kept) {
            return detection::overlap(regression::boundingBox(kept.landmarks), box) > 0.5;
          }))
        continue;
      checked.state = std::move(state);
      out.faces.push_back(std::move(checked));
    }
    ctx.emit("SEARCH", SearchRequest{out.faces.empty() || (in.frame + 1) % searchInterval_ == 0});
    ctx.emit("TRACKS", std::move(out));
  }

 private:
  // False when the face is lost; sets its confidence and watches its |D| for a new user.
  bool judge(FaceTrack& face, TrackState& state) const {
    const cv::Mat& gray = state.gray;
    const Eigen::Matrix2Xd points = face.landmarks.transpose();
    const double iod = dataset::interOcularDistance(face.landmarks);
    const cv::Rect2d box = regression::boundingBox(face.landmarks);
    const cv::Rect2d image(0, 0, gray.cols, gray.rows);
    const double displacement = iod > 0 ? state.shape.displacements.colwise().norm().mean() / iod : INFINITY;
    if (!(iod > 2.0) || !points.allFinite() || (box & image).area() < 0.5 * box.area() ||
        displacement > lostDisplacement_)
      return false;
    face.confidence = appearance_ ? appearance_->confidence(gray, points)
                                  : std::clamp(1 - displacement / (2 * lostDisplacement_), 0.0, 1.0);
    state.doubtfulFrames = face.confidence < lostConfidence_ ? state.doubtfulFrames + 1 : 0;
    const bool firstFrame = !std::exchange(state.started, true);
    if (state.doubtfulFrames >= lostFrames_ || (firstFrame && state.doubtfulFrames > 0)) return false;

    // New user: |D| jumps far above its recent median straight from frames at that median,
    // and stays above it (header).
    const std::deque<double>& history = state.displacementHistory;
    if (state.regressedDisplacements && state.spikeFrames == 0) {
      if (!history.empty() && static_cast<int>(history.size()) >= spikeHistory_ / 2) {
        const double usual = historyMedian(history);
        const auto settled = std::min<std::ptrdiff_t>(settledFrames_, std::ssize(history));
        const double before = *std::max_element(history.end() - settled, history.end());
        if (displacement > newUserSpike_ * usual && before < newUserSettled_ * usual) {
          state.spikeBase = usual;
          state.spikeFrames = 1;
        }
      }
    } else if (state.spikeFrames > 0) {
      state.spikeFrames = displacement > newUserHold_ * state.spikeBase ? state.spikeFrames + 1 : 0;
    }
    state.displacementHistory.push_back(displacement);
    if (static_cast<int>(state.displacementHistory.size()) > spikeHistory_) state.displacementHistory.pop_front();
    if (state.spikeFrames >= newUserFrames_) {
      state.newUser = true;
      state.spikeFrames = 0;
    }
    return true;
  }

  double lostDisplacement_ = 0.15, lostConfidence_ = 0.5;
  int lostFrames_ = 2;
  double newUserSpike_ = 1.8, newUserSettled_ = 1.3, newUserHold_ = 1.25;
  int settledFrames_ = 3, newUserFrames_ = 4, spikeHistory_ = 60;
  std::int64_t searchInterval_ = 15;
  std::unique_ptr<appearance::FaceAppearanceModel> appearance_;
};
DDE_NODE(TrackCheck, TrackCheckNode);

}  // namespace
}  // namespace dde::tracking
