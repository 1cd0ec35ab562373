// A V4L2 webcam opened through the kernel API itself: format negotiation (YUYV or MJPEG at a
// requested size and rate), mmap streaming, driver timestamps, and errors a user can act on
// (missing device, busy device, not a camera, unplugged mid-stream).
//
// The system calls go through `V4l2Api`, so tests replace the kernel with a recording of
// buffers and inject faults (a camera that disappears, a corrupt frame) at the V4L2 layer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/capture/pixel_format.h"

namespace dde::capture {

// The system calls V4L2 streaming needs; `systemV4l2Api()` is the real kernel.
class V4l2Api {
 public:
  virtual ~V4l2Api() = default;
  virtual int open(const char* path, int flags) = 0;
  virtual int close(int fd) = 0;
  virtual int ioctl(int fd, unsigned long request, void* argument) = 0;
  virtual void* mmap(std::size_t length, int fd, long offset) = 0;
  virtual int munmap(void* address, std::size_t length) = 0;
  // poll(2) for readability of one descriptor: >0 ready, 0 timeout, <0 error (errno set).
  virtual int pollReadable(int fd, int timeoutMs) = 0;
};
std::shared_ptr<V4l2Api> systemV4l2Api();
// The V4l2Api that V4L2Capture graph nodes open cameras through: the kernel, unless a test
// installed another (tests/reliability unplugs a fake camera under a running graph).
// nullptr restores the kernel. Set it while no graph runs.
std::shared_ptr<V4l2Api> captureNodeV4l2Api();
void setCaptureNodeV4l2Api(std::shared_ptr<V4l2Api> api);

// The device could not be opened or configured; the message names the device.
class CameraError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// The device went away while streaming (USB unplug): close it and try opening again later.
class CameraDisconnected : public CameraError {
 public:
  using CameraError::CameraError;
};

struct CameraRequest {
  std::string device = "/dev/video0";
  int width = 640;
  int height = 480;
  int fps = 30;
  // Formats in order of preference. YUYV needs no decoding; MJPEG is what many USB2 webcams
  // need for 640×480 at 30 fps.
  std::vector<PixelFormat> formats{PixelFormat::Yuyv, PixelFormat::Mjpeg};
  int bufferCount = 4;  // 4 mmap buffers: enough to absorb a slow frame without drops
};

struct CapturedFrame {
  cv::Mat bgr;
  double timestampSeconds = 0;  // driver timestamp (monotonic clock for most drivers)
  std::uint32_t sequence = 0;   // driver frame counter: gaps mean the driver dropped frames
};

class V4l2Camera {
 public:
  // Opens, negotiates and starts streaming. Throws CameraError naming the device.
  explicit V4l2Camera(CameraRequest request, std::shared_ptr<V4l2Api> api = systemV4l2Api());
  ~V4l2Camera();
  V4l2Camera(const V4l2Camera&) = delete;
  V4l2Camera& operator=(const V4l2Camera&) = delete;

  // Waits up to timeoutMs for the next frame; nothing on timeout. Throws CameraDisconnected
  // when the device vanished, PixelFormatError for a frame that does not decode (the buffer
  // is re-queued first, so the next read goes on).
  std::optional<CapturedFrame> read(int timeoutMs);

  // What the driver agreed to (it may differ from the request).
  int width() const { return width_; }
  int height() const { return height_; }
  PixelFormat format() const { return format_; }
  double fps() const { return fps_; }

 private:
  struct Buffer {
    void* address = nullptr;
    std::size_t length = 0;
  };
  [[noreturn]] void fail(const std::string& what, int error) const;
  void negotiateFormat();
  void negotiateRate();
  void startStreaming();
  void release() noexcept;

  CameraRequest request_;
  std::shared_ptr<V4l2Api> api_;
  int fd_ = -1;
  int width_ = 0, height_ = 0;
  std::size_t bytesPerLine_ = 0;
  PixelFormat format_ = PixelFormat::Yuyv;
  double fps_ = 0;
  std::vector<Buffer> buffers_;
  bool streaming_ = false;
};

}  // namespace dde::capture
