// AppSource and AppSink: a graph's ends when a program runs it through the embedding API
// (include/dde/tracker.h). The program names its stream (app_stream.h) in both nodes'
// `stream` parameter; under `dde run` the parameter is empty.
#include <cmath>

#include "framework/node.h"
#include "nodes/app/app_stream.h"

namespace dde::app {

namespace {

std::shared_ptr<AppStream> openStream(const NodeParams& params, bool required) {
  const std::string name = params.get<std::string>("stream");
  if (name.empty()) {
    if (!required) return nullptr;
    throw std::runtime_error("takes its frames from a program through the embedding API (include/dde/tracker.h, "
                             "the Python module dde); to run this graph with dde run, put a capture node such as "
                             "VideoFile in its place");
  }
  auto stream = findStream(name);
  if (!stream) throw std::runtime_error("no embedding stream named '" + name + "' is open");
  return stream;
}

// The frames a program hands to Tracker::track(), in the order it hands them.
//   YAML: - {name: source, type: AppSource}
class AppSourceNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("the frames a program hands in through the embedding API (Tracker::track)")
        .output<capture::VideoFrame>("FRAME", "the program's frames, as BGR with their gray levels")
        .param<std::string>("stream", "", "set by the embedding API; empty under dde run, where this node cannot run");
  }
  void open(const NodeParams& params) override { stream_ = openStream(params, true); }
  void process(ProcessContext& ctx) override {
    std::optional<capture::VideoFrame> frame = stream_->popFrame();
    if (!frame) return ctx.endOfStream();
    ctx.setTimestamp(static_cast<Timestamp>(std::llround(frame->seconds * 1e6)));
    ctx.emit("FRAME", std::move(*frame));
  }

 private:
  std::shared_ptr<AppStream> stream_;
};
DDE_NODE(AppSource, AppSourceNode);

// Hands every frame's tracks back to the program, in frame order, and keeps the latest
// calibration for Tracker::calibration(). Called for every frame, with or without tracks.
//   YAML: - {name: sink, type: AppSink}   edges: smooth.TRACKS -> sink.TRACKS
class AppSinkNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("hands each frame's tracks back to a program through the embedding API")
        .input<tracking::FaceTracks>("TRACKS", "the tracking result the program receives")
        .optionalInput<adaptation::Calibrations>("CALIBRATION", "the latest calibration (a back edge from DemAdaptation)")
        .param<std::string>("stream", "", "set by the embedding API; empty under dde run: results are dropped")
        .everyFrame();
  }
  void open(const NodeParams& params) override { stream_ = openStream(params, false); }
  void process(ProcessContext& ctx) override {
    if (!stream_) return;
    if (ctx.has("CALIBRATION")) stream_->setCalibration(ctx.input("CALIBRATION"));
    AppResult result{ctx.timestamp(), std::nullopt};
    if (ctx.has("TRACKS")) result.tracks = ctx.get<tracking::FaceTracks>("TRACKS");
    stream_->pushResult(std::move(result));
  }

 private:
  std::shared_ptr<AppStream> stream_;
};
DDE_NODE(AppSink, AppSinkNode);

}  // namespace

}  // namespace dde::app
