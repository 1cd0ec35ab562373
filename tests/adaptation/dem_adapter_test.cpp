// DEM adaptation on synthetic sequences: landmarks made by the face model from a known
// identity and focal length over a sequence of poses and expressions, with 0.5 px noise;
// "tracking" is a fit of each frame's shape vector under the adapter's current calibration,
// started from the previous frame's, the selector picks the representative frames and each
// one runs an adaptation step.
//
// Measured (2026-12-12, RelWithDebInfo, 2 shared cores; ConvergesOnASyntheticSequence prints
// it): from f = 910 px (30% off, truth 700) and the mean identity (landmark error 0.37 cm),
//   frames        100     200     400
//   f (px)        680.3   680.7   692.1   (1.1% off at 400)
//   identity, cm  0.106   0.080   0.039   (9x smaller)
//   keyframes     8       10      16
// 86 ms per adaptation step (mean; longest 210 ms) on this 10-mode test model
// (dem_adapter_bench: the 75-mode model); the test takes 3.5 s, 40 s under ASan+UBSan at -O2.
// Other seeds of the sequence (makeSequence's): 22, 23, 25, 26 end at f 687, 703, 674, 677
// px and identity errors 0.53 → 0.020, 0.52 → 0.037, 0.46 → 0.097, 0.57 → 0.095 cm (f tends
// to end 2-4% low); 24 does not converge (f 812 px, identity 0.64 → 0.20 cm, 31 keyframes).
// Before the joint solve (u, then f by a 1D search, then a re-fit, once per step) f reached
// only 857 px and the identity error grew to 1.0 cm: u absorbed the focal error.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>
#include <random>

#include "nodes/adaptation/dem_adapter.h"
#include "tests/adaptation/synthetic_sequence.h"
#include "tests/face_model/test_model.h"

namespace dde::adaptation {
namespace {

using face::testing::testModel;
using testing::kLabelNoise;
using testing::makeSequence;
using testing::Sequence;

// The identity's landmark error: RMS over the 68 landmarks of B(u)·0 − B(u_true)·0, the
// neutral faces in model space (centimetres), with the frontal pose's contour vertices.
double identityError(const face::FaceModel& model, const Eigen::VectorXd& estimate, const Eigen::VectorXd& truth) {
  const face::LandmarkEvaluator estimated(model, estimate), real(model, truth);
  const Eigen::VectorXd neutral = Eigen::VectorXd::Zero(face::kExpressionCount);
  const face::LandmarkBindings bindings = real.bindings(neutral, face::RigidPose{}, face::Camera{700, {320, 240}});
  return std::sqrt(
      (estimated.modelPoints(neutral, bindings) - real.modelPoints(neutral, bindings)).colwise().squaredNorm().mean());
}

// Tracking, selection and adaptation as the tracker runs them; `observe` sees the adapter
// after every frame. Returns the seconds each adaptation step took.
template <typename Observe>
std::vector<double> adaptAlong(const Sequence& sequence, DemAdapter& adapter, const fitting::Fitter& tracker,
                               Observe observe) {
  KeyframeSelector selector;
  std::vector<double> stepSeconds;
  std::optional<fitting::ShapeFit> previous;  // the tracker starts from the last frame's shape
  double previousFocal = 0;
  for (int t = 0; t < static_cast<int>(sequence.frames.size()); ++t) {
    const fitting::Observation& frame = sequence.frames[t];
    if (previous) previous->pose.translation.z() *= adapter.calibration().focal / previousFocal;  // same image size
    const fitting::ShapeFit shape = tracker.fitShape(frame, adapter.calibration().identity, adapter.calibration().focal,
                                                     previous ? &*previous : nullptr);
    previous = shape;
    previousFocal = adapter.calibration().focal;
    if (selector.consider(KeyframeSelector::expressionRotationVector(shape.pose.rotation, shape.expression))) {
      const auto begin = std::chrono::steady_clock::now();
      adapter.addKeyframe(frame, shape);
      stepSeconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count());
      selector.replace(adapter.keyframeVectors());
      EXPECT_EQ(selector.size(), adapter.keyframeCount());
    }
    observe(t + 1);
  }
  return stepSeconds;
}

// Tracking, selection and adaptation along the 400-frame sequence from f = 910 px and the
// mean identity, with AdapterOptions::focalPrior = `focalPrior` (0: none), as Fig. 7.
void expectConvergence(double focalPrior) {
  const face::FaceModel& model = testModel();
  const Sequence sequence = makeSequence(testModel(), 400);
  // Tracker and adapter both assume the sequence's label noise.
  fitting::FitOptions tracking;
  tracking.noisePixels = kLabelNoise;
  const fitting::Fitter tracker(model, tracking);
  DemAdapter adapter(model, {Eigen::VectorXd::Zero(model.identityCount()), 910},
                     {.noisePixels = kLabelNoise, .focalPrior = focalPrior});
  const double startError = identityError(model, adapter.calibration().identity, sequence.identity);
  std::cout << "focal prior " << focalPrior << " px; start: f " << adapter.calibration().focal << " px, identity error "
            << startError << " cm\n";
  std::map<int, double> errorAt;
  std::vector<double> stepSeconds = adaptAlong(sequence, adapter, tracker, [&](int frames) {
    if (frames % 100 == 0) {
      errorAt[frames] = identityError(model, adapter.calibration().identity, sequence.identity);
      std::cout << frames << " frames: f " << adapter.calibration().focal << " px, identity error " << errorAt[frames]
                << " cm, " << adapter.keyframeCount() << " keyframes\n";
    }
  });
  std::sort(stepSeconds.begin(), stepSeconds.end());
  double total = 0;
  for (double seconds : stepSeconds) total += seconds;
  std::cout << "adaptation step: mean " << 1000 * total / stepSeconds.size() << " ms, median "
            << 1000 * stepSeconds[stepSeconds.size() / 2] << " ms, longest " << 1000 * stepSeconds.back() << " ms\n";
  EXPECT_LT(std::abs(adapter.calibration().focal - sequence.focal) / sequence.focal, 0.05);
  EXPECT_LE(errorAt[400], 0.5 * startError);
  EXPECT_LT(errorAt[400], errorAt[100]) << "more representative frames, a better identity";
  EXPECT_EQ(adapter.calibration().steps, adapter.keyframeCount()) << "one step per representative frame";
  // The selection settles by itself, below its cap of 60 (the paper: fewer than 50).
  EXPECT_LE(adapter.keyframeCount(), 50);
}

TEST(DemAdapter, ConvergesOnASyntheticSequence) { expectConvergence(0); }

// The webcam prior on f (the DemAdaptation node centres it on the image width): adaptation
// still finds the truth (700 px) with the prior 9% low (this image's width, 640 px) or 43%
// high. Measured: f 677 / 694 px, identity error 0.37 → 0.049 / 0.046 cm. (With 3 px noise:
// 600 / 723 px; on the sample clips the prior is what keeps f at 380-575 px instead of
// 1,000-36,000.)
TEST(DemAdapter, ConvergesWithTheFocalPrior) {
  for (double prior : {640.0, 1000.0}) {
    SCOPED_TRACE(prior);
    expectConvergence(prior);
  }
  EXPECT_THROW(DemAdapter(testModel(), {Eigen::VectorXd::Zero(testModel().identityCount()), 800}, {.focalSpread = 0}),
               std::invalid_argument);
}

// The real tracker's setting: the adapter assumes landmarks 5% of the face size off (the
// DemAdaptation node's landmark_noise; ~10 px here, against the sequence's 0.5 px), tracking
// fits e with fitting's and post-processing's 1%. With the keyframes' expression priors at 5%
// too, their smiles and open jaws are pulled down and the identity, shared by all of them,
// takes what e gives up. Measured over 50 frames: the identity error goes from 0.37 cm to
// 0.47 cm (worse than the mean face) with the priors at 5%, to 0.12 cm at 1%.
TEST(DemAdapter, TheIdentityDoesNotTakeTheExpressions) {
  const face::FaceModel& model = testModel();
  const Sequence sequence = makeSequence(testModel(), 50);
  const fitting::Fitter tracker(model);  // fitting's (and post-processing's) σ: 1% of the face size
  auto identityErrorWith = [&](double expressionNoise) {
    DemAdapter adapter(model, {Eigen::VectorXd::Zero(model.identityCount()), sequence.focal},
                       {.noiseFraction = 0.05, .expressionNoiseFraction = expressionNoise});
    adaptAlong(sequence, adapter, tracker, [](int) {});
    return identityError(model, adapter.calibration().identity, sequence.identity);
  };
  const double start = identityError(model, Eigen::VectorXd::Zero(model.identityCount()), sequence.identity);
  const double held = identityErrorWith(0.05), free = identityErrorWith(0.01);
  std::cout << "identity error from " << start << " cm: " << held << " cm with the expression priors at 5%, " << free
            << " cm at 1%\n";
  EXPECT_LT(free, 0.5 * start) << "the identity adapts";
  EXPECT_LT(free, 0.5 * held) << "and does not take the expressions";
}

TEST(DemAdapter, ResetForgetsTheUserButKeepsTheCamera) {
  const face::FaceModel& model = testModel();
  const Sequence sequence = makeSequence(testModel(), 30);
  const fitting::Fitter tracker(model);
  DemAdapter adapter(model, {Eigen::VectorXd::Zero(model.identityCount()), 800});
  adaptAlong(sequence, adapter, tracker, [](int) {});
  ASSERT_GT(adapter.keyframeCount(), 0);
  const double focal = adapter.calibration().focal;
  adapter.reset();
  EXPECT_EQ(adapter.keyframeCount(), 0);
  EXPECT_EQ(adapter.calibration().identity.norm(), 0);
  EXPECT_EQ(adapter.calibration().focal, focal);
  EXPECT_THROW(DemAdapter(model, {Eigen::VectorXd::Zero(3), 800}), std::invalid_argument);
  EXPECT_THROW(adapter.setFocal(0), std::invalid_argument);
}

}  // namespace
}  // namespace dde::adaptation
