#include "nodes/capture/v4l2_camera.h"

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace dde::capture {

namespace {

class SystemV4l2Api final : public V4l2Api {
 public:
  int open(const char* path, int flags) override { return ::open(path, flags); }
  int close(int fd) override { return ::close(fd); }
  int ioctl(int fd, unsigned long request, void* argument) override {
    int result;
    do result = ::ioctl(fd, request, argument);  // restart calls a signal interrupted
    while (result == -1 && errno == EINTR);
    return result;
  }
  void* mmap(std::size_t length, int fd, long offset) override {
    void* address = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset);
    return address == MAP_FAILED ? nullptr : address;
  }
  int munmap(void* address, std::size_t length) override { return ::munmap(address, length); }
  int pollReadable(int fd, int timeoutMs) override {
    pollfd entry{fd, POLLIN, 0};
    const int result = ::poll(&entry, 1, timeoutMs);
    if (result > 0 && (entry.revents & (POLLERR | POLLHUP | POLLNVAL))) {
      errno = ENODEV;  // the driver reports an unplugged camera as POLLERR
      return -1;
    }
    return result;
  }
};

std::uint32_t fourccOf(PixelFormat format) {
  return format == PixelFormat::Yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_MJPEG;
}

// errno values that mean the device itself is gone rather than misused.
bool meansUnplugged(int error) { return error == ENODEV || error == ENXIO || error == EIO; }

}  // namespace

std::shared_ptr<V4l2Api> systemV4l2Api() { return std::make_shared<SystemV4l2Api>(); }

namespace {
std::shared_ptr<V4l2Api>& installedCaptureNodeApi() {
  static std::shared_ptr<V4l2Api> api;
  return api;
}
}  // namespace

std::shared_ptr<V4l2Api> captureNodeV4l2Api() {
  const auto& installed = installedCaptureNodeApi();
  return installed ? installed : systemV4l2Api();
}

void setCaptureNodeV4l2Api(std::shared_ptr<V4l2Api> api) { installedCaptureNodeApi() = std::move(api); }

V4l2Camera::V4l2Camera(CameraRequest request, std::shared_ptr<V4l2Api> api)
    : request_(std::move(request)), api_(std::move(api)) {
  fd_ = api_->open(request_.device.c_str(), O_RDWR | O_NONBLOCK);
  if (fd_ < 0) {
    const int error = errno;
    if (error == ENOENT)
      throw CameraError("camera " + request_.device + " does not exist (is a webcam plugged in?)");
    if (error == EACCES)
      throw CameraError("camera " + request_.device +
                        " is not accessible: permission denied (add yourself to the 'video' group)");
    if (error == EBUSY)
      throw CameraError("camera " + request_.device + " is busy: another program is using it");
    throw CameraError("camera " + request_.device + " cannot be opened: " + std::strerror(error));
  }
  try {
    v4l2_capability capability{};
    if (api_->ioctl(fd_, VIDIOC_QUERYCAP, &capability) < 0)
      fail("is not a V4L2 device", errno);
    const std::uint32_t caps = (capability.capabilities & V4L2_CAP_DEVICE_CAPS)
                                   ? capability.device_caps
                                   : capability.capabilities;
    if (!(caps & V4L2_CAP_VIDEO_CAPTURE))
      throw CameraError("device " + request_.device + " is not a video capture device");
    if (!(caps & V4L2_CAP_STREAMING))
      throw CameraError("camera " + request_.device + " does not support streaming I/O");
    negotiateFormat();
    negotiateRate();
    startStreaming();
  } catch (...) {
    release();
    throw;
  }
}

V4l2Camera::~V4l2Camera() { release(); }

void V4l2Camera::fail(const std::string& what, int error) const {
  const std::string message = "camera " + request_.device + " " + what + ": " + std::strerror(error);
  if (meansUnplugged(error)) throw CameraDisconnected(message);
  if (error == EBUSY)
    throw CameraError("camera " + request_.device + " is busy: another program is streaming from it");
  throw CameraError(message);
}

void V4l2Camera::negotiateFormat() {
  std::string tried;
  for (const PixelFormat candidate : request_.formats) {
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = static_cast<std::uint32_t>(request_.width);
    format.fmt.pix.height = static_cast<std::uint32_t>(request_.height);
    format.fmt.pix.pixelformat = fourccOf(candidate);
    format.fmt.pix.field = V4L2_FIELD_ANY;
    if (api_->ioctl(fd_, VIDIOC_S_FMT, &format) < 0) fail("refused a format", errno);
    // The driver answers with the nearest format it supports, which may be another one.
    tried += (tried.empty() ? "" : ", ") + fourccName(fourccOf(candidate));
    if (format.fmt.pix.pixelformat != fourccOf(candidate)) continue;
    format_ = candidate;
    width_ = static_cast<int>(format.fmt.pix.width);
    height_ = static_cast<int>(format.fmt.pix.height);
    bytesPerLine_ = format.fmt.pix.bytesperline ? format.fmt.pix.bytesperline
                                                : 2 * static_cast<std::size_t>(width_);
    if (width_ <= 0 || height_ <= 0)
      throw CameraError("camera " + request_.device + " negotiated an empty frame size");
    return;
  }
  throw CameraError("camera " + request_.device + " supports none of the pixel formats " + tried);
}

void V4l2Camera::negotiateRate() {
  v4l2_streamparm parameters{};
  parameters.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  parameters.parm.capture.timeperframe = {1, static_cast<std::uint32_t>(std::max(1, request_.fps))};
  // Not every driver can set the rate: keep whatever it runs at then.
  if (api_->ioctl(fd_, VIDIOC_S_PARM, &parameters) == 0 &&
      parameters.parm.capture.timeperframe.numerator > 0)
    fps_ = double(parameters.parm.capture.timeperframe.denominator) /
           parameters.parm.capture.timeperframe.numerator;
  else
    fps_ = request_.fps;
}

void V4l2Camera::startStreaming() {
  v4l2_requestbuffers requestBuffers{};
  requestBuffers.count = static_cast<std::uint32_t>(std::max(2, request_.bufferCount));
  requestBuffers.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  requestBuffers.memory = V4L2_MEMORY_MMAP;
  if (api_->ioctl(fd_, VIDIOC_REQBUFS, &requestBuffers) < 0) fail("refused mmap buffers", errno);
  if (requestBuffers.count < 2)
    throw CameraError("camera " + request_.device + " granted fewer than 2 streaming buffers");
  for (std::uint32_t index = 0; index < requestBuffers.count; ++index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    if (api_->ioctl(fd_, VIDIOC_QUERYBUF, &buffer) < 0) fail("cannot describe a buffer", errno);
    void* address = api_->mmap(buffer.length, fd_, static_cast<long>(buffer.m.offset));
    if (!address) fail("cannot map a buffer", errno);
    buffers_.push_back({address, buffer.length});
    if (api_->ioctl(fd_, VIDIOC_QBUF, &buffer) < 0) fail("cannot queue a buffer", errno);
  }
  v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  if (api_->ioctl(fd_, VIDIOC_STREAMON, &type) < 0) fail("cannot start streaming", errno);
  streaming_ = true;
}

std::optional<CapturedFrame> V4l2Camera::read(int timeoutMs) {
  const int ready = api_->pollReadable(fd_, timeoutMs);
  if (ready == 0) return std::nullopt;
  if (ready < 0) {
    if (errno == EINTR) return std::nullopt;
    fail("stopped delivering frames", errno);
  }
  v4l2_buffer buffer{};
  buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
  buffer.memory = V4L2_MEMORY_MMAP;
  if (api_->ioctl(fd_, VIDIOC_DQBUF, &buffer) < 0) {
    if (errno == EAGAIN) return std::nullopt;
    fail("stopped delivering frames", errno);
  }
  if (buffer.index >= buffers_.size())
    throw CameraError("camera " + request_.device + " returned an unknown buffer index");
  // Convert (which copies into a new BGR image), then hand the buffer back to the driver even
  // when the frame turns out to be corrupt.
  CapturedFrame frame;
  frame.timestampSeconds = double(buffer.timestamp.tv_sec) + 1e-6 * double(buffer.timestamp.tv_usec);
  frame.sequence = buffer.sequence;
  std::optional<PixelFormatError> corrupt;
  try {
    const std::size_t used = std::min<std::size_t>(buffer.bytesused, buffers_[buffer.index].length);
    frame.bgr = toBgr(format_, static_cast<const std::uint8_t*>(buffers_[buffer.index].address),
                      used, width_, height_, bytesPerLine_);
  } catch (const PixelFormatError& error) {
    corrupt = error;
  }
  if (api_->ioctl(fd_, VIDIOC_QBUF, &buffer) < 0) fail("cannot re-queue a buffer", errno);
  if (corrupt) throw PixelFormatError("camera " + request_.device + ": " + corrupt->what());
  return frame;
}

void V4l2Camera::release() noexcept {
  if (fd_ < 0) return;
  if (streaming_) {
    v4l2_buf_type type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    api_->ioctl(fd_, VIDIOC_STREAMOFF, &type);
    streaming_ = false;
  }
  for (const Buffer& buffer : buffers_) api_->munmap(buffer.address, buffer.length);
  buffers_.clear();
  api_->close(fd_);
  fd_ = -1;
}

}  // namespace dde::capture
