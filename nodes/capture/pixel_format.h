// Conversion of raw camera buffers (the pixel formats V4L2 webcams deliver) to BGR images.
// Pure functions on bytes, so they are tested and fuzzed on recorded buffers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include <opencv2/core.hpp>

namespace dde::capture {

// A buffer that cannot be a frame of the stated format and size.
class PixelFormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class PixelFormat { Yuyv, Mjpeg };

// "YUYV", "MJPG": the V4L2 four-character code.
std::string fourccName(std::uint32_t fourcc);

// YUYV 4:2:2 (Y0 U Y1 V per pixel pair) with `bytesPerLine` >= 2*width to a BGR image.
// Throws PixelFormatError when the buffer is shorter than height lines or the size is odd.
cv::Mat yuyvToBgr(const std::uint8_t* data, std::size_t bytes, int width, int height,
                  std::size_t bytesPerLine);

// One Motion-JPEG frame to a BGR image. Throws PixelFormatError for a buffer that does not
// decode (truncated or corrupt frames happen on flaky USB links) or whose size differs from
// the negotiated width × height.
cv::Mat mjpegToBgr(const std::uint8_t* data, std::size_t bytes, int width, int height);

// Dispatches on the format.
cv::Mat toBgr(PixelFormat format, const std::uint8_t* data, std::size_t bytes, int width,
              int height, std::size_t bytesPerLine);

}  // namespace dde::capture
