// The C++ embedding API (include/dde/tracker.h) over the framework: a Tracker loads a graph,
// connects its AppSource and AppSink to an AppStream (nodes/app/app_stream.h) and runs it on
// a thread of its own with GraphRunner, exactly as `dde run` would.
#include "dde/tracker.h"

#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "framework/graph.h"
#include "framework/runtime.h"
#include "nodes/app/app_stream.h"
#include "nodes/face_model/arkit.h"

namespace dde {

static_assert(kBlendshapeCount == face::kArkitCount);
static_assert(kLandmarkCount == tracking::kLandmarkCount);

const std::vector<std::string>& blendshapeNames() {
  static const std::vector<std::string> names(face::arkitNames().begin(), face::arkitNames().end());
  return names;
}

int blendshapeIndex(std::string_view name) { return face::arkitIndex(name); }

float Face::blendshape(std::string_view name) const {
  const int index = blendshapeIndex(name);
  if (index < 0)
    throw Error(Error::Code::InvalidArgument,
                "unknown blendshape '" + std::string(name) + "': expected an ARKit name such as jawOpen (dde::blendshapeNames())");
  return blendshapes[index];
}

namespace {

using Clock = std::chrono::steady_clock;

Error graphError(const std::string& file, const std::vector<Diagnostic>& errors) {
  std::string message = "graph " + file + " cannot be run:";
  for (const auto& error : errors) message += "\n  " + error.format();
  return Error(Error::Code::Graph, message);
}

// The graph FILE with OVERRIDES, every mistake reported at once.
GraphSpec load(const std::string& file, const std::vector<std::string>& overrides) {
  GraphLoadResult loaded = loadGraph(file, overrides);
  if (!loaded.ok()) throw graphError(file, loaded.errors);
  return std::move(loaded.graph);
}

std::vector<int> nodesOfType(const GraphSpec& graph, std::string_view type) {
  std::vector<int> found;
  for (std::size_t i = 0; i < graph.nodes.size(); ++i)
    if (graph.nodes[i].type->name == type) found.push_back(static_cast<int>(i));
  return found;
}

NodeParams withParam(const NodeSpec& node, const std::string& key, ParamValue value) {
  auto values = node.params.values();
  values[key] = std::move(value);
  return NodeParams(node.name, node.type->name, std::move(values));
}

// Turns the AppSource NODE into a VideoFile reading VIDEO, with the OVERRIDES that name it
// ("source.max_frames=20"), checked against VideoFile's parameters.
void makeVideoSource(NodeSpec& node, const std::string& video, const std::vector<std::string>& overrides,
                     const std::string& file) {
  const NodeRegistry::Entry* videoFile = NodeRegistry::instance().find("VideoFile");
  std::map<std::string, ParamValue> values;
  for (const auto& spec : videoFile->contract.params())
    if (spec.defaultValue) values[spec.name] = *spec.defaultValue;
  values["path"] = video;
  std::vector<Diagnostic> errors;
  for (const auto& text : overrides) {
    const auto equals = text.find('=');
    const std::string key = text.substr(node.name.size() + 1, equals - node.name.size() - 1);
    const ParamSpec* spec = videoFile->contract.findParam(key);
    const SourceLocation where{"--set " + text};
    if (!spec) {
      errors.push_back({where, "VideoFile (the video source) has no parameter '" + key + "'"});
      continue;
    }
    std::string expected;
    auto value = parseParamValue(text.substr(equals + 1), spec->type, &expected);
    if (!value) {
      errors.push_back({where, "'" + key + "' expects " + expected});
    } else if (auto violation = spec->violation(*value)) {
      errors.push_back({where, "'" + key + "' " + *violation});
    } else {
      values[key] = *value;
    }
  }
  if (!errors.empty()) throw graphError(file, errors);
  node.type = videoFile;
  node.params = NodeParams(node.name, videoFile->name, std::move(values));
}

Face toFace(const tracking::FaceTrack& track) {
  Face face;
  face.id = track.id;
  face.user = track.user;
  for (int k = 0; k < kLandmarkCount; ++k)
    face.landmarks[k] = {static_cast<float>(track.landmarks(k, 0)), static_cast<float>(track.landmarks(k, 1))};
  face.rotation = {track.rotation.w(), track.rotation.x(), track.rotation.y(), track.rotation.z()};
  face.translation = {track.translation.x(), track.translation.y(), track.translation.z()};
  face.focal = track.focal;
  for (int k = 0; k < kBlendshapeCount; ++k) face.blendshapes[k] = static_cast<float>(track.blendshapes[k]);
  face.confidence = track.confidence;
  auto toEye = [](const tracking::EyeGaze& gaze) {
    return Eye{gaze.found, {static_cast<float>(gaze.pupil.x()), static_cast<float>(gaze.pupil.y())}, gaze.yaw, gaze.pitch,
               gaze.opening};
  };
  face.leftEye = toEye(track.leftEye);
  face.rightEye = toEye(track.rightEye);
  face.keyframe = track.keyframe;
  return face;
}

TrackedFrame toFrame(const app::AppResult& result, std::int64_t index) {
  TrackedFrame frame;
  if (!result.tracks) {
    frame.index = index;
    frame.seconds = static_cast<double>(result.timestamp) / 1e6;
    return frame;
  }
  frame.index = result.tracks->frame;
  frame.seconds = result.tracks->seconds;
  frame.faces.reserve(result.tracks->faces.size());
  for (const auto& track : result.tracks->faces) frame.faces.push_back(toFace(track));
  return frame;
}

// The caller's pixels as the 8-bit BGR frame every node reads (a copy: asynchronous nodes
// may read a frame after track() has returned).
cv::Mat toBgr(const ImageView& image) {
  auto invalid = [](const std::string& what) { return Error(Error::Code::InvalidArgument, "track(): " + what); };
  if (!image.data) throw invalid("the image has no pixels (data is null)");
  if (image.width <= 0 || image.height <= 0)
    throw invalid("expected an image of at least 1x1 pixels, got " + std::to_string(image.width) + "x" +
                  std::to_string(image.height));
  if (image.channels != 1 && image.channels != 3 && image.channels != 4)
    throw invalid("expected 1 (gray), 3 (BGR) or 4 (BGRA) channels, got " + std::to_string(image.channels));
  const std::size_t row = static_cast<std::size_t>(image.width) * image.channels;
  const std::size_t stride = image.stride == 0 ? row : image.stride;
  if (stride < row)
    throw invalid("the row stride of " + std::to_string(stride) + " bytes is shorter than a row of " +
                  std::to_string(image.width) + " pixels x " + std::to_string(image.channels) + " channels");
  const cv::Mat view(image.height, image.width, CV_8UC(image.channels), const_cast<std::uint8_t*>(image.data), stride);
  cv::Mat bgr;
  if (image.channels == 3) bgr = view.clone();
  else cv::cvtColor(view, bgr, image.channels == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
  return bgr;
}

// The nodes' log lines (spdlog) go to stderr, leaving the program's stdout to the program;
// a program that installed a default logger of its own keeps it.
void logToStderr() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (spdlog::default_logger()->name().empty()) spdlog::set_default_logger(spdlog::stderr_color_mt("dde"));
  });
}

}  // namespace

class Tracker::Impl {
 public:
  explicit Impl(const TrackerOptions& options) {
    logToStderr();
    const std::string file = options.graph.empty() ? "graphs/embedded.yaml" : options.graph;
    // Loaded once plain to find the AppSource, whose overrides a video source takes instead.
    graph_ = load(file, {});
    const std::vector<int> sources = nodesOfType(graph_, "AppSource");
    const std::vector<int> sinks = nodesOfType(graph_, "AppSink");
    if (sinks.size() != 1)
      throw Error(Error::Code::Graph, "graph " + file + " has " + std::to_string(sinks.size()) +
                                          " AppSink nodes: the results leave through exactly one (see graphs/embedded.yaml)");
    if (!options.video.empty() && sources.empty())
      throw Error(Error::Code::Graph, "graph " + file + " has no AppSource node for the video to replace");
    std::vector<std::string> graphOverrides, sourceOverrides;
    const std::string sourcePrefix = sources.empty() ? "" : graph_.nodes[sources[0]].name + ".";
    for (const auto& text : options.params) {
      const bool forVideo = !options.video.empty() && text.starts_with(sourcePrefix) && text.find('=') != std::string::npos;
      (forVideo ? sourceOverrides : graphOverrides).push_back(text);
    }
    graph_ = load(file, graphOverrides);

    stream_ = std::make_shared<app::AppStream>();
    streamName_ = app::registerStream(stream_);
    NodeSpec& sink = graph_.nodes[nodesOfType(graph_, "AppSink")[0]];
    sink.params = withParam(sink, "stream", streamName_);
    if (!sources.empty()) {
      NodeSpec& source = graph_.nodes[nodesOfType(graph_, "AppSource")[0]];
      if (options.video.empty()) {
        source.params = withParam(source, "stream", streamName_);
        takesFrames_ = true;
      } else {
        makeVideoSource(source, options.video, sourceOverrides, file);
      }
    }

    runner_ = std::make_unique<GraphRunner>(graph_);
    started_ = Clock::now();
    thread_ = std::thread([this] {
      result_ = runner_->run();
      stream_->finish();
    });
    if (!runner_->waitUntilOpen()) {  // a node could not open: the run ends at once
      thread_.join();
      ended_ = true;
      app::unregisterStream(streamName_);
      throw Error(Error::Code::Run, result_.error);
    }
  }

  ~Impl() {
    try {
      close();
    } catch (const Error&) {
      // The destructor has no one to tell; close() reports a failed run to callers that ask.
    }
  }

  TrackedFrame track(const ImageView& image, double seconds) {
    requireOpen();
    if (!takesFrames_)
      throw Error(Error::Code::Usage, "track(): graph " + graph_.file.string() +
                                          " has no AppSource (its frames come from its own source): read its results with next()");
    if (!std::isfinite(seconds)) throw Error(Error::Code::InvalidArgument, "track(): the time must be a finite number of seconds");
    const auto timestamp = static_cast<Timestamp>(std::llround(seconds * 1e6));
    if (nextIndex_ > 0 && timestamp <= lastTimestamp_)
      throw Error(Error::Code::InvalidArgument, "track(): the time must increase from frame to frame (by 1 microsecond at least): got " +
                                                    std::to_string(seconds) + " s after " + std::to_string(lastSeconds_) + " s");
    capture::VideoFrame frame{toBgr(image), nextIndex_, seconds};
    if (ended_ || !stream_->pushFrame(std::move(frame).withGray())) runOver();
    lastTimestamp_ = timestamp;
    lastSeconds_ = seconds;
    std::optional<app::AppResult> result = stream_->popResult();
    if (!result) runOver();
    return toFrame(*result, nextIndex_++);
  }

  std::optional<TrackedFrame> next() {
    requireOpen();
    if (takesFrames_)
      throw Error(Error::Code::Usage, "next(): graph " + graph_.file.string() +
                                          " takes its frames from track() (it has an AppSource)");
    if (ended_) return std::nullopt;
    std::optional<app::AppResult> result = stream_->popResult();
    if (!result) {
      joinRun();
      return std::nullopt;
    }
    return toFrame(*result, nextIndex_++);
  }

  Calibration calibration() const {
    Calibration out;
    const Packet packet = stream_->calibration();
    if (packet.empty()) return out;
    const auto& calibrations = packet.get<adaptation::Calibrations>();
    out.focal = calibrations.focal;
    out.focalSteps = calibrations.focalSteps;
    for (const auto& user : calibrations.users)
      out.users.push_back({user.track, user.user,
                           std::vector<double>(user.calibration.identity.data(),
                                               user.calibration.identity.data() + user.calibration.identity.size()),
                           user.calibration.steps, static_cast<int>(user.keyframeVectors.size())});
    return out;
  }

  bool takesFrames() const { return takesFrames_; }

  double framesPerSecond() const {
    const double seconds = std::chrono::duration<double>(Clock::now() - started_).count();
    return seconds > 0 && runner_ ? static_cast<double>(runner_->progress().done) / seconds : 0.0;
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    if (!ended_ && takesFrames_) {
      stream_->endFrames();
    } else if (!ended_) {
      runner_->requestStop();
      stream_->finish();
    }
    joinRun();
  }

  bool closed() const { return closed_; }

 private:
  void requireOpen() const {
    if (closed_) throw Error(Error::Code::Closed, "the tracker is closed");
  }

  // Waits for the run to end; throws a node's failure (once) and closes the tracker then.
  void joinRun() {
    if (thread_.joinable()) thread_.join();
    if (!ended_) {
      ended_ = true;
      app::unregisterStream(streamName_);
    }
    if (!result_.ok && !reported_) {
      reported_ = true;
      closed_ = true;
      throw Error(Error::Code::Run, result_.error);
    }
  }

  // track() found the run over: a node failed (Run) or stopped it (Closed).
  [[noreturn]] void runOver() {
    joinRun();
    closed_ = true;
    throw Error(Error::Code::Closed, result_.stopped && !result_.stopReason.empty()
                                         ? "the graph stopped: " + result_.stopReason
                                         : std::string("the graph's run has ended"));
  }

  GraphSpec graph_;
  std::shared_ptr<app::AppStream> stream_;
  std::string streamName_;
  std::unique_ptr<GraphRunner> runner_;
  std::thread thread_;
  RunResult result_;
  Clock::time_point started_;
  bool takesFrames_ = false;
  bool ended_ = false;     // the run is over and the thread joined
  bool closed_ = false;    // close() was called, or the run failed or stopped under track()
  bool reported_ = false;  // the run's failure was thrown
  std::int64_t nextIndex_ = 0;
  Timestamp lastTimestamp_ = 0;
  double lastSeconds_ = 0;
};

Tracker::Tracker(const TrackerOptions& options) : impl_(std::make_unique<Impl>(options)) {}
Tracker::~Tracker() = default;
Tracker::Tracker(Tracker&&) noexcept = default;
Tracker& Tracker::operator=(Tracker&&) noexcept = default;

namespace {
template <class Impl>
Impl& live(const std::unique_ptr<Impl>& impl) {
  if (!impl) throw Error(Error::Code::Closed, "the tracker was moved from");
  return *impl;
}
}  // namespace

TrackedFrame Tracker::track(const ImageView& image, double seconds) { return live(impl_).track(image, seconds); }
std::optional<TrackedFrame> Tracker::next() { return live(impl_).next(); }
Calibration Tracker::calibration() const { return live(impl_).calibration(); }
bool Tracker::takesFrames() const { return live(impl_).takesFrames(); }
double Tracker::framesPerSecond() const { return live(impl_).framesPerSecond(); }
void Tracker::close() {
  if (impl_) impl_->close();
}
bool Tracker::closed() const { return !impl_ || impl_->closed(); }

RunSummary runGraph(const std::string& graph, const std::vector<std::string>& params) {
  logToStderr();
  const GraphSpec spec = load(graph, params);
  GraphRunner runner(spec);
  const RunResult result = runner.run();
  if (!result.ok) throw Error(Error::Code::Run, result.error);
  return {result.frames, result.seconds, result.stopped};
}

}  // namespace dde
