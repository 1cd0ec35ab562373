// Which tracked face an output node follows: a track id, or the first face of each frame.
#pragma once

#include <cstdint>

#include "nodes/types/face_track.h"

namespace dde::output {

// The face with track id ID in TRACKS, or its first face when ID < 0; nullptr when absent.
inline const tracking::FaceTrack* selectFace(const tracking::FaceTracks& tracks, std::int64_t id) {
  for (const auto& face : tracks.faces)
    if (id < 0 || face.id == id) return &face;
  return nullptr;
}

}  // namespace dde::output
