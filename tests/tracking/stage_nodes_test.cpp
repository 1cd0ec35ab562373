// The tracker's stage nodes one at a time (NodeRunner): TrackStart, DdeRegression,
// PostProcessing, TrackCheck, EyeReading and FrameSelection, on a labelled validation photo
// and on faces made from the face model. They need the committed models and the face model
// that tools/setup.sh builds.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/paths.h"
#include "framework/testing/node_runner.h"
#include "nodes/types/adaptation_packets.h"
#include "nodes/types/video_frame.h"
#include "nodes/dataset/dataset.h"
#include "nodes/eyes/eyelid.h"
#include "nodes/face_model/face_model.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/types/face_detections.h"
#include "nodes/types/track_state.h"

namespace dde::tracking {
namespace {

namespace fs = std::filesystem;
using dde::testing::NodeRunner;

constexpr int kWidth = 400, kHeight = 300;

// The first validation face of the data folder, or null without one.
// The validation split's labelled faces, read once (empty without the data folder).
const std::vector<dataset::LabelledFace>& validationFaces() {
  static const std::vector<dataset::LabelledFace> faces = [] {
    if (!fs::exists(dataDir() / "faces")) return std::vector<dataset::LabelledFace>{};
    return dataset::select(dataset::loadFolder(dataDir() / "faces").faces, dataset::Split::Validation);
  }();
  return faces;
}

const dataset::LabelledFace* photo() { return validationFaces().empty() ? nullptr : &validationFaces().front(); }

capture::VideoFrame faceFrame(const dataset::LabelledFace& face, std::int64_t index) {
  return {cv::imread(face.image.string()), index, 0.04 * index};
}
capture::VideoFrame photoFrame(std::int64_t index) { return faceFrame(*photo(), index); }

double meanError(const Landmarks2d& found, const dataset::Landmarks& truth) {
  return (found - truth).rowwise().norm().mean() / dataset::interOcularDistance(truth);
}

FaceDetections boxes(std::vector<cv::Rect2d> found) { return {true, std::move(found)}; }

const std::shared_ptr<const face::FaceModel>& model() {
  static const auto shipped = face::sharedFaceModel("");
  return shipped;
}

// A face of the face model's mean identity 60 cm in front of a 400 x 300 camera (a plain gray
// frame), with
// expression e and displacements D = dScale x the eye-corner distance on every landmark.
FaceTrack modelFace(int id, std::uint64_t user, const Eigen::VectorXd& e, double dScale = 0, double x = 0) {
  static const auto evaluator = std::make_shared<face::LandmarkEvaluator>(*model());
  auto state = std::make_shared<TrackState>();
  state->gray = cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(110));
  state->model = model();
  state->camera = {400, {0.5 * (kWidth - 1), 0.5 * (kHeight - 1)}};
  state->evaluator = evaluator;
  state->shape.expression = e;
  state->shape.pose.translation = {x, 0, 60};
  const face::Landmarks projected = evaluator->evaluate(e, state->shape.pose, state->camera);
  state->bindings = projected.bindings;
  const double iod = dataset::interOcularDistance(projected.image.transpose());
  state->shape.displacements = Eigen::Matrix2Xd::Constant(2, face::kLandmarkCount, dScale * iod / std::sqrt(2.0));
  state->previous = state->shape;
  FaceTrack face;
  face.id = id;
  face.user = user;
  face.focal = state->camera.focal;
  face.landmarks = (projected.image + state->shape.displacements).transpose();
  face.state = std::move(state);
  return face;
}

FaceTracks tracksOf(std::int64_t frame, std::vector<FaceTrack> faces) { return {frame, 0.04 * frame, std::move(faces)}; }

// TrackCheck's output as TrackStart's PREVIOUS: the faces as they left the frame, the shape
// they were seeded with taken as the frame's final one.
FaceTracks asChecked(FaceTracks tracks) {
  for (FaceTrack& face : tracks.faces) {
    auto state = editState(face);
    state->shape = *state->previous;
    face.state = std::move(state);
  }
  return tracks;
}

// A labelled face started from its landmark box and regressed once (TrackStart, DdeRegression).
FaceTracks regressedFace(const dataset::LabelledFace& face) {
  NodeRunner start("TrackStart");
  start.push("FRAME", faceFrame(face, 0), 0).push("FACES", boxes({regression::boundingBox(face.points)}), 0);
  start.run();
  NodeRunner regress("DdeRegression");
  regress.push("TRACKS", start.values<FaceTracks>("TRACKS").front(), 0);
  regress.run();
  return regress.values<FaceTracks>("TRACKS").front();
}

FaceTracks regressedPhoto() { return regressedFace(*photo()); }

#define REQUIRE_PHOTO() \
  if (!photo()) GTEST_SKIP() << "no labelled faces under " << dataDir()

TEST(TrackStart, StartsATrackFromABoxAndCarriesItIntoTheNextFrame) {
  REQUIRE_PHOTO();
  NodeRunner runner("TrackStart");
  runner.push("FRAME", photoFrame(0), 0).push("FACES", boxes({regression::boundingBox(photo()->points)}), 0);
  runner.run();
  const FaceTracks started = runner.values<FaceTracks>("TRACKS").front();
  ASSERT_EQ(started.faces.size(), 1u);
  const FaceTrack& face = started.faces.front();
  EXPECT_EQ(face.id, 0);
  EXPECT_EQ(face.user, 1u);
  ASSERT_TRUE(face.state && face.state->previous);
  EXPECT_LT(meanError(face.landmarks, photo()->points), 0.15) << "the 2D regressor's start is near the face";

  NodeRunner next("TrackStart");
  next.push("FRAME", photoFrame(0), 0).push("FACES", boxes({regression::boundingBox(photo()->points)}), 0);
  next.push("FRAME", photoFrame(1), 1).push("PREVIOUS", asChecked(started), 1).push("FACES", FaceDetections{}, 1);
  next.run();
  const FaceTracks carried = next.values<FaceTracks>("TRACKS").back();
  ASSERT_EQ(carried.faces.size(), 1u);
  EXPECT_EQ(carried.faces.front().id, 0);
  EXPECT_EQ(carried.faces.front().user, 1u);
  ASSERT_TRUE(carried.faces.front().state->previous && carried.faces.front().state->beforePrevious);
  EXPECT_TRUE(carried.faces.front().state->previous->expression.isApprox(face.state->previous->expression));
}

TEST(TrackStart, ABoxThatOverlapsATrackOnlyPartlyRestartsItForTheSameUser) {
  REQUIRE_PHOTO();
  const cv::Rect2d box = regression::boundingBox(photo()->points);
  const cv::Rect2d shifted(box.x + 0.6 * box.width, box.y, box.width, box.height);  // IoU 0.25
  for (const auto& [second, restarted] : {std::pair{box, false}, std::pair{shifted, true}}) {
    NodeRunner runner("TrackStart");
    runner.push("FRAME", photoFrame(0), 0).push("FACES", boxes({box}), 0);
    runner.run();
    const FaceTracks started = runner.values<FaceTracks>("TRACKS").front();
    NodeRunner next("TrackStart");
    next.push("FRAME", photoFrame(0), 0).push("FACES", boxes({box}), 0);
    next.push("FRAME", photoFrame(1), 1).push("PREVIOUS", asChecked(started), 1).push("FACES", boxes({second}), 1);
    next.run();
    const FaceTracks out = next.values<FaceTracks>("TRACKS").back();
    ASSERT_EQ(out.faces.size(), 1u);
    EXPECT_EQ(out.faces.front().id, restarted ? 1 : 0) << (restarted ? "restarted" : "confirmed");
    EXPECT_EQ(out.faces.front().user, 1u);
  }
}

TEST(TrackStart, ALostTrackLeavesItsUserToTheNextAndANewUserGetsANumber) {
  REQUIRE_PHOTO();
  const cv::Rect2d box = regression::boundingBox(photo()->points);
  NodeRunner runner("TrackStart");
  runner.push("FRAME", photoFrame(0), 0).push("FACES", boxes({box}), 0);
  runner.run();
  FaceTracks started = asChecked(runner.values<FaceTracks>("TRACKS").front());

  // Lost on frame 0 (TrackCheck passed nothing on), a box on frame 1: a new track, same user.
  NodeRunner lost("TrackStart");
  lost.push("FRAME", photoFrame(0), 0).push("FACES", boxes({box}), 0);
  lost.push("FRAME", photoFrame(1), 1).push("PREVIOUS", tracksOf(0, {}), 1).push("FACES", boxes({box}), 1);
  lost.run();
  const FaceTracks again = lost.values<FaceTracks>("TRACKS").back();
  ASSERT_EQ(again.faces.size(), 1u);
  EXPECT_EQ(again.faces.front().id, 1);
  EXPECT_EQ(again.faces.front().user, 1u);

  // Marked as a new user: the same track, a new user number, the mean identity.
  auto state = editState(started.faces.front());
  state->newUser = true;
  started.faces.front().state = state;
  NodeRunner marked("TrackStart");
  marked.push("FRAME", photoFrame(0), 0).push("FACES", boxes({box}), 0);
  marked.push("FRAME", photoFrame(1), 1).push("PREVIOUS", started, 1);
  marked.run();
  const FaceTracks renamed = marked.values<FaceTracks>("TRACKS").back();
  ASSERT_EQ(renamed.faces.size(), 1u);
  EXPECT_EQ(renamed.faces.front().id, 0);
  EXPECT_EQ(renamed.faces.front().user, 2u);
  EXPECT_FALSE(renamed.faces.front().state->newUser);
  EXPECT_EQ(renamed.faces.front().state->calibrationSteps, 0);
}

TEST(DdeRegression, RegressesThePhotosLandmarksFromTheStart) {
  REQUIRE_PHOTO();
  const FaceTracks out = regressedPhoto();
  ASSERT_EQ(out.faces.size(), 1u);
  EXPECT_TRUE(out.faces.front().state->regressedDisplacements);
  // Over the first 10 validation photos (one photo alone swings with the 2D start: 0.09 with
  // the ferns model, 0.13 with the trees, whose other nine are better), the median error:
  // measured 0.075 (ferns) and 0.069 (trees) of the eye distance.
  const auto& validation = validationFaces();
  std::vector<double> errors;
  for (std::size_t i = 0; i < std::min<std::size_t>(10, validation.size()); ++i)
    errors.push_back(meanError(regressedFace(validation[i]).faces.front().landmarks, validation[i].points));
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2, errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.08);
}

TEST(DdeRegression, AFaceWithoutTrackerStateIsAnErrorNamingIt) {
  FaceTrack bare;
  bare.id = 7;
  NodeRunner regress("DdeRegression");
  regress.push("TRACKS", tracksOf(0, {bare}), 0);
  try {
    regress.run();
    FAIL() << "expected an error";
  } catch (const std::exception& error) {
    EXPECT_NE(std::string(error.what()).find("face 7"), std::string::npos) << error.what();
  }
}

TEST(PostProcessing, KeepsTheExpressionInZeroOne) {
  Eigen::VectorXd e = Eigen::VectorXd::Constant(face::kExpressionCount, 0.2);
  e[0] = -0.4, e[1] = 1.6, e[2] = 3.0;
  FaceTrack face = modelFace(0, 1, e);
  NodeRunner post("PostProcessing");
  post.push("TRACKS", tracksOf(0, {face}), 0);
  post.run();
  const FaceTrack out = post.values<FaceTracks>("TRACKS").front().faces.front();
  EXPECT_GE(out.state->shape.expression.minCoeff(), 0.0);
  EXPECT_LE(out.state->shape.expression.maxCoeff(), 1.0);
  for (double weight : out.blendshapes) EXPECT_TRUE(weight >= 0 && weight <= 1) << weight;
  EXPECT_EQ(out.landmarks.topRows(48), face.landmarks.topRows(48)) << "the landmarks but the mouth stay the regressed ones";
}

TEST(PostProcessing, FitsTheMouthReadFromThePixelsOrWithoutAReaderTheRegressedOne) {
  const Eigen::VectorXd e = Eigen::VectorXd::Constant(face::kExpressionCount, 0.1);
  const FaceTrack face = modelFace(0, 1, e);
  for (const bool reader : {true, false}) {
    const std::map<std::string, std::string> params =
        reader ? std::map<std::string, std::string>{} : std::map<std::string, std::string>{{"mouth_shape_model", ""}};
    NodeRunner post("PostProcessing", params);
    post.push("TRACKS", tracksOf(0, {face}), 0);
    post.run();
    const FaceTrack out = post.values<FaceTracks>("TRACKS").front().faces.front();
    const double moved = (out.landmarks.middleRows<20>(48) - face.landmarks.middleRows<20>(48)).cwiseAbs().maxCoeff();
    if (reader) EXPECT_GT(moved, 0.01) << "the mouth is the one read from the frame";
    else EXPECT_EQ(moved, 0.0) << "no reader: the regressed mouth";
    EXPECT_EQ(out.landmarks.topRows(48), face.landmarks.topRows(48));
  }
}

TEST(TrackCheck, PassesOnFacesAndEndsLostOnes) {
  const Eigen::VectorXd e = Eigen::VectorXd::Zero(face::kExpressionCount);
  const FaceTrack good = modelFace(0, 1, e, 0.03);
  const FaceTrack farFromModel = modelFace(1, 2, e, 0.5, -15);  // mean |D| 0.5 x the eye distance
  const FaceTrack outside = modelFace(2, 3, e, 0, 60);          // out of the picture
  const FaceTrack duplicate = modelFace(3, 4, e, 0.03);         // on the first one's face
  NodeRunner check("TrackCheck", {{"appearance_model", ""}});
  check.push("TRACKS", tracksOf(0, {good, farFromModel, outside, duplicate}), 0);
  check.run();
  const FaceTracks out = check.values<FaceTracks>("TRACKS").front();
  ASSERT_EQ(out.faces.size(), 1u);
  EXPECT_EQ(out.faces.front().id, 0);
  // Without the face check: 1 − |D| / (2 · lost_displacement).
  EXPECT_NEAR(out.faces.front().confidence, 1 - 0.03 / 0.3, 0.01);
  EXPECT_TRUE(out.faces.front().state->started);
}

// Runs TrackCheck frame by frame on one face whose mean |D| follows `displacements` (x the
// eye distance), the state carried from frame to frame as TrackStart would; returns the frame
// it marked the face as a new user on, or -1.
int newUserFrame(const std::vector<double>& displacements) {
  const Eigen::VectorXd e = Eigen::VectorXd::Zero(face::kExpressionCount);
  std::shared_ptr<const TrackState> carried;
  for (std::size_t t = 0; t < displacements.size(); ++t) {
    FaceTrack face = modelFace(0, 1, e, displacements[t]);
    if (carried) {
      auto state = editState(face);
      state->started = carried->started;
      state->displacementHistory = carried->displacementHistory;
      state->spikeFrames = carried->spikeFrames;
      state->spikeBase = carried->spikeBase;
      face.state = std::move(state);
    }
    NodeRunner check("TrackCheck", {{"appearance_model", ""}});
    check.push("TRACKS", tracksOf(0, {face}), 0);
    check.run();
    const FaceTracks out = check.values<FaceTracks>("TRACKS").front();
    if (out.faces.empty()) return -2;  // lost
    carried = out.faces.front().state;
    if (carried->newUser) return static_cast<int>(t);
  }
  return -1;
}

TEST(TrackCheck, AJumpInTheDisplacementsIsANewUserAndAGradualRiseIsNot) {
  std::vector<double> jump(40, 0.03);
  jump.insert(jump.end(), 6, 0.08);
  EXPECT_EQ(newUserFrame(jump), 43) << "the fourth frame of the jump (new_user_frames 4)";

  std::vector<double> turn(40, 0.03);
  for (int k = 1; k <= 30; ++k) turn.push_back(0.03 + 0.05 * k / 30);
  EXPECT_EQ(newUserFrame(turn), -1) << "a head turn raises |D| over many frames";

  std::vector<double> blip(40, 0.03);
  blip.insert(blip.end(), {0.08, 0.08, 0.03, 0.03, 0.03});
  EXPECT_EQ(newUserFrame(blip), -1) << "two frames of a spike are no new user";
}

TEST(EyeReading, ReadsTheEyesOfAPhotoAndLeavesThemWithoutAnEyelidModel) {
  REQUIRE_PHOTO();
  const FaceTracks regressed = regressedPhoto();
  for (const bool withModel : {true, false}) {
    NodeRunner eyes("EyeReading", withModel ? std::map<std::string, std::string>{}
                                            : std::map<std::string, std::string>{{"eyelid_model", ""}});
    eyes.push("TRACKS", regressed, 0);
    eyes.run();
    const FaceTrack face = eyes.values<FaceTracks>("TRACKS").front().faces.front();
    EXPECT_EQ(face.leftEye.opening.has_value(), withModel);
    EXPECT_EQ(face.rightEye.opening.has_value(), withModel);
    if (withModel) EXPECT_GT(*face.leftEye.opening, 0.1) << "an open eye (the photo's person looks ahead)";
    for (double weight : face.blendshapes) EXPECT_TRUE(weight >= 0 && weight <= 1) << weight;
  }
}

// The frame with each lower lid and the skin under it moved up by LIFT eye widths (down where
// negative), over the eyeball, fading out over half an eye width below: a lower lid that rises
// as in a squint, the upper lid where it was.
cv::Mat liftedLowerLids(const cv::Mat& gray, const Landmarks2d& landmarks, double lift) {
  cv::Mat mapX(gray.size(), CV_32F), mapY(gray.size(), CV_32F);
  for (int y = 0; y < gray.rows; ++y)
    for (int x = 0; x < gray.cols; ++x) mapX.at<float>(y, x) = static_cast<float>(x), mapY.at<float>(y, x) = static_cast<float>(y);
  for (const int first : {36, 42}) {
    const double width = (landmarks.row(first + 3) - landmarks.row(first)).norm(), shift = lift * width;
    const double centreX = 0.5 * (landmarks(first, 0) + landmarks(first + 3, 0));
    const double lidY = 0.5 * (landmarks(first + 4, 1) + landmarks(first + 5, 1));
    for (int y = static_cast<int>(std::ceil(lidY - std::max(shift, 0.0))); y < gray.rows; ++y)
      for (int x = 0; x < gray.cols; ++x) {
        const double fade = std::clamp(1 - (y - lidY - 0.2 * width) / (0.5 * width), 0.0, 1.0) *
                            std::clamp(2 - 2 * std::abs(x - centreX) / width, 0.0, 1.0);
        if (y >= 0) mapY.at<float>(y, x) += static_cast<float>(shift * fade);
      }
  }
  cv::Mat out;
  cv::remap(gray, out, mapX, mapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return out;
}

TEST(EyeReading, ALowerLidRisingInThePixelsIsASquint) {
  REQUIRE_PHOTO();
  // eyeSquint L + R of a photo's regressed face, its lower lids moved up by LIFT eye widths.
  auto squint = [](const FaceTracks& regressed, double lift) {
    FaceTracks tracks = regressed;
    auto state = editState(tracks.faces.front());
    state->gray = liftedLowerLids(state->gray, tracks.faces.front().landmarks, lift);
    tracks.faces.front().state = std::move(state);
    NodeRunner eyes("EyeReading");
    eyes.push("TRACKS", tracks, 0);
    eyes.run();
    const FaceTrack face = eyes.values<FaceTracks>("TRACKS").front().faces.front();
    return face.blendshapes[face::arkitIndex("eyeSquintLeft")] + face.blendshapes[face::arkitIndex("eyeSquintRight")];
  };
  double lowered = 0, asPhotographed = 0, raised = 0;
  int faces = 0;
  for (const auto& photo : validationFaces()) {  // the first 6 with both eyes open
    const Eigen::Matrix2Xd points = photo.points.transpose();
    if (std::min(eyes::landmarkOpening(points.middleCols<6>(36)), eyes::landmarkOpening(points.middleCols<6>(42))) < 0.25)
      continue;
    const FaceTracks regressed = regressedFace(photo);
    lowered += squint(regressed, -0.05), asPhotographed += squint(regressed, 0), raised += squint(regressed, 0.05);
    if (++faces == 6) break;
  }
  ASSERT_EQ(faces, 6);
  lowered /= 2 * faces, asPhotographed /= 2 * faces, raised /= 2 * faces;
  std::printf("mean eyeSquint over %d open-eyed photos: lower lids 0.05 eye widths lower %.3f, as photographed %.3f, "
              "0.05 higher %.3f\n", faces, lowered, asPhotographed, raised);
  // Measured: 0.158, 0.203, 0.239.
  EXPECT_GT(asPhotographed, lowered + 0.02);
  EXPECT_GT(raised, asPhotographed + 0.02);
}

TEST(FrameSelection, ChoosesANewUsersFirstFramesThenOnlyNewOnes) {
  const Eigen::VectorXd e = Eigen::VectorXd::Constant(face::kExpressionCount, 0.1);
  NodeRunner select("FrameSelection", {{"initial_frames", "3"}});
  for (int t = 0; t < 8; ++t) select.push("TRACKS", tracksOf(t, {modelFace(0, t < 6 ? 1 : 2, e)}), t);
  select.run();
  std::vector<bool> chosen;
  for (const FaceTracks& tracks : select.values<FaceTracks>("TRACKS")) chosen.push_back(tracks.faces.front().keyframe);
  EXPECT_EQ(chosen, (std::vector<bool>{true, true, true, false, false, false, true, true}))
      << "3 frames of user 1, the same face again is nothing new; user 2 starts over";
  const auto keyframes = select.values<adaptation::Keyframes>("KEYFRAMES");
  ASSERT_EQ(keyframes.size(), 5u);
  EXPECT_EQ(keyframes.back().samples.front().user, 2u);
  EXPECT_EQ(keyframes.back().samples.front().frame, 7);
}

}  // namespace
}  // namespace dde::tracking
