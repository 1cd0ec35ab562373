// A V4L2 "kernel" for tests: serves recorded frame buffers through the V4l2Api calls and
// injects the faults real webcams produce (missing, busy, unplugged mid-stream).
#pragma once

#include <linux/videodev2.h>

#include <cerrno>
#include <cstring>
#include <deque>
#include <vector>

#include "nodes/capture/v4l2_camera.h"

namespace dde::capture::testing {

class FakeCamera final : public V4l2Api {
 public:
  int openErrno = 0;               // nonzero: open fails with this errno
  std::uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  std::vector<std::uint32_t> supportedFormats{V4L2_PIX_FMT_YUYV};
  int width = 64, height = 48;
  std::size_t padding = 0;         // bytes per line beyond 2*width (YUYV)
  std::deque<std::vector<std::uint8_t>> recording;  // frames to deliver, in order
  int unplugAfterFrames = -1;      // >= 0: the device vanishes after this many frames

  int mappedBuffers = 0, closedDescriptors = 0, delivered = 0;
  bool streaming = false;

  int open(const char*, int) override {
    if (openErrno) { errno = openErrno; return -1; }
    return 7;
  }
  int close(int) override { ++closedDescriptors; return 0; }
  int ioctl(int, unsigned long request, void* argument) override {
    switch (request) {
      case VIDIOC_QUERYCAP: {
        auto* caps = static_cast<v4l2_capability*>(argument);
        caps->capabilities = capabilities;
        return 0;
      }
      case VIDIOC_S_FMT: {
        auto* format = static_cast<v4l2_format*>(argument);
        bool supported = false;
        for (auto f : supportedFormats) supported |= f == format->fmt.pix.pixelformat;
        if (!supported) format->fmt.pix.pixelformat = supportedFormats.front();
        format->fmt.pix.width = width;
        format->fmt.pix.height = height;
        pixelFormat_ = format->fmt.pix.pixelformat;
        format->fmt.pix.bytesperline = pixelFormat_ == V4L2_PIX_FMT_YUYV ? 2 * width + padding : 0;
        return 0;
      }
      case VIDIOC_S_PARM: {
        auto* parameters = static_cast<v4l2_streamparm*>(argument);
        parameters->parm.capture.timeperframe = {1, 25};
        return 0;
      }
      case VIDIOC_REQBUFS: {
        auto* requestBuffers = static_cast<v4l2_requestbuffers*>(argument);
        buffers_.assign(requestBuffers->count, std::vector<std::uint8_t>(1 << 16));
        return 0;
      }
      case VIDIOC_QUERYBUF: {
        auto* buffer = static_cast<v4l2_buffer*>(argument);
        buffer->length = static_cast<std::uint32_t>(buffers_.at(buffer->index).size());
        buffer->m.offset = buffer->index * 4096;
        return 0;
      }
      case VIDIOC_QBUF:
        queued_.push_back(static_cast<v4l2_buffer*>(argument)->index);
        return 0;
      case VIDIOC_DQBUF: {
        if (gone()) { errno = ENODEV; return -1; }
        if (queued_.empty() || recording.empty()) { errno = EAGAIN; return -1; }
        auto* buffer = static_cast<v4l2_buffer*>(argument);
        buffer->index = queued_.front();
        queued_.pop_front();
        const auto& frame = recording.front();
        std::memcpy(buffers_[buffer->index].data(), frame.data(), frame.size());
        buffer->bytesused = static_cast<std::uint32_t>(frame.size());
        buffer->sequence = static_cast<std::uint32_t>(delivered);
        buffer->timestamp = {100 + delivered / 25, (delivered % 25) * 40000};
        recording.pop_front();
        ++delivered;
        return 0;
      }
      case VIDIOC_STREAMON: streaming = true; return 0;
      case VIDIOC_STREAMOFF: streaming = false; return 0;
      default: errno = EINVAL; return -1;
    }
  }
  void* mmap(std::size_t, int, long offset) override {
    ++mappedBuffers;
    return buffers_.at(static_cast<std::size_t>(offset / 4096)).data();
  }
  int munmap(void*, std::size_t) override { --mappedBuffers; return 0; }
  int pollReadable(int, int) override {
    if (gone()) { errno = ENODEV; return -1; }
    return recording.empty() ? 0 : 1;
  }

 private:
  bool gone() const { return unplugAfterFrames >= 0 && delivered >= unplugAfterFrames; }
  std::uint32_t pixelFormat_ = 0;
  std::vector<std::vector<std::uint8_t>> buffers_;
  std::deque<std::uint32_t> queued_;
};

}  // namespace dde::capture::testing
