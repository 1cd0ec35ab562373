// Visualisation nodes: pictures of the tracking result for people.
//
//   AvatarRender  a lit 3D head driven by the tracked pose and blendshapes (avatar_renderer.h)
//   Overlay       the tracking result drawn on the camera frame (overlay_drawer.h), written
//                 to an MP4 file and/or shown in a window
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <spdlog/spdlog.h>

#include "framework/node.h"
#include "nodes/types/video_frame.h"
#include "nodes/types/face_track.h"
#include "nodes/visualization/avatar_renderer.h"
#include "nodes/visualization/overlay_drawer.h"
#include "nodes/visualization/preview_window.h"

namespace dde::visualization {
namespace {

std::shared_ptr<const face::FaceModel> loadModel(const NodeParams& params) {
  return face::sharedFaceModel(params.get<std::string>("face_model"));
}

const tracking::FaceTrack* firstFace(const tracking::FaceTracks& tracks) {
  return tracks.faces.empty() ? nullptr : &tracks.faces.front();
}

// Renders the first tracked face as an avatar, alone or to the right of the camera frame.
//   YAML: - {name: avatar, type: AvatarRender, inputs: {TRACKS: track.TRACKS, FRAME: camera.FRAME},
//            params: {layout: side_by_side}}
class AvatarRenderNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("renders the tracked face as a lit 3D avatar head (alone or beside the camera frame)")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces; the first one drives the avatar")
        .optionalInput<capture::VideoFrame>("FRAME", "the camera frame, shown on the left with layout side_by_side")
        .output<capture::VideoFrame>("FRAME", "the rendered image")
        .param<std::int64_t>("width", 640, "width of the avatar image in pixels")
        .range(16, 8192)
        .param<std::int64_t>("height", 480, "height of the avatar image in pixels")
        .range(16, 8192)
        .param<std::string>("layout", "avatar",
                            "avatar: the avatar alone; side_by_side: the camera frame (scaled to width x height) "
                            "left of the avatar, 2 x width wide")
        .choices({"avatar", "side_by_side"})
        .param<bool>("mirror", false, "flip the avatar left-right like a mirror (false: as the camera sees the face)")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote")
        .parallel();
  }
  void open(const NodeParams& params) override {
    const auto width = params.get<std::int64_t>("width"), height = params.get<std::int64_t>("height");
    size_ = cv::Size(static_cast<int>(width), static_cast<int>(height));
    const std::string layout = params.get<std::string>("layout");
    sideBySide_ = layout == "side_by_side";
    mirror_ = params.get<bool>("mirror");
    model_ = loadModel(params);
    renderer_ = std::make_unique<AvatarRenderer>(*model_);
  }
  void process(ProcessContext& ctx) override {
    const auto& tracks = ctx.get<tracking::FaceTracks>("TRACKS");
    Rasterizer rasterizer(size_);  // per call: process() runs on several frames at once
    renderer_->render(firstFace(tracks), rasterizer, kBackground);
    cv::Mat avatar = rasterizer.image();
    if (mirror_) cv::flip(avatar, avatar, 1);
    capture::VideoFrame out{avatar, tracks.frame, tracks.seconds};  // shares the local buffer
    if (sideBySide_) {
      out.image.create(size_.height, 2 * size_.width, CV_8UC3);
      cv::Mat left = out.image(cv::Rect(0, 0, size_.width, size_.height));
      if (ctx.has("FRAME")) {
        const cv::Mat& camera = ctx.get<capture::VideoFrame>("FRAME").image;
        if (camera.size() == size_) camera.copyTo(left);
        else cv::resize(camera, left, size_, 0, 0, cv::INTER_AREA);
      } else {
        fill(left, kBackground);
      }
      avatar.copyTo(out.image(cv::Rect(size_.width, 0, size_.width, size_.height)));
    }
    ctx.emit("FRAME", std::move(out));
  }

 private:
  static inline const cv::Vec3b kBackground{60, 50, 45};  // dark blue-grey
  cv::Size size_;
  bool sideBySide_ = false, mirror_ = false;
  std::shared_ptr<const face::FaceModel> model_;
  std::unique_ptr<AvatarRenderer> renderer_;
};
DDE_NODE(AvatarRender, AvatarRenderNode);

// Draws the tracking result on the camera frame; writes an MP4 and/or shows a window.
//   YAML: - {name: overlay, type: Overlay, inputs: {FRAME: camera.FRAME, TRACKS: track.TRACKS},
//            params: {path: out/overlay.mp4}}
class OverlayNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("draws landmarks, mesh, head axes, track id on the frame, blendshapes and fps in a panel beside it or clear of the faces; writes MP4 / shows a window")
        .input<capture::VideoFrame>("FRAME", "the camera frames")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces of the same frames")
        .output<capture::VideoFrame>("FRAME", "the drawn frame (wider by the panel with panel: beside)")
        .param<std::string>("path", "", "MP4 file to write (mp4v; its folder is created); empty: none")
        .param<double>("video_fps", 30.0, "frame rate stored in the MP4 file")
        .range(0.001, 1000)
        .param<std::string>("panel", "beside",
                            "where the blendshape panel goes, never over a face: beside (a strip right of the frame, "
                            "a wider picture) or away (inside the frame, in a corner clear of the faces; left out when none is)")
        .choices({"beside", "away"})
        .param<bool>("window", false, "show the frames in a window (only when $DISPLAY is set; the Preview node also ends the run when it is closed)")
        .param<std::string>("face_model", "", "the face model file; empty: the one dde model build wrote");
  }
  void open(const NodeParams& params) override {
    nodeName_ = params.nodeName();
    path_ = params.get<std::string>("path");
    videoFps_ = params.get<double>("video_fps");
    const char* display = std::getenv("DISPLAY");
    window_ = params.get<bool>("window") && display && *display;
    if (params.get<bool>("window") && !window_)
      spdlog::warn("node {}: window: true but $DISPLAY is not set; no window is shown", nodeName_);
    model_ = loadModel(params);
    drawer_ = std::make_unique<OverlayDrawer>(
        *model_, params.get<std::string>("panel") == "away" ? PanelPlacement::Away : PanelPlacement::Beside);
  }
  void process(ProcessContext& ctx) override {
    if (!ctx.has("FRAME")) return;  // nothing to draw on
    const auto& frame = ctx.get<capture::VideoFrame>("FRAME");
    capture::VideoFrame out{frame.image.clone(), frame.index, frame.seconds};
    const auto now = std::chrono::steady_clock::now();
    if (calls_ > 0) {
      // Frames per second at which the overlay receives frames (what the viewer sees),
      // smoothed over about ten frames.
      const double instant = 1.0 / std::max(1e-6, std::chrono::duration<double>(now - last_).count());
      fps_ = calls_ == 1 ? instant : 0.9 * fps_ + 0.1 * instant;
    }
    last_ = now;
    ++calls_;
    static const tracking::FaceTracks kNone;
    drawer_->draw(out.image, ctx.has("TRACKS") ? ctx.get<tracking::FaceTracks>("TRACKS") : kNone, fps_);
    if (!path_.empty()) write(out.image);
    if (window_) PreviewWindows::instance().show("dde " + nodeName_, out.image);
    ctx.emit("FRAME", std::move(out));
  }
  void close() override {
    writer_.release();
    if (window_) PreviewWindows::instance().close("dde " + nodeName_);
    window_ = false;
  }

 private:
  void write(const cv::Mat& image) {
    if (!writer_.isOpened()) {
      const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
      std::error_code error;
      if (!parent.empty()) std::filesystem::create_directories(parent, error);
      videoSize_ = image.size();
      if (!writer_.open(path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), videoFps_, videoSize_))
        throw std::runtime_error("cannot create video " + path_ + " (mp4v codec)");
    }
    if (image.size() != videoSize_)
      throw std::runtime_error("frame size changed from " + std::to_string(videoSize_.width) + "x" +
                               std::to_string(videoSize_.height) + " to " + std::to_string(image.cols) + "x" +
                               std::to_string(image.rows) + "; an MP4 file holds one size");
    writer_.write(image);
  }

  std::string nodeName_, path_;
  double videoFps_ = 30;
  bool window_ = false;
  std::shared_ptr<const face::FaceModel> model_;
  std::unique_ptr<OverlayDrawer> drawer_;
  cv::VideoWriter writer_;
  cv::Size videoSize_;
  std::chrono::steady_clock::time_point last_;
  std::int64_t calls_ = 0;
  double fps_ = 0;
};
DDE_NODE(Overlay, OverlayNode);

}  // namespace
}  // namespace dde::visualization
