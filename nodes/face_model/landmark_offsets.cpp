#include "nodes/face_model/landmark_offsets.h"

#include <fstream>
#include <sstream>

#include "nodes/face_model/face_model.h"

namespace dde::face {

Eigen::Matrix3Xd readLandmarkOffsets(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ModelError("landmark offsets file '" + file.string() + "' cannot be read.");
  Eigen::Matrix3Xd offsets = Eigen::Matrix3Xd::Zero(3, kLandmarkCount);
  std::vector<bool> seen(kLandmarkCount, false);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    int k = -1;
    Eigen::Vector3d o;
    std::string rest;
    if (!(fields >> k >> o.x() >> o.y() >> o.z()) || (fields >> rest) || k < 0 || k >= kLandmarkCount || seen[k])
      throw ModelError("landmark offsets file '" + file.string() + "', line " + std::to_string(number) +
                       ": expected 'k x y z' with a landmark k in 0-67 given once");
    seen[k] = true;
    offsets.col(k) = o;
  }
  for (int k = 0; k < kLandmarkCount; ++k)
    if (!seen[k])
      throw ModelError("landmark offsets file '" + file.string() + "' has no line for landmark " + std::to_string(k));
  return offsets;
}

void writeLandmarkOffsets(const std::filesystem::path& file, const Eigen::Matrix3Xd& offsets,
                          const std::string& header) {
  std::ostringstream text;
  std::istringstream lines(header);
  for (std::string line; std::getline(lines, line);) text << "# " << line << "\n";
  char buffer[96];
  for (int k = 0; k < offsets.cols(); ++k) {
    std::snprintf(buffer, sizeof buffer, "%d %.5f %.5f %.5f\n", k, offsets(0, k), offsets(1, k), offsets(2, k));
    text << buffer;
  }
  std::ofstream out(file, std::ios::trunc);
  if (!(out << text.str()) || !out.flush()) throw ModelError("cannot write landmark offsets file '" + file.string() + "'.");
}

}  // namespace dde::face
