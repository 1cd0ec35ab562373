// FrameSelection: the representative frames of paper §5.1. Per track, each frame's
// expression-rotation vector is accepted when the PCA of the frames chosen so far reconstructs
// it badly (nodes/adaptation/keyframe_selector.h); accepted frames go to the asynchronous
// DemAdaptation node, and when adaptation re-fits a user's frames their vectors replace the
// selector's.
//   YAML: - {name: select, type: FrameSelection}
//         edges: eyes.TRACKS -> select.TRACKS; select.KEYFRAMES -> adapt.KEYFRAMES;
//                back: adapt.CALIBRATION -> select.CALIBRATION
#include <map>

#include "framework/node.h"
#include "nodes/types/adaptation_packets.h"
#include "nodes/adaptation/keyframe_selector.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

class FrameSelectionNode : public Node {
 public:
  static void contract(NodeContract& c) {
    const adaptation::KeyframeSelectorOptions defaults;
    c.summary("representative-frame selection (paper 5.1): the frames adaptation learns the user from")
        .input<FaceTracks>("TRACKS", "the tracked faces")
        .optionalInput<adaptation::Calibrations>("CALIBRATION", "the latest adaptation result (a back edge)")
        .output<FaceTracks>("TRACKS", "the faces, each marked when its frame was chosen")
        .output<adaptation::Keyframes>("KEYFRAMES", "the chosen frames, for adaptation")
        .param<std::int64_t>("initial_frames", defaults.initialFrames,
                             "a new user's first frames, all chosen (the paper's L)")
        .range(1, 1000)
        .param<double>("accept_threshold", defaults.acceptThreshold,
                       "a frame is chosen when its PCA reconstruction error exceeds this (the paper's 0.1)")
        .range(0, 100)
        .param<std::int64_t>("max_frames", defaults.maxFrames, "frames kept per user at most")
        .range(1, 10000);
  }

  void open(const NodeParams& params) override {
    options_.initialFrames = static_cast<int>(params.get<std::int64_t>("initial_frames"));
    options_.acceptThreshold = params.get<double>("accept_threshold");
    options_.maxFrames = static_cast<int>(params.get<std::int64_t>("max_frames"));
  }

  void process(ProcessContext& ctx) override {
    FaceTracks out = ctx.get<FaceTracks>("TRACKS");
    selections_ = keptPerUser(selections_, out.faces, [&](std::uint64_t user) {
      return Selection{user, 0, adaptation::KeyframeSelector(options_)};
    });
    if (ctx.has("CALIBRATION"))
      for (const auto& user : ctx.get<adaptation::Calibrations>("CALIBRATION").users)
        for (auto& [id, selection] : selections_)
          if (selection.user == user.user && user.calibration.steps > selection.calibrationSteps) {
            selection.selector.replace(user.keyframeVectors);
            selection.calibrationSteps = user.calibration.steps;
          }

    adaptation::Keyframes keyframes;
    for (FaceTrack& face : out.faces) {
      const TrackState& state = stateOf(face);
      if (state.newUser) continue;  // a face TrackCheck took for a new user is the old user's no more
      face.keyframe = selections_[face.id].selector.consider(
          adaptation::KeyframeSelector::expressionRotationVector(state.shape.pose.rotation, state.shape.expression));
      if (!face.keyframe) continue;
      adaptation::KeyframeSample sample;
      sample.track = face.id;
      sample.user = face.user;
      sample.frame = out.frame;
      sample.focal = state.camera.focal;
      sample.image.points = face.landmarks;
      sample.image.principalPoint = state.camera.principalPoint;
      sample.shape = toShapeFit(state.shape, state.bindings);
      keyframes.samples.push_back(std::move(sample));
    }
    if (!keyframes.samples.empty()) ctx.emit("KEYFRAMES", std::move(keyframes));
    ctx.emit("TRACKS", std::move(out));
  }

 private:
  struct Selection {
    std::uint64_t user = 0;
    int calibrationSteps = 0;  // of the calibration whose frames the selector holds
    adaptation::KeyframeSelector selector;
  };
  adaptation::KeyframeSelectorOptions options_;
  std::map<int, Selection> selections_;  // by track id
};
DDE_NODE(FrameSelection, FrameSelectionNode);

}  // namespace
}  // namespace dde::tracking
