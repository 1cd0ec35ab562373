// The face tracker of paper Fig. 2 for up to N faces of one camera: per track, the frame's
// landmarks and shape vector under the track's latest calibration (u, f), representative-
// frame selection (§5.1); the adaptation itself (§5.2) runs elsewhere (the asynchronous
// DemAdaptation node) and its results come back through setCalibrations().
//
// Where the landmarks come from (LandmarkSource):
// - Dde: the paper. DDE regression from the previous frame's shape vector (§4.2), then
//   post-processing (§4.3).
// - Cpr2d: the 2D landmark regressor from the previous frame's landmark box, then a fit of
//   (e, R, t) to its landmarks under (u, f) (fitting::Fitter::fitShape, warm-started).
// Either way each eye's gaze comes from its pupil (nodes/eyes/gaze.h), and with it the ARKit
// eyeLook* weights, which landmark fits hold at 0; with an eyelid model each eye's opening is
// read from its pixels (nodes/eyes/eyelid.h) and sets eyeBlink. The shipped graphs use Dde,
// the closer and steadier of the two (docs/tuning.md).
//
// Track management:
// - A track starts from a face box (the FaceDetection node's, in the 2D regressor's
//   landmark-box convention) that no track covers: 2D CPR landmarks → a shape vector fitted
//   to them under the mean identity and the camera's focal length (§4.2 first frame), then
//   regressed on the same frame.
// - A track is lost when its landmarks leave the image or collapse, when the regressed
//   landmarks are far from the face model's reach (mean |D| above lost_displacement × the
//   inter-ocular distance), or when the face check (nodes/appearance/face_appearance.h) doubts
//   the crop they place: confidence below lostConfidence on lostFrames frames in a row (the face
//   left, was cut away from or covered), or on a track's first frame (a detection that is no
//   face is never reported); two tracks on one face keep the older. A detection (FaceDetection
//   searches every 15 frames while faces are tracked) that overlaps a track's landmark box
//   by less than confirmOverlap (IoU) restarts that track from the detection: it slid off.
// - A new user on a track (someone else sat down while tracking continued, Fig. 8) shows as a
//   spike in the displacements: the identity of the previous user no longer fits, so the mean
//   |D| jumps in one frame from its recent median to far above it and stays above it while
//   the regression takes the new face in. The track then gets a new user number and the mean
//   identity; adaptation starts over for it. A head turn raises |D| as far, but over many
//   frames, so the frames before the jump are already above the median: the "settled" test
//   tells the two apart (the thresholds' measurements: docs/tuning.md). Only with the DDE
//   source: the 2D source's |D| is a fit residual that grows with the pose. A track that starts after one was lost takes over the lost
//   track's user, identity and |D| history (most often the same person turned away a moment).
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/adaptation/adaptation_packets.h"
#include "nodes/adaptation/keyframe_selector.h"
#include "nodes/appearance/face_appearance.h"
#include "nodes/eyes/eyelid.h"
#include "nodes/face_model/arkit.h"
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fitting.h"
#include "nodes/postprocess/postprocessor.h"
#include "nodes/regression/dde_regressor.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/tracking/face_track.h"
#include "nodes/tracking/shape_vector.h"

namespace dde::tracking {

enum class LandmarkSource { Dde, Cpr2d };

struct FaceTrackerOptions {
  LandmarkSource source = LandmarkSource::Dde;
  int maxFaces = 1;
  int guesses = -1;                  // K of §4.2; −1: the model's
  int landmarkGuesses = 5;           // 2D regressor guesses (start of a track, and Cpr2d)
  double initialFocal = 0;           // pixels until adaptation estimates f; 0: the image width
                                     // (a ~53° horizontal field of view, a common webcam)
  double lostDisplacement = 0.15;    // × inter-ocular distance (good tracks: 0.02-0.08, docs/tuning.md)
  double lostConfidence = 0.5;       // a track whose confidence is below this ...
  int lostFrames = 2;                // ... for this many frames in a row ends (a new one at once)
  double confirmOverlap = 0.5;       // IoU of landmark and detection box that confirms a track
  double newUserSpike = 1.8;         // a new user: mean |D| above this × its recent median
  double newUserSettled = 1.3;       // ... right after settledFrames frames below this × it
  int settledFrames = 3;             //     (a jump, not a turn),
  double newUserHold = 1.25;         // ... then above this × that median
  int newUserFrames = 4;             // ... for this many frames in all
  int spikeHistory = 60;             // frames of |D| history the median is taken over
  int openingHistory = 1800;         // frames of measured / model lid opening that balance the eyes
  bool parallelGuesses = false;      // regress the K guesses in parallel (pays when cores are idle)
  postprocess::PostProcessOptions postprocess;
  adaptation::KeyframeSelectorOptions selection;
};

class FaceTracker {
 public:
  // The models must outlive the tracker.
  // `regressor` may be null with LandmarkSource::Cpr2d; without `eyelids` eyeBlink is e's;
  // without `appearance` the confidence is 1 − mean |D| / (2 · lostDisplacement), clamped.
  FaceTracker(const face::FaceModel& model, const regression::DdeModel* regressor,
             const regression::LandmarkModel2d& landmarks, FaceTrackerOptions options = {},
             const eyes::EyelidModel* eyelids = nullptr, const appearance::FaceAppearanceModel* appearance = nullptr);

  struct Result {
    FaceTracks tracks;
    adaptation::Keyframes keyframes;  // frames the selector accepted this frame
  };
  // One frame (CV_8UC1). `faceBoxes`: detections this frame (may be empty: no search ran).
  Result track(const cv::Mat& gray, std::int64_t frame, double seconds, const std::vector<cv::Rect2d>& faceBoxes);

  // The latest calibrations from adaptation (identities per user, the shared focal length).
  void setCalibrations(const adaptation::Calibrations& calibrations);

  double focal() const { return focal_; }
  int trackCount() const { return static_cast<int>(tracks_.size()); }

 private:
  struct Track {
    int id = 0;
    std::uint64_t user = 0;
    int calibrationSteps = 0;
    std::shared_ptr<const face::LandmarkEvaluator> evaluator;  // B(u) of the current identity
    std::optional<ShapeVector> previous, beforePrevious;      // post-processed, for E_tm
    std::optional<fitting::ShapeFit> previousFit;              // Cpr2d: the warm start
    Eigen::Matrix2Xd landmarks;                                // S of the last frame
    adaptation::KeyframeSelector selector;
    std::deque<double> displacementHistory;                    // mean |D| / IOD per frame
    std::array<std::deque<double>, 2> openingRatios;          // measured / model lid opening, left/right eye
    bool started = false;                                      // past its first frame
    int doubtfulFrames = 0;                                    // frames in a row below lostConfidence
    int spikeFrames = 0;                                       // frames of a |D| spike so far
    double spikeBase = 0;                                      // the median |D| before it
    bool lost = false;
  };
  struct Step {
    FaceTrack face;
    std::optional<adaptation::KeyframeSample> keyframe;
  };

  std::optional<Track> startTrack(const cv::Mat& gray, const cv::Rect2d& box);
  Step step(Track& track, const cv::Mat& gray, std::int64_t frame);
  // This frame's landmarks S (2 × 68), shape vector and vertex choice, by the options' source.
  void regressDde(Track& track, const cv::Mat& gray, Eigen::Matrix2Xd& points, ShapeVector& shape,
                  face::LandmarkBindings& bindings) const;
  void regressCpr2d(Track& track, const cv::Mat& gray, Eigen::Matrix2Xd& points, ShapeVector& shape,
                    face::LandmarkBindings& bindings) const;
  void newUser(Track& track);
  // A lost or restarted track's user, identity and |D| history, for the next track to start.
  void rememberLostUser(Track& track);
  face::Camera camera() const { return {focal_, principalPoint_}; }

  const face::FaceModel& model_;
  const regression::DdeModel* regressor_;
  const regression::LandmarkModel2d& landmarks_;
  const eyes::EyelidModel* eyelids_;
  const appearance::FaceAppearanceModel* appearance_;
  int blinkLeft_ = 0, blinkRight_ = 0;            // eyeBlink_L/R in e
  int arkitBlinkLeft_ = 0, arkitBlinkRight_ = 0;  // eyeBlinkLeft/Right in the ARKit weights
  FaceTrackerOptions options_;
  fitting::Fitter fitter_;
  face::ArkitMapping arkit_;
  std::shared_ptr<const face::LandmarkEvaluator> meanIdentity_;
  std::vector<Track> tracks_;
  struct LostUser {
    std::uint64_t user;
    int calibrationSteps;
    std::shared_ptr<const face::LandmarkEvaluator> evaluator;
    std::deque<double> displacementHistory;  // so the spike test still knows the old user
  };
  std::vector<LostUser> lostUsers_;  // most recent last
  int nextTrackId_ = 0;
  std::uint64_t nextUser_ = 1;
  double focal_ = 0;
  int focalSteps_ = 0;
  Eigen::Vector2d principalPoint_ = Eigen::Vector2d::Zero();
  cv::Size imageSize_;
};

}  // namespace dde::tracking
