// Viola-Jones detection: it finds the labelled face in real photos of the data folder, and a
// missing or bad cascade file is a clear error.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"

namespace dde::detection {
namespace {

cv::Rect2d landmarkBox(const dataset::Landmarks& points) {
  const Eigen::RowVector2d low = points.colwise().minCoeff(), high = points.colwise().maxCoeff();
  return {low.x(), low.y(), high.x() - low.x(), high.y() - low.y()};
}

TEST(FaceDetector, FindsTheLabelledFaceInRealPhotos) {
  const auto root = dataDir() / "faces";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no data folder " << root;
  auto faces = dataset::loadFolder(root).faces;
  faces.resize(std::min<std::size_t>(faces.size(), 10));
  FaceDetector detector;
  int found = 0;
  for (const auto& face : faces) {
    const cv::Mat image = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
    const auto best = bestOverlapping(detector.detect(image), landmarkBox(face.points));
    if (best && overlap(*best, landmarkBox(face.points)) > 0.3) ++found;
  }
  // The data's AFW/HELEN faces include profiles Viola-Jones misses; most must be found.
  EXPECT_GE(found, 6) << "of " << faces.size();
}

TEST(FaceDetector, FindsNothingInAFlatImage) {
  FaceDetector detector;
  EXPECT_TRUE(detector.detect(cv::Mat(240, 320, CV_8UC1, cv::Scalar(128))).empty());
  EXPECT_TRUE(detector.detect(cv::Mat()).empty());
}

TEST(FaceDetector, MissingOrBadCascadeIsAClearError) {
  try {
    FaceDetector detector("/nonexistent/cascade.xml");
    FAIL() << "no error for a missing cascade";
  } catch (const DetectorError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cascade.xml does not exist"), std::string::npos) << e.what();
  }
  const auto bad = std::filesystem::path(DDE_BINARY_DIR) / "test_output" / "not_a_cascade.xml";
  std::filesystem::create_directories(bad.parent_path());
  std::ofstream(bad) << "<opencv_storage></opencv_storage>\n";
  EXPECT_THROW(FaceDetector{bad}, DetectorError);
  setenv("DDE_HAAR_CASCADE", "/nonexistent/env.xml", 1);
  EXPECT_THROW(defaultCascadePath(), DetectorError);
  unsetenv("DDE_HAAR_CASCADE");
  EXPECT_NO_THROW(defaultCascadePath());
}

TEST(FaceDetector, PicksTheDetectionOverlappingTheReferenceMost) {
  const std::vector<cv::Rect2d> detections{{0, 0, 10, 10}, {50, 50, 40, 40}, {55, 55, 40, 40}};
  const auto best = bestOverlapping(detections, cv::Rect2d(56, 56, 40, 40));
  ASSERT_TRUE(best);
  EXPECT_EQ(best->x, 55);
  EXPECT_FALSE(bestOverlapping(detections, cv::Rect2d(500, 500, 10, 10)));
  EXPECT_DOUBLE_EQ(overlap({0, 0, 10, 10}, {0, 0, 10, 10}), 1.0);
}

}  // namespace
}  // namespace dde::detection
