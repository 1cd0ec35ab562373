#include "nodes/capture/pixel_format.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace dde::capture {

std::string fourccName(std::uint32_t fourcc) {
  std::string name(4, ' ');
  for (int i = 0; i < 4; ++i) {
    const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
    name[i] = (c >= 32 && c < 127) ? c : '?';
  }
  return name;
}

cv::Mat yuyvToBgr(const std::uint8_t* data, std::size_t bytes, int width, int height,
                  std::size_t bytesPerLine) {
  if (width <= 0 || height <= 0 || width % 2 != 0)
    throw PixelFormatError("YUYV frame size " + std::to_string(width) + "x" +
                           std::to_string(height) + " is invalid (width must be even and positive)");
  const std::size_t lineBytes = 2 * static_cast<std::size_t>(width);
  if (bytesPerLine < lineBytes)
    throw PixelFormatError("YUYV line stride " + std::to_string(bytesPerLine) +
                           " is shorter than a line of " + std::to_string(lineBytes) + " bytes");
  // Overflow-safe: a huge stride must not wrap `needed` round to a small number.
  const std::size_t rows = static_cast<std::size_t>(height - 1);
  const std::size_t needed = rows > 0 && bytesPerLine > (SIZE_MAX - lineBytes) / rows
                                 ? SIZE_MAX
                                 : bytesPerLine * rows + lineBytes;
  if (data == nullptr || bytes < needed)
    throw PixelFormatError("YUYV buffer holds " + std::to_string(bytes) + " bytes, a " +
                           std::to_string(width) + "x" + std::to_string(height) +
                           " frame needs " + std::to_string(needed));
  // OpenCV reads the stride from the Mat header: no copy of the raw buffer.
  const cv::Mat packed(height, width, CV_8UC2, const_cast<std::uint8_t*>(data), bytesPerLine);
  cv::Mat bgr;
  cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_YUYV);
  return bgr;
}

cv::Mat mjpegToBgr(const std::uint8_t* data, std::size_t bytes, int width, int height) {
  // A JPEG stream starts with SOI (FF D8) and a marker (FF): checking all three first means
  // only OpenCV's JPEG decoder can claim the buffer (garbage with another format's signature
  // reached the DICOM reader, which aborts the process on a bad file).
  if (data == nullptr || bytes < 4 || data[0] != 0xff || data[1] != 0xd8 || data[2] != 0xff)
    throw PixelFormatError("MJPEG buffer of " + std::to_string(bytes) +
                           " bytes does not start with a JPEG marker");
  // A frame cut short on the wire has no EOI marker (FF D9); libjpeg would "decode" it into a
  // half-grey image, so reject it here. Some cameras pad after EOI, hence the backward search.
  bool hasEnd = false;
  for (std::size_t i = bytes - 1; i >= 1 && !hasEnd; --i) hasEnd = data[i - 1] == 0xff && data[i] == 0xd9;
  if (!hasEnd)
    throw PixelFormatError("MJPEG frame of " + std::to_string(bytes) +
                           " bytes is truncated (no end-of-image marker)");
  const cv::Mat encoded(1, static_cast<int>(bytes), CV_8UC1, const_cast<std::uint8_t*>(data));
  cv::Mat bgr = cv::imdecode(encoded, cv::IMREAD_COLOR);
  if (bgr.empty()) throw PixelFormatError("MJPEG frame of " + std::to_string(bytes) +
                                          " bytes is corrupt or truncated");
  if (bgr.cols != width || bgr.rows != height)
    throw PixelFormatError("MJPEG frame is " + std::to_string(bgr.cols) + "x" +
                           std::to_string(bgr.rows) + ", the camera negotiated " +
                           std::to_string(width) + "x" + std::to_string(height));
  return bgr;
}

cv::Mat toBgr(PixelFormat format, const std::uint8_t* data, std::size_t bytes, int width,
              int height, std::size_t bytesPerLine) {
  return format == PixelFormat::Yuyv ? yuyvToBgr(data, bytes, width, height, bytesPerLine)
                                     : mjpegToBgr(data, bytes, width, height);
}

}  // namespace dde::capture
