// Visualisation: the rasteriser's depth test, avatar renders that follow pose and expression,
// the overlay drawn where the face is, and the Overlay node's MP4 file.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <set>

#include "framework/testing/node_runner.h"
#include "nodes/types/video_frame.h"
#include "nodes/visualization/avatar_renderer.h"
#include "nodes/visualization/overlay_drawer.h"
#include "tests/visualization/synthetic_track.h"

namespace dde::visualization {
namespace {

using testing::kHeight;
using testing::kWidth;
using testing::syntheticTrack;
namespace fs = std::filesystem;

const cv::Vec3b kBackground{10, 20, 30};

int differentPixels(const cv::Mat& a, const cv::Mat& b, cv::Rect region = {}) {
  if (region.empty()) region = cv::Rect(0, 0, a.cols, a.rows);
  cv::Mat diff;
  cv::absdiff(a(region), b(region), diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(diff > 0);
}

int pixelsUnlike(const cv::Mat& image, const cv::Vec3b& colour) {
  return differentPixels(image, cv::Mat(image.size(), CV_8UC3, cv::Scalar(colour[0], colour[1], colour[2])));
}

int distinctColours(const cv::Mat& image) {
  std::set<int> colours;
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      colours.insert(p[0] << 16 | p[1] << 8 | p[2]);
    }
  return static_cast<int>(colours.size());
}

cv::Mat renderAvatar(const AvatarRenderer& renderer, const tracking::FaceTrack& track, Rasterizer& rasterizer) {
  renderer.render(&track, rasterizer, kBackground);
  return rasterizer.image().clone();
}

// ---- Rasteriser ----

TEST(Rasterizer, NearerTriangleWinsWhateverTheDrawingOrder) {
  // Two overlapping triangles facing the camera, at Z = 10 and Z = 20 cm.
  Eigen::Matrix3Xf points(3, 6);
  points << -5, 5, 0, -5, 5, 0,  //
      -5, -5, 5, -5, -5, 5,      //
      10, 10, 10, 20, 20, 20;
  points.topRows(2).rightCols(3) *= 4;  // the far one covers more than the near one
  const Eigen::Matrix3Xf normals = Eigen::Vector3f(0, 0, -1).replicate(1, 6);
  Eigen::Matrix3Xi nearFirst(3, 2), farFirst(3, 2);
  nearFirst << 0, 3, 1, 4, 2, 5;
  farFirst << 3, 0, 4, 1, 5, 2;
  face::Camera camera;
  camera.focal = 100;
  camera.principalPoint = {50, 50};
  Material nearMaterial, farMaterial;
  nearMaterial.color = {0, 0, 255};  // red
  farMaterial.color = {255, 0, 0};   // blue
  for (const auto& triangles : {nearFirst, farFirst}) {
    Rasterizer rasterizer({101, 101});
    rasterizer.clear(kBackground);
    for (int t = 0; t < 2; ++t)
      rasterizer.draw(points, normals, triangles.col(t), camera, triangles(0, t) == 0 ? nearMaterial : farMaterial);
    EXPECT_NEAR(rasterizer.depthAt(50, 50), 10.0f, 1e-3f);
    const cv::Vec3b centre = rasterizer.image().at<cv::Vec3b>(50, 50);
    EXPECT_EQ(centre[0], 0);  // the near (red) triangle
    EXPECT_GT(centre[2], 100);
    // Outside the near triangle, inside the far one: the far one's depth.
    EXPECT_NEAR(rasterizer.depthAt(30, 80), 20.0f, 1e-3f);
    EXPECT_GT(rasterizer.image().at<cv::Vec3b>(80, 30)[0], 100);  // blue
  }
}

TEST(Rasterizer, EmptyPixelsKeepTheBackgroundAndInfiniteDepth) {
  Rasterizer rasterizer({32, 24});
  rasterizer.clear(kBackground);
  EXPECT_EQ(pixelsUnlike(rasterizer.image(), kBackground), 0);
  EXPECT_TRUE(std::isinf(rasterizer.depthAt(3, 4)));
}

// ---- Avatar ----

TEST(Avatar, FrontalRenderIsAShadedFaceOfTheRequestedSize) {
  const AvatarRenderer renderer(face::testing::testModel());
  Rasterizer rasterizer({kWidth, kHeight});
  const cv::Mat image = renderAvatar(renderer, syntheticTrack(0.0), rasterizer);
  ASSERT_EQ(image.size(), cv::Size(kWidth, kHeight));
  const int covered = pixelsUnlike(image, kBackground);
  EXPECT_GT(covered, kWidth * kHeight / 8) << "the face should fill a good part of the frame";
  EXPECT_LT(covered, kWidth * kHeight * 3 / 4);
  EXPECT_GT(distinctColours(image), 100) << "lighting should shade the surface";
  // Centred: the image centre is on the face.
  EXPECT_LT(rasterizer.depthAt(kWidth / 2, kHeight / 2), 1000.0f);
}

TEST(Avatar, NoTrackGivesThePlainBackground) {
  const AvatarRenderer renderer(face::testing::testModel());
  Rasterizer rasterizer({kWidth, kHeight});
  renderer.render(nullptr, rasterizer, kBackground);
  EXPECT_EQ(pixelsUnlike(rasterizer.image(), kBackground), 0);
}

TEST(Avatar, MouthOpensWhenJawOpenRises) {
  const face::FaceModel& model = face::testing::testModel();
  const AvatarRenderer renderer(model);
  const auto closed = syntheticTrack(0.0), open = syntheticTrack(0.0, {{"jawOpen", 1.0}});
  const auto lowerLip = model.landmarkVertices()[57], upperLip = model.landmarkVertices()[51];
  const auto closedView = renderer.view(closed, {kWidth, kHeight}), openView = renderer.view(open, {kWidth, kHeight});
  const auto imageY = [&](const AvatarRenderer::View& view, int vertex) {
    return view.camera.focal * view.points(1, vertex) / view.points(2, vertex) + view.camera.principalPoint.y();
  };
  const double drop = imageY(openView, lowerLip) - imageY(closedView, lowerLip);
  EXPECT_GT(drop, 15.0) << "the lower lip should move down by many pixels";
  EXPECT_LT(std::abs(imageY(openView, upperLip) - imageY(closedView, upperLip)), 0.5 * drop);

  Rasterizer rasterizer({kWidth, kHeight});
  const cv::Mat closedImage = renderAvatar(renderer, closed, rasterizer);
  const cv::Mat openImage = renderAvatar(renderer, open, rasterizer);
  // The mouth region (around the lip landmarks of the open mouth) changes a lot...
  std::vector<cv::Point> mouth;
  for (int k = 48; k < 68; ++k) {
    const auto v = model.landmarkVertices()[k];
    mouth.emplace_back(static_cast<int>(openView.camera.focal * openView.points(0, v) / openView.points(2, v) +
                                        openView.camera.principalPoint.x()),
                       static_cast<int>(imageY(openView, v)));
  }
  const cv::Rect mouthBox = cv::boundingRect(mouth);
  EXPECT_GT(differentPixels(closedImage, openImage, mouthBox), mouthBox.area() / 4);
  // ...while the forehead (the top tenth of the frame, above the face's middle) hardly does.
  const cv::Rect forehead(kWidth / 2 - 40, kHeight / 2 - 150, 80, 40);
  EXPECT_LT(differentPixels(closedImage, openImage, forehead), forehead.area() / 10);
}

TEST(Avatar, HeadTurnedNinetyDegreesShowsItsNearSide) {
  const face::FaceModel& model = face::testing::testModel();
  const AvatarRenderer renderer(model);
  const auto track = syntheticTrack(M_PI / 2);
  Rasterizer rasterizer({kWidth, kHeight});
  renderAvatar(renderer, track, rasterizer);
  const auto view = renderer.view(track, {kWidth, kHeight});
  const auto pixel = [&](Eigen::Index v) {
    return cv::Point(static_cast<int>(std::lround(view.camera.focal * view.points(0, v) / view.points(2, v) +
                                                  view.camera.principalPoint.x())),
                     static_cast<int>(std::lround(view.camera.focal * view.points(1, v) / view.points(2, v) +
                                                  view.camera.principalPoint.y())));
  };
  Eigen::Index nearest, farthest;
  view.points.row(2).minCoeff(&nearest);
  view.points.row(2).maxCoeff(&farthest);
  // The nearest vertex is what the image shows at its pixel...
  const cv::Point nearPixel = pixel(nearest);
  EXPECT_NEAR(rasterizer.depthAt(nearPixel.x, nearPixel.y), view.points(2, nearest), 0.5);
  // ...and the far side is hidden behind the near side: the surface seen at the farthest
  // vertex's pixel is much closer than that vertex.
  const cv::Point farPixel = pixel(farthest);
  EXPECT_LT(rasterizer.depthAt(farPixel.x, farPixel.y), view.points(2, farthest) - 3.0);
  EXPECT_GT(pixelsUnlike(rasterizer.image(), kBackground), kWidth * kHeight / 20);
}

// Centroid (pixels) of the dark pixels on the avatar (grey < 40: the pupils and iris rims; the
// lit skin and the sclera are brighter; the background is left out by the depth buffer) and
// their count, for the image just rendered, in its columns [x0, x1).
std::pair<cv::Point2d, int> darkCentroid(const Rasterizer& rasterizer, int x0 = 0, int x1 = kWidth) {
  const cv::Mat& image = rasterizer.image();
  cv::Point2d sum(0, 0);
  int count = 0;
  for (int y = 0; y < image.rows; ++y)
    for (int x = x0; x < x1; ++x) {
      const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
      if (std::isfinite(rasterizer.depthAt(x, y)) && 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2] < 40)
        sum += cv::Point2d(x, y), ++count;
    }
  return {count ? sum / count : sum, count};
}

// The dark centroid of each eye: the image's left half (the subject's right eye) and right half.
std::array<std::pair<cv::Point2d, int>, 2> eyeCentroids(const AvatarRenderer& renderer, const tracking::FaceTrack& track) {
  Rasterizer rasterizer({kWidth, kHeight});
  renderer.render(&track, rasterizer, kBackground);
  return {darkCentroid(rasterizer, 0, kWidth / 2), darkCentroid(rasterizer, kWidth / 2, kWidth)};
}

tracking::FaceTrack lookingAt(double yaw, double pitch) {
  tracking::FaceTrack track = syntheticTrack(0.0);
  track.leftEye = {true, {0, 0}, yaw, pitch};
  track.rightEye = {true, {0, 0}, yaw, pitch};
  return track;
}

TEST(Avatar, HasEyeballsWithDarkPupilsInItsEyeOpenings) {
  const face::FaceModel& model = face::testing::testModel();
  const AvatarRenderer renderer(model);
  Rasterizer rasterizer({kWidth, kHeight});
  const auto track = syntheticTrack(0.0);
  const cv::Mat image = renderAvatar(renderer, track, rasterizer);
  const auto view = renderer.view(track, {kWidth, kHeight});
  for (int side = 0; side < 2; ++side) {
    // The pupil's pixel (the cornea's apex) shows the eyeball, in front of the face behind it.
    const face::Eyeball& eye = model.eyeball(static_cast<face::EyeSide>(side));
    Eigen::Index apex;
    const Eigen::VectorXf along = (eye.vertices.colwise() - eye.centre).transpose() * eye.forward;
    along.maxCoeff(&apex);
    const Eigen::Vector3f p = view.eyes[side].col(apex);
    const int x = static_cast<int>(std::lround(view.camera.focal * p.x() / p.z() + view.camera.principalPoint.x()));
    const int y = static_cast<int>(std::lround(view.camera.focal * p.y() / p.z() + view.camera.principalPoint.y()));
    EXPECT_NEAR(rasterizer.depthAt(x, y), p.z(), 0.05) << "side " << side;
    const cv::Vec3b pupil = image.at<cv::Vec3b>(y, x);
    EXPECT_LT(pupil[0] + pupil[1] + pupil[2], 3 * 40) << "side " << side;
    // Left of the image is the subject's right eye (side 1): the camera sees the face.
    EXPECT_EQ(x > kWidth / 2, side == 0);
  }
  const auto [centroid, dark] = darkCentroid(rasterizer);  // of the whole image
  EXPECT_GT(dark, 50) << "both pupils should show";
  EXPECT_NEAR(centroid.x, kWidth / 2.0, 10) << "as much of one as of the other";
}

TEST(Avatar, EyesTurnWithTheGaze) {
  const AvatarRenderer renderer(face::testing::testModel());
  Rasterizer rasterizer({kWidth, kHeight});
  const auto straight = eyeCentroids(renderer, lookingAt(0, 0));
  const auto toLeft = eyeCentroids(renderer, lookingAt(0.3, 0)), toRight = eyeCentroids(renderer, lookingAt(-0.3, 0));
  // Up and down less far: looking up 0.3 rad hides most of the pupil under the upper lid.
  const auto up = eyeCentroids(renderer, lookingAt(0, 0.2)), down = eyeCentroids(renderer, lookingAt(0, -0.2));
  for (int eye = 0; eye < 2; ++eye) {
    SCOPED_TRACE(eye == 0 ? "the subject's right eye (image left)" : "the subject's left eye (image right)");
    for (const auto& centroids : {straight, toLeft, toRight, up, down}) ASSERT_GT(centroids[eye].second, 10);
    const cv::Point2d centre = straight[eye].first;
    // The subject's left is the image's right (the avatar faces the viewer, not mirrored). An
    // eyeball of radius r turned by 0.3 rad moves its pupil by about r·sin 0.3 ≈ 0.45 cm.
    EXPECT_GT(toLeft[eye].first.x - centre.x, 4.0);
    EXPECT_LT(toRight[eye].first.x - centre.x, -4.0);
    EXPECT_LT(std::abs(toLeft[eye].first.y - centre.y), 3.0);
    EXPECT_LT(up[eye].first.y - centre.y, -2.0);  // up is towards the image's top
    EXPECT_GT(down[eye].first.y - centre.y, 2.0);
    EXPECT_LT(std::abs(down[eye].first.x - centre.x), 3.0);
  }
  // An eye whose pupil was not found looks straight ahead whatever its angles say.
  auto unfound = lookingAt(0.3, 0.3);
  unfound.leftEye.found = unfound.rightEye.found = false;
  const cv::Mat a = renderAvatar(renderer, unfound, rasterizer);
  const cv::Mat b = renderAvatar(renderer, lookingAt(0, 0), rasterizer);
  EXPECT_EQ(differentPixels(a, b, cv::Rect(0, 0, kWidth, kHeight)), 0);
}

// ---- Overlay ----

TEST(Overlay, LandmarksMeshAndChartAreDrawnWhereTheyBelong) {
  const OverlayDrawer drawer(face::testing::testModel());
  const cv::Mat blank(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat image = blank.clone();
  tracking::FaceTracks tracks{4, 0.16, {syntheticTrack(0.2, {{"jawOpen", 0.6}, {"eyeBlinkLeft", 0.3}})}};
  drawer.draw(image, tracks, 29.5);
  // The panel is beside the frame: the frame is the canvas's left part.
  ASSERT_EQ(image.size(), drawer.canvasSize(blank.size()));
  ASSERT_GT(image.cols, blank.cols);
  const cv::Mat strip = image(cv::Rect(kWidth, 0, image.cols - kWidth, kHeight)).clone();
  image = image(cv::Rect(0, 0, kWidth, kHeight)).clone();
  int green = 0;
  for (int k = 0; k < tracking::kLandmarkCount; ++k) {
    const cv::Vec3b p = image.at<cv::Vec3b>(static_cast<int>(std::lround(tracks.faces[0].landmarks(k, 1))),
                                            static_cast<int>(std::lround(tracks.faces[0].landmarks(k, 0))));
    green += p[1] > 200 && p[0] < 60 && p[2] < 60;
  }
  EXPECT_GE(green, 64) << "landmark dots at the landmark positions";
  // The wireframe covers the face: many pixels inside the mesh's box change.
  const Eigen::Matrix2Xf mesh = drawer.projectedMesh(tracks.faces[0], image.size());
  const cv::Rect face(cv::Point(mesh.row(0).minCoeff(), mesh.row(1).minCoeff()),
                      cv::Point(mesh.row(0).maxCoeff(), mesh.row(1).maxCoeff()));
  EXPECT_GT(face.area(), 100 * 100);
  EXPECT_GT(differentPixels(blank, image, face), face.area() / 5);
  // The chart (bars and names) and the fps are in the strip, the frame's corners untouched.
  EXPECT_GT(pixelsUnlike(strip(cv::Rect(0, 0, strip.cols, strip.rows / 3)), {35, 35, 35}), strip.cols * strip.rows / 3 / 10);
  EXPECT_EQ(differentPixels(blank, image, {0, 0, 200, 100}), 0);
  EXPECT_EQ(differentPixels(blank, image, {kWidth - 100, 0, 100, 30}), 0);
  // Nothing far from the face changes.
  EXPECT_EQ(differentPixels(blank, image, {0, kHeight - 40, kWidth, 40}), 0);
}

// Draws TRACKS on a grey frame of SIZE and checks that inside every face's box the pixels
// are exactly the faces' drawing (drawFaces on the same frame), and that the panel is drawn.
void expectThePanelClearOfTheFaces(PanelPlacement placement, cv::Size size, const tracking::FaceTracks& tracks) {
  const OverlayDrawer drawer(face::testing::testModel(), placement);
  const cv::Mat blank(size, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat drawn = blank.clone(), faces = blank.clone();
  drawer.draw(drawn, tracks, 29.5);
  drawer.drawFaces(faces, tracks);
  ASSERT_EQ(drawn.size(), drawer.canvasSize(size));
  const cv::Mat frame = drawn(cv::Rect(cv::Point(0, 0), size));
  for (const auto& face : tracks.faces) {
    const cv::Rect box = drawer.faceBox(face, size);
    EXPECT_GT(box.area(), 100 * 100);
    EXPECT_GT(differentPixels(faces, blank, box), box.area() / 10) << "the face is drawn";
    EXPECT_EQ(differentPixels(frame, faces, box), 0) << "the panel is over the face " << face.id;
  }
  const cv::Rect panel = drawer.panelRect(size, tracks);
  ASSERT_FALSE(panel.empty());
  const cv::Mat plain = placement == PanelPlacement::Beside ? cv::Mat(panel.size(), CV_8UC3, cv::Scalar(35, 35, 35))
                                                            : cv::Mat(faces(panel));
  EXPECT_GT(differentPixels(drawn(panel), plain), panel.area() / 20) << "the panel is drawn";
}

// Issue 31: at 400x300 the panel covered the top half of the frame, brows and forehead.
TEST(Overlay, ThePanelBesideTheFrameNeverCoversAFaceAndScalesWithTheFrame) {
  // A face up and to the left, where the panel used to be, and one at the centre.
  const tracking::FaceTracks tracks{0, 0, {syntheticTrack(0.1, {{"jawOpen", 0.5}}, 1, {-14, -10, 60}),
                                           syntheticTrack(-0.2, {{"browInnerUp", 0.7}}, 2, {8, 4, 70})}};
  expectThePanelClearOfTheFaces(PanelPlacement::Beside, {kWidth, kHeight}, tracks);
  const OverlayDrawer drawer(face::testing::testModel(), PanelPlacement::Beside);
  EXPECT_EQ(drawer.canvasSize({640, 480}), cv::Size(640 + 370, 480));
  EXPECT_EQ(drawer.canvasSize({400, 300}), cv::Size(400 + 231, 300));
  EXPECT_EQ(drawer.panelRect({400, 300}, tracks), cv::Rect(400, 0, 231, 131));
  EXPECT_EQ(drawer.panelRect({1920, 1080}, tracks).height, 348);  // at most twice its size
}

TEST(Overlay, ThePanelInsideTheFrameGoesToACornerClearOfTheFacesOrIsLeftOut) {
  const OverlayDrawer drawer(face::testing::testModel(), PanelPlacement::Away);
  const tracking::FaceTracks topLeft{0, 0, {syntheticTrack(0.1, {{"jawOpen", 0.5}}, 1, {-14, -10, 60})}};
  expectThePanelClearOfTheFaces(PanelPlacement::Away, {kWidth, kHeight}, topLeft);
  EXPECT_EQ(drawer.canvasSize({kWidth, kHeight}), cv::Size(kWidth, kHeight));
  const cv::Rect panel = drawer.panelRect({kWidth, kHeight}, topLeft);
  EXPECT_EQ(panel.tl(), cv::Point(kWidth - panel.width, 0)) << "the top-right corner";
  EXPECT_EQ(panel.size(), cv::Size(288, 163));  // 45% of the width: the most it takes
  // A face at the centre leaves less room: a smaller panel, in the first corner of the largest.
  const tracking::FaceTracks centre{0, 0, {syntheticTrack(0.2)}};
  const cv::Rect smaller = drawer.panelRect({kWidth, kHeight}, centre);
  EXPECT_EQ(smaller.tl(), cv::Point(0, 0));
  EXPECT_LT(smaller.width, panel.width);
  EXPECT_GE(smaller.width, panel.width / 2);
  expectThePanelClearOfTheFaces(PanelPlacement::Away, {kWidth, kHeight}, centre);
  // A face close to the camera leaves no corner clear: no panel, only the face's drawing.
  const tracking::FaceTracks near{0, 0, {syntheticTrack(0.0, {}, 1, {0, -1, 22})}};
  EXPECT_TRUE(drawer.panelRect({kWidth, kHeight}, near).empty());
  const cv::Mat blank(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat drawn = blank.clone(), faces = blank.clone();
  drawer.draw(drawn, near, 29.5);
  drawer.drawFaces(faces, near);
  EXPECT_EQ(differentPixels(drawn, faces), 0);
}

TEST(Overlay, NonFiniteValuesAreDrawnAsNeutralOnes) {
  const OverlayDrawer drawer(face::testing::testModel());
  tracking::FaceTracks tracks{0, 0, {syntheticTrack(0.2, {{"jawOpen", 0.5}})}};
  tracks.faces[0].blendshapes[0] = std::nan("");
  tracks.faces[0].focal = std::numeric_limits<double>::infinity();
  cv::Mat image(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  drawer.draw(image, tracks, 29.5);  // no crash, no garbage
  tracking::FaceTracks neutral = tracks;
  neutral.faces[0].blendshapes[0] = 0;
  neutral.faces[0].focal = 0;
  cv::Mat expected(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  drawer.draw(expected, neutral, 29.5);
  EXPECT_EQ(differentPixels(image, expected), 0);
}

TEST(Overlay, NodeWritesAReadableMp4WithOneFramePerInput) {
  const fs::path dir = fs::temp_directory_path() / ("dde_overlay_test_" + std::to_string(::getpid()));
  const fs::path video = dir / "sub" / "overlay.mp4";
  {
    dde::testing::NodeRunner runner("Overlay", {{"path", video.string()}, {"face_model", testing::testModelPath()}});
    constexpr int kFrames = 7;
    for (int i = 0; i < kFrames; ++i) {
      capture::VideoFrame frame{cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(40, 90, 20 * i)), i, i / 30.0};
      runner.push("FRAME", frame, i);
      tracking::FaceTracks tracks{i, i / 30.0, {}};
      if (i != 2) tracks.faces.push_back(syntheticTrack(0.1 * i, {{"jawOpen", 0.1 * i}}));  // frame 2: no face
      runner.push("TRACKS", tracks, i);
    }
    runner.run();
    const auto frames = runner.values<capture::VideoFrame>("FRAME");
    ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
    const cv::Size canvas = OverlayDrawer(face::testing::testModel()).canvasSize({kWidth, kHeight});
    for (const auto& frame : frames) EXPECT_EQ(frame.image.size(), canvas);
    EXPECT_EQ(frames[3].index, 3);
    ASSERT_TRUE(fs::exists(video));
    cv::VideoCapture capture(video.string());
    ASSERT_TRUE(capture.isOpened());
    int read = 0;
    for (cv::Mat image; capture.read(image); ++read) EXPECT_EQ(image.size(), canvas);
    EXPECT_EQ(read, kFrames);
  }
  fs::remove_all(dir);
}

// ---- AvatarRender node ----

TEST(AvatarRenderNode, SideBySidePutsTheCameraFrameLeftOfTheAvatar) {
  dde::testing::NodeRunner runner("AvatarRender", {{"layout", "side_by_side"}, {"width", "320"}, {"height", "240"},
                                                   {"face_model", testing::testModelPath()}});
  runner.push("FRAME", capture::VideoFrame{cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 200)), 0, 0}, 0);
  runner.push("TRACKS", tracking::FaceTracks{0, 0, {syntheticTrack()}}, 0);
  runner.run();
  const auto frames = runner.values<capture::VideoFrame>("FRAME");
  ASSERT_EQ(frames.size(), 1u);
  const cv::Mat& image = frames[0].image;
  ASSERT_EQ(image.size(), cv::Size(640, 240));
  EXPECT_EQ(image.at<cv::Vec3b>(120, 160), cv::Vec3b(0, 0, 200));  // the camera frame
  const cv::Mat avatar = image(cv::Rect(320, 0, 320, 240));
  EXPECT_GT(pixelsUnlike(avatar, avatar.at<cv::Vec3b>(0, 0)), 320 * 240 / 8);  // a face on the background
}

TEST(AvatarRenderNode, MirrorFlipsTheAvatar) {
  const auto render = [](bool mirror) {
    dde::testing::NodeRunner runner("AvatarRender", {{"mirror", mirror ? "true" : "false"},
                                                     {"face_model", testing::testModelPath()}});
    runner.push("TRACKS", tracking::FaceTracks{0, 0, {syntheticTrack(0.5)}}, 0);
    runner.run();
    return runner.values<capture::VideoFrame>("FRAME").at(0).image;
  };
  const cv::Mat plain = render(false), mirrored = render(true);
  ASSERT_EQ(plain.size(), cv::Size(640, 480));
  cv::Mat flipped;
  cv::flip(mirrored, flipped, 1);
  EXPECT_EQ(differentPixels(plain, flipped), 0);
  EXPECT_GT(differentPixels(plain, mirrored), 1000);
}

TEST(AvatarRenderNode, BadLayoutIsAClearError) {
  try {
    dde::testing::NodeRunner runner("AvatarRender", {{"layout", "grid"}, {"face_model", testing::testModelPath()}});
    runner.push("TRACKS", tracking::FaceTracks{}, 0);
    runner.run();
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("parameter 'layout' of AvatarRender expects one of avatar, side_by_side, got 'grid'"), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace dde::visualization
