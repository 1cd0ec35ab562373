// Recorders: nodes that write the tracking result to disk.
//
//   JsonlRecorder  one JSON object per frame (jsonl.h), one line each.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "framework/node.h"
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

}  // namespace
}  // namespace dde::recording
