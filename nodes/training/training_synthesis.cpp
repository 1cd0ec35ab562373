#include "nodes/training/training_synthesis.h"

#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

#include <tbb/parallel_for.h>

#include "nodes/training/image_augmentation.h"

namespace dde::regression {

namespace {
constexpr double kDegree = 3.14159265358979323846 / 180;
}

void readSynthesisCounts(const TrainingConfigReader& reader, const YAML::Node& section, SynthesisCounts& counts) {
  reader.read(section, "synthesis", "profiles", counts.profiles, 0, 20);
  double yaw = counts.range.maxYaw / kDegree, pitch = counts.range.maxPitch / kDegree;
  reader.read(section, "synthesis", "max_yaw", yaw, 0, 80);
  reader.read(section, "synthesis", "max_pitch", pitch, 0, 45);
  counts.range = {yaw * kDegree, pitch * kDegree};
  reader.read(section, "synthesis", "photometric", counts.photometric, 0, 20);
  reader.read(section, "synthesis", "occlusions", counts.occlusions, 0, 20);
}

std::string synthesisCountsText(const SynthesisCounts& counts) {
  if (counts.copiesPerFace() == 0) return "";
  std::ostringstream text;
  text << " copies " << counts.profiles << ' ' << counts.range.maxYaw << ' ' << counts.range.maxPitch << ' '
       << counts.photometric << ' ' << counts.occlusions << ' ' << counts.seed;
  return text.str();
}

std::vector<fitting::SynthesizedFace> synthesizeCopies(const face::FaceModel& model,
                                                       std::span<const fitting::FittedFace> faces,
                                                       std::span<const cv::Mat> images, const SynthesisCounts& counts) {
  if (faces.size() != images.size()) throw std::invalid_argument("synthesizeCopies: one image per face");
  const int copies = counts.copiesPerFace();
  std::vector<fitting::SynthesizedFace> made(faces.size() * static_cast<std::size_t>(copies));
  tbb::parallel_for(std::size_t{0}, made.size(), [&](std::size_t n) {
    const std::size_t i = n / copies;
    const int k = static_cast<int>(n % copies);
    std::mt19937 random(static_cast<std::uint32_t>(counts.seed * 2654435761u + n));
    fitting::SynthesizedFace& copy = made[n];
    if (k < counts.profiles) {
      copy = fitting::rotateFace(model, faces[i], images[i], fitting::randomProfile(faces[i], random, counts.range), k + 1);
      return;
    }
    copy.face = faces[i];
    if (k < counts.profiles + counts.photometric) {
      copy.image = photometricCopy(images[i], random);
      copy.face.name += "#light" + std::to_string(k - counts.profiles + 1);
    } else {
      copy.image = occludedCopy(images[i], faces[i].points, random);
      copy.face.name += "#occluded" + std::to_string(k - counts.profiles - counts.photometric + 1);
    }
  });
  return made;
}

}  // namespace dde::regression
