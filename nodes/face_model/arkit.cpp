#include "nodes/face_model/arkit.h"

#include <stdexcept>

namespace dde::face {

const std::array<std::string_view, kArkitCount>& arkitNames() {
  // Apple, ARFaceAnchor.BlendShapeLocation, in the documentation's order.
  static const std::array<std::string_view, kArkitCount> names = {
      "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft",
      "eyeSquintLeft", "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight",
      "eyeLookOutRight", "eyeLookUpRight", "eyeSquintRight", "eyeWideRight", "jawForward",
      "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel", "mouthPucker", "mouthLeft",
      "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft", "mouthFrownRight",
      "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight",
      "mouthRollLower", "mouthRollUpper", "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft",
      "mouthPressRight", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthUpperUpLeft",
      "mouthUpperUpRight", "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft",
      "browOuterUpRight", "cheekPuff", "cheekSquintLeft", "cheekSquintRight", "noseSneerLeft",
      "noseSneerRight", "tongueOut"};
  return names;
}

int arkitIndex(std::string_view name) {
  const auto& names = arkitNames();
  for (int i = 0; i < kArkitCount; ++i)
    if (names[i] == name) return i;
  return -1;
}

ArkitMapping::ArkitMapping(const std::vector<std::string>& expressionNames) {
  const auto& names = arkitNames();
  for (const auto& name : expressionNames) {
    std::string arkit = name;
    bool half = false;
    if (name == "browInnerUp_L" || name == "browInnerUp_R" || name == "cheekPuff_L" || name == "cheekPuff_R") {
      arkit = name.substr(0, name.size() - 2);
      half = true;
    } else if (name.ends_with("_L")) {
      arkit = name.substr(0, name.size() - 2) + "Left";
    } else if (name.ends_with("_R")) {
      arkit = name.substr(0, name.size() - 2) + "Right";
    }
    int index = -1;
    for (int a = 0; a < kArkitCount; ++a)
      if (names[a] == arkit) index = a;
    if (index < 0) throw std::invalid_argument("expression '" + name + "' has no ARKit blendshape.");
    arkitIndex_.push_back(index);
    isHalf_.push_back(half);
  }
}

std::array<double, kArkitCount> ArkitMapping::toArkit(const Eigen::VectorXd& e) const {
  if (e.size() != static_cast<Eigen::Index>(arkitIndex_.size()))
    throw std::invalid_argument("expression vector has " + std::to_string(e.size()) + " entries, expected " +
                                std::to_string(arkitIndex_.size()) + ".");
  std::array<double, kArkitCount> arkit{};
  for (std::size_t j = 0; j < arkitIndex_.size(); ++j)
    arkit[arkitIndex_[j]] += isHalf_[j] ? 0.5 * e[j] : e[j];
  return arkit;
}

Eigen::VectorXd ArkitMapping::fromArkit(const std::array<double, kArkitCount>& arkit) const {
  Eigen::VectorXd e(static_cast<Eigen::Index>(arkitIndex_.size()));
  for (std::size_t j = 0; j < arkitIndex_.size(); ++j) e[j] = arkit[arkitIndex_[j]];
  return e;
}

}  // namespace dde::face
