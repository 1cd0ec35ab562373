// DemAdaptation: the asynchronous DEM adaptation of paper §5.2 (Fig. 2's right half). It owns
// one DemAdapter per user; each representative frame the tracker sends runs one adaptation
// step for its user and the node emits every user's latest calibration, which reaches the
// tracker over a back edge. The focal length is shared by all users of one camera: the first
// frame of all first searches it (paper §5 "Initialization", the fitting module's search),
// each step's result becomes every user's, and a webcam prior (focal_prior, focal_spread;
// DemAdapter's AdapterOptions) keeps it from running off to weak perspective.
//   YAML: - {name: adapt, type: DemAdaptation, async: true}
//         edges: track.KEYFRAMES -> adapt.KEYFRAMES; back: adapt.CALIBRATION -> track.CALIBRATION
#include <map>

#include <spdlog/spdlog.h>

#include "framework/node.h"
#include "nodes/adaptation/dem_adapter.h"
#include "nodes/types/adaptation_packets.h"
#include "nodes/face_model/face_model.h"

namespace dde::adaptation {
namespace {

class DemAdaptationNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("adapts each user's identity and the camera's focal length from representative frames (async)")
        .input<Keyframes>("KEYFRAMES", "representative frames from the tracker")
        .output<Calibrations>("CALIBRATION", "every user's latest calibration (feeds a back edge)")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .param<bool>("search_focal", true, "search the focal length on the first representative frame")
        .param<double>("focal_prior", 0,
                       "centre of the focal-length prior in pixels; 0: the image width (a ~53 degree horizontal "
                       "field of view, a common webcam); negative: no prior")
        .param<double>("focal_spread", 0.3, "the prior's standard deviation of log f (0.3: a factor 1.35)")
        .range(0.001, 10)
        .param<std::int64_t>("max_users", 16, "users remembered at once (the oldest is forgotten)")
        .range(1, 1000)
        .param<double>("landmark_noise", 0.05,
                       "the tracker's landmark noise, as a fraction of the face size (weighs the identity prior; "
                       "measured on the sample clips: at 0.01 the identity runs away and the track is lost, at "
                       "0.03 a wide-open mouth can go to the identity and hold the mouth open for a second, at "
                       "0.05 neither; on the expressive pool 0.03 and 0.1 lose the jaw; docs/expressions.md)")
        .range(0.0001, 1)
        .param<double>("expression_noise", adaptation::AdapterOptions{}.expressionNoiseFraction,
                       "the landmark noise of the representative frames' expression priors, as a fraction of the "
                       "face size: post-processing's, so that their expressions stay theirs (at landmark_noise "
                       "the identity took them; docs/expressions.md, stage 15)")
        .range(0.0001, 1);
  }

  void open(const NodeParams& params) override {
    model_ = face::sharedFaceModel(params.get<std::string>("face_model"));
    searchFocal_ = params.get<bool>("search_focal");
    maxUsers_ = static_cast<std::size_t>(std::max<std::int64_t>(1, params.get<std::int64_t>("max_users")));
    options_.noiseFraction = params.get<double>("landmark_noise");
    options_.expressionNoiseFraction = params.get<double>("expression_noise");
    focalPrior_ = params.get<double>("focal_prior");
    options_.focalSpread = params.get<double>("focal_spread");
  }

  void process(ProcessContext& ctx) override {
    for (KeyframeSample sample : ctx.get<Keyframes>("KEYFRAMES").samples) {
      if (focal_ == 0) initialiseFocal(sample);
      // The sample was tracked under its own focal length: bring it to the current one
      // (same image size, so the face's distance scales with f).
      sample.shape.pose.translation.z() *= focal_ / sample.focal;
      auto found = users_.find(sample.user);
      if (found == users_.end()) {
        if (users_.size() >= maxUsers_) users_.erase(users_.begin());  // the lowest number is the oldest
        found = users_.emplace(sample.user, User{sample.track, std::make_unique<DemAdapter>(
                                                                   *model_, Calibration{{}, focal_, 0}, options_)}).first;
      }
      User& user = found->second;
      user.track = sample.track;
      user.adapter->setFocal(focal_);
      user.adapter->addKeyframe(sample.image, sample.shape);
      focal_ = user.adapter->calibration().focal;
      ++focalSteps_;
    }
    Calibrations out;
    out.focal = focal_;
    out.focalSteps = focalSteps_;
    for (const auto& [number, user] : users_)
      out.users.push_back({user.track, number, user.adapter->calibration(), user.adapter->keyframeVectors()});
    ctx.emit("CALIBRATION", std::move(out));
  }

 private:
  struct User {
    int track = 0;
    std::unique_ptr<DemAdapter> adapter;
  };

  void initialiseFocal(const KeyframeSample& sample) {
    focal_ = sample.focal;
    const double imageWidth = 2 * sample.image.principalPoint.x() + 1;
    options_.focalPrior = focalPrior_ > 0 ? focalPrior_ : focalPrior_ == 0 ? imageWidth : 0;
    if (!searchFocal_) return;
    const fitting::Fitter fitter(*model_);
    const fitting::Fit fit = fitter.fit(sample.image);
    focal_ = fit.focal;
    spdlog::info("adaptation: focal length {:.0f} px from the first representative frame{}", focal_,
                 fit.focalAtBound ? " (at the search bound: the face is too far for perspective to tell)" : "");
  }

  std::shared_ptr<const face::FaceModel> model_;
  bool searchFocal_ = true;
  double focalPrior_ = 0;  // the parameter; options_.focalPrior is set from it on the first frame
  AdapterOptions options_;
  std::size_t maxUsers_ = 16;
  double focal_ = 0;
  int focalSteps_ = 0;
  std::map<std::uint64_t, User> users_;
};
DDE_NODE(DemAdaptation, DemAdaptationNode);

}  // namespace
}  // namespace dde::adaptation
