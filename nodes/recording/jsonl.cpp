#include "nodes/recording/jsonl.h"

#include <charconv>
#include <cmath>

namespace dde::recording {
namespace {

void appendNumber(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += "null";
    return;
  }
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  out.append(text, result.ptr);
}

// `, "NAME": {"found": .., "pupil": [x, y], "yaw": .., "pitch": .., "opening": .. or null}`
void appendEye(std::string& out, const char* name, const tracking::EyeGaze& eye) {
  out += ", \"";
  out += name;
  out += "\": {\"found\": ";
  out += eye.found ? "true" : "false";
  out += ", \"pupil\": [";
  appendNumber(out, eye.pupil.x());
  out += ", ";
  appendNumber(out, eye.pupil.y());
  out += "], \"yaw\": ";
  appendNumber(out, eye.yaw);
  out += ", \"pitch\": ";
  appendNumber(out, eye.pitch);
  out += ", \"opening\": ";
  if (eye.opening) appendNumber(out, *eye.opening);
  else out += "null";
  out += "}";
}

}  // namespace

std::string toJsonLine(const tracking::FaceTracks& tracks, const std::vector<tracking::HeldValues>& held) {
  std::string out;
  out.reserve(2200 + 2800 * tracks.faces.size());  // measured: ~2.5 kB per face
  out += "{\"frame\": " + std::to_string(tracks.frame) + ", \"time\": ";
  appendNumber(out, tracks.seconds);
  out += ", \"faces\": [";
  for (std::size_t f = 0; f < tracks.faces.size(); ++f) {
    const tracking::FaceTrack& face = tracks.faces[f];
    if (f) out += ", ";
    out += "{\"id\": " + std::to_string(face.id) + ", \"user\": " + std::to_string(face.user) + ", \"landmarks\": [";
    for (int k = 0; k < tracking::kLandmarkCount; ++k) {
      out += k ? ", [" : "[";
      appendNumber(out, face.landmarks(k, 0));
      out += ", ";
      appendNumber(out, face.landmarks(k, 1));
      out += "]";
    }
    const auto& q = face.rotation;
    out += "], \"rotation\": [";
    const double rotation[4] = {q.w(), q.x(), q.y(), q.z()};
    for (int i = 0; i < 4; ++i) {
      if (i) out += ", ";
      appendNumber(out, rotation[i]);
    }
    out += "], \"translation\": [";
    for (int i = 0; i < 3; ++i) {
      if (i) out += ", ";
      appendNumber(out, face.translation[i]);
    }
    out += "], \"focal\": ";
    appendNumber(out, face.focal);
    out += ", \"blendshapes\": {";
    const auto& names = face::arkitNames();
    for (int i = 0; i < face::kArkitCount; ++i) {
      if (i) out += ", ";
      out += '"';
      out += names[i];  // ARKit names are plain ASCII identifiers: nothing to escape
      out += "\": ";
      appendNumber(out, face.blendshapes[i]);
    }
    out += "}, \"confidence\": ";
    appendNumber(out, face.confidence);
    out += ", \"keyframe\": ";
    out += face.keyframe ? "true" : "false";
    appendEye(out, "leftEye", face.leftEye);
    appendEye(out, "rightEye", face.rightEye);
    if (f < held.size() && !held[f].empty()) {
      out += ", \"held\": [";
      for (std::size_t i = 0; i < held[f].size(); ++i) {
        if (i) out += ", ";
        out += '"' + held[f][i] + '"';  // ARKit names and fixed words: nothing to escape
      }
      out += "]";
    }
    out += "}";
  }
  out += "]}";
  return out;
}

}  // namespace dde::recording
