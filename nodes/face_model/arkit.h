// Apple ARKit's 52 blendshape coefficients from the model's expression weights
// (ICT-FaceKit names its 53 expressions after ARKit's with _L/_R; it splits browInnerUp and
// cheekPuff into halves and lacks tongueOut). Mapping: "eyeBlink_L" -> "eyeBlinkLeft",
// "jawOpen" -> "jawOpen"; browInnerUp and cheekPuff are the mean of their two halves (each
// half is one side of the full ARKit shape); tongueOut, which the model lacks, is 0.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace dde::face {

inline constexpr int kArkitCount = 52;

// ARKit's names in Apple's documented order (eyeBlinkLeft ... tongueOut).
const std::array<std::string_view, kArkitCount>& arkitNames();
// The position of an ARKit name in arkitNames(), or -1.
int arkitIndex(std::string_view name);

class ArkitMapping {
 public:
  // expressionNames: the model's names in the order of e (FaceModel::expressionNames()).
  // Throws std::invalid_argument when a name maps to no ARKit shape.
  explicit ArkitMapping(const std::vector<std::string>& expressionNames);

  // ARKit weights (order of arkitNames()) from the model's e.
  std::array<double, kArkitCount> toArkit(const Eigen::VectorXd& e) const;
  // The model's e from ARKit weights (halves get the full value; tongueOut is dropped).
  Eigen::VectorXd fromArkit(const std::array<double, kArkitCount>& arkit) const;

 private:
  // For each model expression, the ARKit index it feeds, and whether it is half of a split.
  std::vector<int> arkitIndex_;
  std::vector<bool> isHalf_;
};

}  // namespace dde::face
