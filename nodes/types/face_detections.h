// The FaceDetection node's output: face boxes of one frame in the 2D landmark regressor's
// box convention (the bounding box of the 68 landmarks), largest first. `searched` is false
// on frames where no search ran (the boxes are then empty, not "no face").
// SearchRequest: TrackCheck's word to FaceDetection over a loop edge, whether the next frame
// needs a search.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "framework/packet.h"

namespace dde::tracking {

struct FaceDetections {
  bool searched = false;
  std::vector<cv::Rect2d> boxes;
};

struct SearchRequest {
  bool search = true;
};

}  // namespace dde::tracking

DDE_PACKET_TYPE(dde::tracking::FaceDetections, "FaceDetections");
DDE_PACKET_TYPE(dde::tracking::SearchRequest, "SearchRequest");
