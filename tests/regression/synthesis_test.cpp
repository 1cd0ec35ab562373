// The training faces' synthesis (nodes/training/training_synthesis.h, image_augmentation.h):
// photometric copies change the pixels but not the image's size, occlusions change only the
// face's box, the copies come in the documented order with their names, and the
// configuration's synthesis section is read with one-sentence errors.
#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgproc.hpp>

#include "nodes/training/image_augmentation.h"
#include "nodes/training/training_synthesis.h"
#include "tests/face_model/test_model.h"
#include "tests/fitting/fitted_photo.h"
#include "tests/regression/test_faces.h"

namespace dde::regression::testing {
namespace {

cv::Mat texture() {
  cv::Mat gray(240, 320, CV_8UC1);
  cv::randu(gray, 40, 220);
  cv::GaussianBlur(gray, gray, cv::Size(5, 5), 1.5);
  return gray;
}

dataset::Landmarks boxPoints() {
  dataset::Landmarks points(68, 2);
  for (int k = 0; k < 68; ++k) points.row(k) << 100 + (k % 10) * 10, 60 + (k / 10) * 15;  // x 100..190, y 60..150
  return points;
}

TEST(ImageAugmentation, PhotometricCopiesChangeThePixelsNotTheImage) {
  const cv::Mat gray = texture();
  std::mt19937 a(5), b(5);
  const cv::Mat one = photometricCopy(gray, a), same = photometricCopy(gray, b);
  EXPECT_EQ(one.size(), gray.size());
  EXPECT_EQ(one.type(), CV_8UC1);
  cv::Mat difference;
  cv::absdiff(one, gray, difference);
  EXPECT_GT(cv::mean(difference)[0], 1.0);
  cv::absdiff(one, same, difference);
  EXPECT_EQ(cv::countNonZero(difference), 0) << "the same seed gives the same copy";
  EXPECT_THROW(photometricCopy(cv::Mat(10, 10, CV_8UC3), a), std::invalid_argument);
}

TEST(ImageAugmentation, OcclusionsCoverPartOfTheFaceBoxOnly) {
  const cv::Mat gray = texture();
  const dataset::Landmarks points = boxPoints();
  std::mt19937 random(2);
  for (int n = 0; n < 20; ++n) {
    const cv::Mat occluded = occludedCopy(gray, points, random);
    cv::Mat difference;
    cv::absdiff(occluded, gray, difference);
    const int changed = cv::countNonZero(difference);
    EXPECT_GT(changed, 0);
    EXPECT_LE(changed, 0.36 * 90 * 90);
    const cv::Rect box(100, 60, 91, 91);
    EXPECT_EQ(changed, cv::countNonZero(difference(box))) << "only pixels inside the landmarks' box change";
  }
}

TEST(TrainingSynthesis, CopiesComeInOrderWithTheirNames) {
  const face::FaceModel& model = face::testing::testModel();
  const fitting::FittedFace face = fitting::testing::fittedPhoto(320, 240, 0, 0).face;
  fitting::FittedFace second = face;
  second.name = "synthetic/face_2";
  SynthesisCounts counts;
  counts.profiles = 2, counts.photometric = 1, counts.occlusions = 1;
  const std::vector<fitting::FittedFace> faces = {face, second};
  const std::vector<cv::Mat> images = {texture(), texture()};
  const auto made = synthesizeCopies(model, faces, images, counts);
  ASSERT_EQ(made.size(), 8u);
  const char* names[] = {"#pose1", "#pose2", "#light1", "#occluded1"};
  for (int n = 0; n < 8; ++n) {
    EXPECT_EQ(made[n].face.name, (n < 4 ? face.name : second.name) + names[n % 4]);
    EXPECT_EQ(made[n].image.size(), cv::Size(320, 240));
  }
  EXPECT_EQ(made[2].face.points, face.points) << "a photometric copy keeps the landmarks";
  EXPECT_NE(made[0].face.points, face.points) << "a turned copy moves them";
  EXPECT_THROW(synthesizeCopies(model, std::span(faces).first(1), {}, counts), std::invalid_argument);
}

TEST(TrainingSynthesis, TheConfigurationsSynthesisSection) {
  const auto file = temporaryPath("synthesis.yaml");
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << "synthesis:\n  profiles: 2\n  max_yaw: 40\n  photometric: 1\n  occlusions: 3\n  seed: 4\n";
  const auto config = loadLandmarkTrainingConfig(file);
  EXPECT_EQ(config.synthesis.profiles, 2);
  EXPECT_NEAR(config.synthesis.range.maxYaw, 40 * M_PI / 180, 1e-12);
  EXPECT_EQ(config.synthesis.copiesPerFace(), 6);
  EXPECT_EQ(config.synthesis.seed, 4u);
  EXPECT_NE(config.fingerprint(), LandmarkTrainingConfig{}.fingerprint());
  std::ofstream(file) << "synthesis:\n  profiles: -1\n";
  try {
    loadLandmarkTrainingConfig(file);
    ADD_FAILURE() << "a negative count must be refused";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("synthesis.profiles: expected a value in [0, 20]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dde::regression::testing
