#include "nodes/types/finite_face.h"

#include <cmath>
#include <set>

namespace dde::tracking {
namespace {

bool finite(const auto& matrix) { return matrix.allFinite(); }

// An eye with anything non-finite is an eye whose pupil was not found.
bool makeFinite(EyeGaze& eye) {
  bool replaced = false;
  if (!std::isfinite(eye.yaw) || !std::isfinite(eye.pitch) || !eye.pupil.allFinite()) {
    eye.found = false;
    eye.pupil.setZero();
    eye.yaw = eye.pitch = 0;
    replaced = true;
  }
  if (eye.opening && !std::isfinite(*eye.opening)) {
    eye.opening.reset();
    replaced = true;
  }
  return replaced;
}

}  // namespace

HeldValues FiniteFaces::replace(FaceTrack& face) {
  HeldValues held;
  const auto found = last_.find(face.id);
  const FaceTrack* last = found == last_.end() ? nullptr : &found->second;
  const auto& names = face::arkitNames();
  for (int i = 0; i < face::kArkitCount; ++i)
    if (!std::isfinite(face.blendshapes[i])) {
      face.blendshapes[i] = last ? last->blendshapes[i] : 0.0;
      held.emplace_back(names[i]);
    }
  if (!finite(face.landmarks)) {
    for (int k = 0; k < kLandmarkCount; ++k)
      for (int c = 0; c < 2; ++c)
        if (!std::isfinite(face.landmarks(k, c))) face.landmarks(k, c) = last ? last->landmarks(k, c) : 0.0;
    held.emplace_back("landmarks");
  }
  if (!finite(face.rotation.coeffs()) || !(face.rotation.norm() > 1e-9)) {
    face.rotation = last ? last->rotation : Eigen::Quaterniond::Identity();
    held.emplace_back("rotation");
  }
  if (!finite(face.translation)) {
    face.translation = last ? last->translation : Eigen::Vector3d::Zero();
    held.emplace_back("translation");
  }
  if (!std::isfinite(face.focal)) {
    face.focal = last ? last->focal : 0.0;
    held.emplace_back("focal");
  }
  if (!std::isfinite(face.confidence)) {
    face.confidence = 0;
    held.emplace_back("confidence");
  }
  if (makeFinite(face.leftEye)) held.emplace_back("leftEye");
  if (makeFinite(face.rightEye)) held.emplace_back("rightEye");
  if (!held.empty()) {
    ++facesHeld_;
    for (const std::string& name : held) ++counts_[name];
  }
  FaceTrack& kept = last_[face.id];
  kept = face;
  kept.state.reset();  // the tracker's state is not needed here
  return held;
}

std::vector<HeldValues> FiniteFaces::apply(FaceTracks& tracks) {
  if (!std::isfinite(tracks.seconds)) tracks.seconds = lastSeconds_;
  lastSeconds_ = tracks.seconds;
  std::set<int> present;
  for (const FaceTrack& face : tracks.faces) present.insert(face.id);
  std::erase_if(last_, [&](const auto& entry) { return !present.contains(entry.first); });
  std::vector<HeldValues> held;
  for (FaceTrack& face : tracks.faces) held.push_back(replace(face));
  return held;
}

std::string FiniteFaces::heldSummary() const {
  std::string out;
  for (const auto& [name, count] : counts_) {
    if (!out.empty()) out += ", ";
    out += name + " " + std::to_string(count);
  }
  return out;
}

}  // namespace dde::tracking
