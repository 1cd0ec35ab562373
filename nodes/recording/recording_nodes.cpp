// Recorders: nodes that write results to disk.
//
//   JsonlRecorder  one JSON object per frame (jsonl.h), one line each.
//   FrameWriter    video frames as image files (for pictures and for debugging a graph).
#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "framework/node.h"
#include "nodes/types/video_frame.h"
#include "nodes/recording/jsonl.h"
#include "nodes/recording/line_file.h"

namespace dde::recording {
namespace {

// Writes each frame's line as soon as the frame arrives (line_file.h: a crash loses at most
// the frame in hand; a failed write stops the run with a message and the lines written before
// stay valid JSON lines). Non-finite numbers are replaced (finite_face.h) and named in the
// face's "held"; a count is logged at close.
//   YAML: - {name: record, type: JsonlRecorder, params: {path: out/tracks.jsonl}}
class JsonlRecorderNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("writes every frame's tracking result as one JSON line")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces of each frame")
        .requiredParam<std::string>("path", "the .jsonl file to write (its folder is created; an existing file is replaced)");
  }
  void open(const NodeParams& params) override {
    nodeName_ = params.nodeName();
    path_ = params.get<std::string>("path");
    file_ = std::make_unique<LineFile>(path_, "recording", "frames");
  }
  void process(ProcessContext& ctx) override {
    tracking::FaceTracks tracks = ctx.get<tracking::FaceTracks>("TRACKS");
    const std::vector<tracking::HeldValues> held = finite_.apply(tracks);
    file_->append(toJsonLine(tracks, held));
  }
  void close() override {
    file_.reset();
    if (finite_.facesHeld() > 0)
      spdlog::warn("JsonlRecorder {}: {} faces had values that could not be read, held in {} (\"held\": {})",
                   nodeName_, finite_.facesHeld(), path_, finite_.heldSummary());
  }

 private:
  std::string nodeName_, path_;
  std::unique_ptr<LineFile> file_;
  tracking::FiniteFaces finite_;
};
DDE_NODE(JsonlRecorder, JsonlRecorderNode);

// Writes every `every`-th frame from frame `first` on as an image file named by a printf
// pattern with the frame index (the extension picks the format: .png, .jpg, ...).
//   YAML: - {name: shots, type: FrameWriter, params: {path: "out/frame_%05d.png", every: 100}}
class FrameWriterNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("writes video frames as image files")
        .input<capture::VideoFrame>("FRAME", "the frames")
        .param<std::string>("path", "out/frame_%05d.png", "file name pattern; %d (or %05d: zero-padded to 5 digits) is the frame index")
        .param<std::int64_t>("every", 1, "write every n-th frame")
        .range(1, std::nullopt)
        .param<std::int64_t>("first", 0, "the first frame index to write")
        .range(0, std::nullopt);
  }
  void open(const NodeParams& params) override {
    pattern_ = params.get<std::string>("path");
    every_ = params.get<std::int64_t>("every");
    first_ = params.get<std::int64_t>("first");
    // Exactly one %d, %5d or %05d: the pattern is the user's, never a printf format.
    const auto at = pattern_.find('%');
    std::size_t end = at == std::string::npos ? at : pattern_.find_first_not_of("0123456789", at + 1);
    if (at == std::string::npos || end == std::string::npos || pattern_[end] != 'd' ||
        pattern_.find('%', end) != std::string::npos)
      throw std::invalid_argument("path '" + pattern_ + "' must hold exactly one %d (or %05d) for the frame index");
    prefix_ = pattern_.substr(0, at);
    suffix_ = pattern_.substr(end + 1);
    zeroPad_ = end > at + 1 && pattern_[at + 1] == '0';
    width_ = end > at + 1 ? std::stoi(pattern_.substr(at + 1, end - at - 1)) : 0;
    const std::filesystem::path parent = std::filesystem::path(fileFor(0)).parent_path();
    std::error_code error;
    if (!parent.empty()) std::filesystem::create_directories(parent, error);
  }
  void process(ProcessContext& ctx) override {
    const auto& frame = ctx.get<capture::VideoFrame>("FRAME");
    if (frame.index < first_ || (frame.index - first_) % every_ != 0) return;
    const std::string file = fileFor(frame.index);
    bool written = false;
    try {
      written = cv::imwrite(file, frame.image);
    } catch (const cv::Exception& error) {
      throw std::runtime_error("cannot write image " + file + ": " + error.err);
    }
    if (!written) throw std::runtime_error("cannot write image " + file + " (unwritable folder or unknown extension)");
  }

 private:
  std::string fileFor(std::int64_t index) const {
    std::string number = std::to_string(index);
    if (static_cast<int>(number.size()) < width_)
      number.insert(0, static_cast<std::size_t>(width_) - number.size(), zeroPad_ ? '0' : ' ');
    return prefix_ + number + suffix_;
  }
  std::string pattern_, prefix_, suffix_;
  bool zeroPad_ = false;
  int width_ = 0;
  std::int64_t every_ = 1, first_ = 0;
};
DDE_NODE(FrameWriter, FrameWriterNode);

}  // namespace
}  // namespace dde::recording
