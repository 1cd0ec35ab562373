// Preview: the frames in a window on screen, e.g. the overlay's, live from a webcam. Closing
// the window or pressing Esc in it ends the run as Ctrl-C does: the source stops, the frames
// in flight finish and every node closes (its recording complete).
//   YAML: - {name: preview, type: Preview}
//         edges: overlay.FRAME -> preview.FRAME
#include <cstdlib>

#include <spdlog/spdlog.h>

#include "framework/node.h"
#include "nodes/types/video_frame.h"
#include "nodes/visualization/preview_window.h"

namespace dde::visualization {
namespace {

class PreviewNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("shows the frames in a window; closing it or Esc ends the run")
        .input<capture::VideoFrame>("FRAME", "the frames to show (e.g. overlay.FRAME)")
        .param<std::string>("title", "dde", "the window's title")
        .param<bool>("stop_on_close", true, "closing the window or pressing Esc in it ends the run");
  }
  void open(const NodeParams& params) override {
    title_ = params.get<std::string>("title");
    stopOnClose_ = params.get<bool>("stop_on_close");
    const char* display = std::getenv("DISPLAY");
    shown_ = display && *display;
    if (!shown_)
      spdlog::warn("Preview {}: $DISPLAY is not set (no screen), so no window is shown; the run goes on",
                   params.nodeName());
  }
  void process(ProcessContext& ctx) override {
    if (!shown_) return;
    PreviewWindows& windows = PreviewWindows::instance();
    const PreviewWindows::State state = windows.state(title_);
    if (state != PreviewWindows::State::Open) {
      if (stopOnClose_) ctx.stopRun(state == PreviewWindows::State::Escaped ? "Esc in the window" : "the window was closed");
      return;
    }
    windows.show(title_, ctx.get<capture::VideoFrame>("FRAME").image);
  }
  void close() override {
    if (shown_) PreviewWindows::instance().close(title_);
    shown_ = false;
  }

 private:
  std::string title_;
  bool stopOnClose_ = true, shown_ = false;
};
DDE_NODE(Preview, PreviewNode);

}  // namespace
}  // namespace dde::visualization
