// OneEuroFilter: smooths the tracked faces (landmarks, head pose, blendshapes, gaze) with the
// One Euro filter of face_smoother.h, between the tracker and whatever reads its faces.
//   YAML: - {name: smooth, type: OneEuroFilter, params: {min_cutoff: 1.0, beta: 0.5}}
//         edges: track.TRACKS -> smooth.TRACKS; smooth.TRACKS -> record.TRACKS
#include "framework/node.h"
#include "nodes/smoothing/face_smoother.h"

namespace dde::smoothing {
namespace {

class OneEuroFilterNode : public Node {
 public:
  static void contract(NodeContract& c) {
    const FaceSmoothingOptions defaults;
    c.summary("smooths the tracked faces with the One Euro filter: steady when still, no lag in motion")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces of each frame")
        .output<tracking::FaceTracks>("TRACKS", "the same faces, smoothed")
        .param<double>("min_cutoff", defaults.landmarks.minCutoff,
                       "landmarks and head pose: the cutoff (Hz) of a still face; lower is steadier and lags more")
        .range(0.001, 1000)
        .param<double>("beta", defaults.landmarks.beta,
                       "landmarks and head pose: cutoff added per eye-corner distance a second of motion; higher "
                       "follows motion sooner")
        .range(0, 1000)
        .param<double>("derivative_cutoff", defaults.landmarks.derivativeCutoff,
                       "the cutoff (Hz) of the speed that sets the cutoff")
        .range(0.001, 1000)
        .param<double>("expression_min_cutoff", defaults.expression.minCutoff,
                       "blendshapes and eye angles: the cutoff (Hz) of a still value (each its own)")
        .range(0.001, 1000)
        .param<double>("expression_beta", defaults.expression.beta,
                       "blendshapes and eye angles: cutoff added per unit (weight, radian) a second of change")
        .range(0, 1000);
  }

  void open(const NodeParams& params) override {
    FaceSmoothingOptions options;
    options.landmarks = {params.get<double>("min_cutoff"), params.get<double>("beta"),
                         params.get<double>("derivative_cutoff")};
    options.expression = {params.get<double>("expression_min_cutoff"), params.get<double>("expression_beta"),
                          params.get<double>("derivative_cutoff")};
    smoother_ = FaceSmoother(options);
  }

  void process(ProcessContext& ctx) override { ctx.emit("TRACKS", smoother_.smooth(ctx.get<tracking::FaceTracks>("TRACKS"))); }

 private:
  FaceSmoother smoother_;
};
DDE_NODE(OneEuroFilter, OneEuroFilterNode);

}  // namespace
}  // namespace dde::smoothing
