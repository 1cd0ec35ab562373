// Fuzz target: raw V4L2 buffers through the pixel-format converters, with the frame geometry
// the driver reports also taken from the input. Layout: byte 0 the format (even YUYV, odd
// MJPEG; bit 1 set: the extra bytes per line are shifted up 48 bits, a driver reporting a
// nonsense stride), bytes 1-2 width, 3-4 height, 5-6 extra bytes per line (little-endian),
// then the buffer. Documented error: PixelFormatError; a returned image has the stated size.
#include <cstdlib>

#include "nodes/capture/pixel_format.h"
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {

int pixelFormat(const std::uint8_t* data, std::size_t size) {
  if (size < 7) return 0;
  auto u16 = [&](std::size_t at) { return static_cast<int>(data[at] | (data[at + 1] << 8)); };
  const capture::PixelFormat format = data[0] % 2 == 0 ? capture::PixelFormat::Yuyv : capture::PixelFormat::Mjpeg;
  // Sizes up to 4095 cover every webcam mode and keep a YUYV frame within libFuzzer's memory.
  const int width = u16(1) % 4096, height = u16(3) % 4096;
  const std::size_t extra = static_cast<std::size_t>(u16(5)) << (data[0] & 2 ? 48 : 0);
  const std::size_t stride = 2 * static_cast<std::size_t>(width) + extra;
  try {
    const cv::Mat bgr = capture::toBgr(format, data + 7, size - 7, width, height, stride);
    if (bgr.cols != width || bgr.rows != height || bgr.type() != CV_8UC3) std::abort();
  } catch (const capture::PixelFormatError&) {
  }
  return 0;
}

}  // namespace dde::fuzz
