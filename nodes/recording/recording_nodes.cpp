// Recorders: nodes that write results to disk.
//
//   JsonlRecorder  one JSON object per frame (jsonl.h), one line each.
//   FrameWriter    video frames as image files (for pictures and for debugging a graph).
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "framework/node.h"
#include "nodes/capture/frame.h"
#include "nodes/recording/jsonl.h"

namespace dde::recording {
namespace {

// Writes each frame's line with one write(2) as soon as the frame arrives: once it returns
// the line is the kernel's, so a crash of this program loses at most the frame in hand.
// A failed write (disk full, file gone) stops the run with a message; the lines written
// before stay valid JSON lines.
//   YAML: - {name: record, type: JsonlRecorder, params: {path: out/tracks.jsonl}}
class JsonlRecorderNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("writes every frame's tracking result as one JSON line")
        .input<tracking::FaceTracks>("TRACKS", "the tracked faces of each frame")
        .requiredParam<std::string>("path", "the .jsonl file to write (its folder is created; an existing file is replaced)");
  }
  void open(const NodeParams& params) override {
    path_ = params.get<std::string>("path");
    const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
    std::error_code error;
    if (!parent.empty()) std::filesystem::create_directories(parent, error);
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot create recording " + path_ + ": " + std::strerror(errno));
  }
  void process(ProcessContext& ctx) override {
    std::string line = toJsonLine(ctx.get<tracking::FaceTracks>("TRACKS"));
    line += '\n';
    const char* data = line.data();
    std::size_t left = line.size();
    while (left > 0) {
      const ssize_t written = ::write(fd_, data, left);
      if (written < 0 && errno == EINTR) continue;
      if (written < 0) {
        const int error = errno;
        // Cut a half-written line off so the file stays valid JSON lines.
        if (::ftruncate(fd_, bytes_) != 0) { /* nothing more to save on a failing disk */ }
        throw std::runtime_error("cannot write recording " + path_ + " after " + std::to_string(lines_) +
                                 " frames: " + std::strerror(error) + " (the frames before are kept)");
      }
      data += written;
      left -= static_cast<std::size_t>(written);
    }
    ++lines_;
    bytes_ += static_cast<off_t>(line.size());
  }
  void close() override {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  ~JsonlRecorderNode() override { close(); }

 private:
  std::string path_;
  int fd_ = -1;
  std::int64_t lines_ = 0;
  off_t bytes_ = 0;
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
        .param<std::int64_t>("first", 0, "the first frame index to write");
  }
  void open(const NodeParams& params) override {
    pattern_ = params.get<std::string>("path");
    every_ = params.get<std::int64_t>("every");
    first_ = params.get<std::int64_t>("first");
    if (every_ < 1) throw std::invalid_argument("every must be at least 1, got " + std::to_string(every_));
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
