// Graph nodes that bring frames in: VideoFile, ImageSequence, V4L2Capture. All emit FRAME
// (VideoFrame) packets stamped with the frame's presentation time in microseconds.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "framework/node.h"
#include "framework/paths.h"
#include "nodes/types/video_frame.h"
#include "nodes/capture/v4l2_camera.h"

namespace dde::capture {

namespace {

namespace fs = std::filesystem;

// Scales so the frame's width is at most maxWidth (0: keep the size).
cv::Mat limitWidth(cv::Mat image, int maxWidth) {
  if (maxWidth <= 0 || image.cols <= maxWidth) return image;
  cv::Mat scaled;
  const double scale = double(maxWidth) / image.cols;
  cv::resize(image, scaled, {}, scale, scale, cv::INTER_AREA);
  return scaled;
}

Timestamp toTimestamp(double seconds) { return static_cast<Timestamp>(std::llround(seconds * 1e6)); }

// Any video OpenCV's FFmpeg backend reads.
//   YAML: - {name: source, type: VideoFile, params: {path: clip.mp4, loops: 1}}
class VideoFileNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("reads the frames of a video file (anything FFmpeg decodes)")
        .output<VideoFrame>("FRAME", "the decoded BGR frames")
        .requiredParam<std::string>("path", "the video file (relative to the working folder; ${DDE_DATA_DIR} names the data folder)")
        .param<std::int64_t>("loops", 1, "how many times to play the file (soak runs loop it)")
        .range(1, std::nullopt)
        .param<std::int64_t>("max_frames", 0, "stop after this many frames; 0 means no limit")
        .range(0, std::nullopt)
        .param<std::int64_t>("max_width", 0, "scale frames down to this width; 0 keeps the size")
        .range(0, 65536);
  }
  void open(const NodeParams& params) override {
    path_ = expandDataDir(params.get<std::string>("path"));
    loops_ = params.get<std::int64_t>("loops");
    maxFrames_ = params.get<std::int64_t>("max_frames");
    maxWidth_ = static_cast<int>(params.get<std::int64_t>("max_width"));
    if (!fs::is_regular_file(path_)) throw std::runtime_error("video file " + path_ + " does not exist");
    openVideo();
  }
  void process(ProcessContext& ctx) override {
    if (maxFrames_ > 0 && emitted_ >= maxFrames_) return ctx.endOfStream();
    cv::Mat image;
    while (!readFrame(image)) {
      if (++loop_ >= loops_) return ctx.endOfStream();
      loopOffset_ = lastSeconds_ + frameSeconds_;
      openVideo();
    }
    VideoFrame frame{limitWidth(image, maxWidth_), emitted_++, loopOffset_ + position_ * frameSeconds_};
    lastSeconds_ = frame.seconds;
    ctx.setTimestamp(toTimestamp(frame.seconds));
    ctx.emit("FRAME", std::move(frame).withGray());
  }
  std::int64_t expectedFrames() const override {
    const std::int64_t all = frameCount_ > 0 ? frameCount_ * loops_ : 0;
    return maxFrames_ > 0 && (all == 0 || maxFrames_ < all) ? maxFrames_ : all;
  }

 private:
  void openVideo() {
    video_.release();
    if (!video_.open(path_, cv::CAP_FFMPEG) || !video_.isOpened())
      throw std::runtime_error("video file " + path_ + " cannot be decoded (not a video, or a codec FFmpeg lacks)");
    const double fps = video_.get(cv::CAP_PROP_FPS);
    frameSeconds_ = fps > 0 && fps < 1000 ? 1.0 / fps : 1.0 / 30;  // 30 fps when the file says nothing
    frameCount_ = static_cast<std::int64_t>(video_.get(cv::CAP_PROP_FRAME_COUNT));
    position_ = -1;
  }
  // The next decodable frame of this pass. A corrupt frame in the middle makes read() fail
  // once; the container still knows later frames, so skip ahead rather than end the stream.
  bool readFrame(cv::Mat& image) {
    for (int attempt = 0; attempt < kCorruptFramesTolerated; ++attempt) {
      ++position_;
      if (video_.read(image) && !image.empty()) return true;
      if (frameCount_ <= 0 || position_ >= frameCount_ - 1) return false;
      spdlog::warn("video file {}: frame {} does not decode, skipping it", path_, position_);
    }
    return false;
  }
  static constexpr int kCorruptFramesTolerated = 50;  // two seconds of video at 25 fps

  std::string path_;
  std::int64_t loops_ = 1, maxFrames_ = 0, emitted_ = 0, loop_ = 0, frameCount_ = 0, position_ = -1;
  int maxWidth_ = 0;
  double frameSeconds_ = 1.0 / 30, loopOffset_ = 0, lastSeconds_ = 0;
  cv::VideoCapture video_;
};
DDE_NODE(VideoFile, VideoFileNode);

// A folder of images (sorted by name) or a glob such as photos/*.png.
//   YAML: - {name: source, type: ImageSequence, params: {path: "shots/*.jpg", fps: 25}}
class ImageSequenceNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("reads a folder of images, or the files a glob names, in name order")
        .output<VideoFrame>("FRAME", "the images as BGR frames")
        .requiredParam<std::string>("path", "a folder, or a glob pattern such as 'shots/*.png' (${DDE_DATA_DIR} names the data folder)")
        .param<double>("fps", 25.0, "frame rate used for the timestamps")
        .range(0.001, 1000)
        .param<std::int64_t>("max_width", 0, "scale images down to this width; 0 keeps the size")
        .range(0, 65536);
  }
  void open(const NodeParams& params) override {
    const std::string path = expandDataDir(params.get<std::string>("path"));
    fps_ = params.get<double>("fps");
    maxWidth_ = static_cast<int>(params.get<std::int64_t>("max_width"));
    std::vector<cv::String> found;
    if (fs::is_directory(path)) {
      for (const auto& entry : fs::directory_iterator(path))
        if (entry.is_regular_file() && isImage(entry.path())) found.push_back(entry.path().string());
    } else {
      cv::glob(path, found, false);
    }
    files_.assign(found.begin(), found.end());
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) throw std::runtime_error("image sequence " + path + " matches no image files");
  }
  void process(ProcessContext& ctx) override {
    while (next_ < files_.size()) {
      const std::string& file = files_[next_++];
      cv::Mat image = cv::imread(file, cv::IMREAD_COLOR);
      if (image.empty()) {
        spdlog::warn("image sequence: {} is not a readable image, skipping it", file);
        continue;
      }
      const double seconds = double(emitted_) / fps_;
      ctx.setTimestamp(toTimestamp(seconds));
      ctx.emit("FRAME", VideoFrame{limitWidth(image, maxWidth_), emitted_++, seconds}.withGray());
      return;
    }
    ctx.endOfStream();
  }
  std::int64_t expectedFrames() const override { return static_cast<std::int64_t>(files_.size()); }

 private:
  static bool isImage(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp" || ext == ".pgm" ||
           ext == ".ppm" || ext == ".tif" || ext == ".tiff" || ext == ".webp";
  }
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  std::int64_t emitted_ = 0;
  double fps_ = 25;
  int maxWidth_ = 0;
};
DDE_NODE(ImageSequence, ImageSequenceNode);

// A live webcam through V4L2. When the camera is unplugged the node keeps the stream open and
// tries to reopen the device every `reconnect_ms`, so tracking resumes when it comes back.
//   YAML: - {name: source, type: V4L2Capture, params: {device: /dev/video0, width: 640, height: 480}}
class V4l2CaptureNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("captures frames from a V4L2 webcam (YUYV or MJPEG), surviving unplug and replug")
        .output<VideoFrame>("FRAME", "the camera frames, stamped with the driver's timestamps")
        .param<std::string>("device", "/dev/video0", "the V4L2 device")
        .param<std::int64_t>("width", 640, "requested frame width (the driver may pick the nearest)")
        .range(16, 8192)
        .param<std::int64_t>("height", 480, "requested frame height")
        .range(16, 8192)
        .param<std::int64_t>("fps", 30, "requested frame rate")
        .range(1, 1000)
        .param<std::string>("format", "auto", "pixel format: auto (YUYV, else MJPEG), yuyv or mjpeg")
        .choices({"auto", "yuyv", "mjpeg"})
        .param<std::int64_t>("max_frames", 0, "stop after this many frames; 0 means until Ctrl-C")
        .range(0, std::nullopt)
        .param<std::int64_t>("reconnect_ms", 1000, "after an unplug, try to reopen this often; 0 ends the stream instead")
        .range(0, 3600000);
  }
  void open(const NodeParams& params) override {
    request_.device = params.get<std::string>("device");
    request_.width = static_cast<int>(params.get<std::int64_t>("width"));
    request_.height = static_cast<int>(params.get<std::int64_t>("height"));
    request_.fps = static_cast<int>(params.get<std::int64_t>("fps"));
    const std::string format = params.get<std::string>("format");
    if (format == "yuyv") request_.formats = {PixelFormat::Yuyv};
    else if (format == "mjpeg") request_.formats = {PixelFormat::Mjpeg};
    maxFrames_ = params.get<std::int64_t>("max_frames");
    reconnectMs_ = static_cast<int>(params.get<std::int64_t>("reconnect_ms"));
    camera_ = std::make_unique<V4l2Camera>(request_, captureNodeV4l2Api());  // a missing camera fails the run here
    spdlog::info("camera {}: {}x{} {} at {:.0f} fps", request_.device, camera_->width(), camera_->height(),
                 camera_->format() == PixelFormat::Yuyv ? "YUYV" : "MJPEG", camera_->fps());
  }
  void process(ProcessContext& ctx) override {
    if (maxFrames_ > 0 && emitted_ >= maxFrames_) return ctx.endOfStream();
    // Each call waits a bounded time, so a stop request is seen within a quarter second.
    if (!camera_ && !reconnect()) return;
    try {
      auto captured = camera_->read(kReadTimeoutMs);
      if (!captured) return;
      // Driver clocks can repeat a timestamp; the stream's must increase.
      Timestamp timestamp = std::max(toTimestamp(captured->timestampSeconds), lastTimestamp_ + 1);
      lastTimestamp_ = timestamp;
      ctx.setTimestamp(timestamp);
      ctx.emit("FRAME", VideoFrame{std::move(captured->bgr), emitted_++, captured->timestampSeconds}.withGray());
    } catch (const CameraDisconnected& error) {
      if (reconnectMs_ <= 0) throw;
      spdlog::warn("{}; will try to reopen it every {} ms", error.what(), reconnectMs_);
      camera_.reset();
      lastAttempt_ = std::chrono::steady_clock::now();
    } catch (const PixelFormatError& error) {
      spdlog::warn("{}; frame skipped", error.what());
    }
  }

 private:
  bool reconnect() {
    const auto now = std::chrono::steady_clock::now();
    const auto wait = lastAttempt_ + std::chrono::milliseconds(reconnectMs_) - now;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
        std::max<std::chrono::steady_clock::duration>(wait, {}), std::chrono::milliseconds(kReadTimeoutMs)));
    if (std::chrono::steady_clock::now() < lastAttempt_ + std::chrono::milliseconds(reconnectMs_)) return false;
    lastAttempt_ = std::chrono::steady_clock::now();
    try {
      camera_ = std::make_unique<V4l2Camera>(request_, captureNodeV4l2Api());
      spdlog::info("camera {} is back", request_.device);
      return true;
    } catch (const CameraError&) {
      return false;  // still gone; the warning was given when it went
    }
  }
  static constexpr int kReadTimeoutMs = 250;

  CameraRequest request_;
  std::unique_ptr<V4l2Camera> camera_;
  std::int64_t maxFrames_ = 0, emitted_ = 0;
  int reconnectMs_ = 1000;
  Timestamp lastTimestamp_ = -1;
  std::chrono::steady_clock::time_point lastAttempt_{};
};
DDE_NODE(V4L2Capture, V4l2CaptureNode);

}  // namespace
}  // namespace dde::capture
