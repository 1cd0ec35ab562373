// The packet every capture node emits: one BGR video frame and its gray levels, converted once
// for every node that reads gray. Shared by pointer between nodes (cv::Mat shares its pixels
// too); consumers read the pixels and never write into them.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "framework/packet.h"

namespace dde::capture {

struct VideoFrame {
  cv::Mat image;           // 8-bit BGR
  std::int64_t index = 0;  // 0, 1, 2, ... in the order the source produced frames
  double seconds = 0;      // presentation time: video position, or the driver's timestamp
  cv::Mat gray;            // 8-bit gray of `image` (withGray() fills it; empty: not converted)

  // The frame with its gray levels filled in (capture nodes emit frames so).
  VideoFrame withGray() &&;
  // `gray`, or `image` converted when the frame came without it (frames made by hand).
  cv::Mat grayImage() const;
};

}  // namespace dde::capture

DDE_PACKET_TYPE(dde::capture::VideoFrame, "VideoFrame");
