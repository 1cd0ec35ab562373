// The tracker as a library: the same YAML graphs `dde run` runs, with frames handed in by
// your program and each frame's faces handed back.
//
//   #include <dde/tracker.h>
//
//   dde::Tracker tracker;                      // the main job's tracker (graphs/embedded.yaml)
//   for (;;) {
//     cv::Mat bgr = ...;                       // any 8-bit BGR, BGRA or gray pixels
//     dde::TrackedFrame result = tracker.track({bgr.data, bgr.cols, bgr.rows, bgr.channels(), bgr.step}, seconds);
//     for (const dde::Face& face : result.faces)
//       std::printf("face %d jawOpen %.2f\n", face.id, face.blendshape("jawOpen"));
//   }
//
// How it works: the graph's AppSource node emits the frames track() receives, its AppSink
// node hands back what reaches it; every node in between (recorders, a VMC sender, the
// asynchronous adaptation) runs exactly as under `dde run`. A graph with its own source (a
// VideoFile, a camera) runs on its own instead and next() returns its results one by one;
// TrackerOptions::video turns the AppSource into a VideoFile reading that file.
//
// Threads and lifetime: a Tracker runs its graph on threads of its own (oneTBB's, and one per
// asynchronous node) from construction to close(). Its methods are not to be called from two
// threads at once; distinct Trackers are independent and may run side by side. Results are
// plain values: they stay valid after the Tracker is gone. close() (or the destructor) ends
// the stream: frames in flight finish, recorders write their last lines, every node closes.
// The nodes log to stderr (spdlog), unless the program set spdlog's default logger itself.
// The header depends on nothing but the C++ standard library.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dde {

inline constexpr int kLandmarkCount = 68;    // the 300-W / iBUG points, 0-based
inline constexpr int kBlendshapeCount = 52;  // ARKit's, in the order of blendshapeNames()

// The 52 ARKit blendshape names in Face::blendshapes order, Apple's: "eyeBlinkLeft",
// "eyeLookDownLeft", ..., "tongueOut".
const std::vector<std::string>& blendshapeNames();
// The index of NAME in blendshapeNames(), or -1.
int blendshapeIndex(std::string_view name);

// What went wrong, as an exception: a one-sentence message naming the file, node, key or
// argument and what was expected, and a code (the C API's error codes, dde_c.h).
class Error : public std::runtime_error {
 public:
  enum class Code {
    InvalidArgument = 1,  // a bad image, time, option or name
    Graph = 2,            // the graph file cannot be read or is not valid (every mistake listed)
    Run = 3,              // a node failed while running; the tracker is closed
    Closed = 4,           // the tracker was closed
    Usage = 5,            // track() on a graph without an AppSource, next() on one with it
  };
  Error(Code code, const std::string& message) : std::runtime_error(message), code_(code) {}
  Code code() const noexcept { return code_; }

 private:
  Code code_;
};

// Pixels the caller owns, read during track() only (the tracker keeps its own copy).
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0;
  int channels = 3;         // 3: BGR, 4: BGRA (alpha ignored), 1: gray
  std::size_t stride = 0;   // bytes from one row to the next; 0: width * channels
};

struct Point {
  float x = 0, y = 0;  // image pixels
};

struct Eye {
  bool found = false;             // false: no pupil located (a closed eye, a face too small)
  Point pupil;                    // image pixels
  double yaw = 0, pitch = 0;      // radians in the head's frame: > 0 towards the subject's left, up
  std::optional<double> opening;  // lid distance over corner distance (~0.3 open, ~0.05 shut)
};

struct Face {
  int id = 0;                  // stable while the same person stays tracked
  std::uint64_t user = 0;      // whose identity: changes when a new user is detected
  std::array<Point, kLandmarkCount> landmarks{};
  std::array<double, 4> rotation{1, 0, 0, 0};  // unit quaternion (w, x, y, z), model -> camera
  std::array<double, 3> translation{};         // centimetres, camera space
  double focal = 0;                            // the camera's focal length, pixels
  std::array<float, kBlendshapeCount> blendshapes{};  // in [0, 1], blendshapeNames() order
  double confidence = 0;       // P(face) of the tracked crop, in [0, 1]
  Eye leftEye, rightEye;       // the subject's left (landmarks 42-47) and right (36-41) eye
  bool keyframe = false;       // chosen as a representative frame for adaptation

  // The weight of the blendshape NAME; throws Error(InvalidArgument) for an unknown name.
  float blendshape(std::string_view name) const;
};

struct TrackedFrame {
  std::int64_t index = 0;   // 0, 1, 2, ... in the order the frames entered
  double seconds = 0;       // the frame's time
  std::vector<Face> faces;  // empty when no face is tracked
};

// What adaptation has learnt so far (paper §5): the camera's focal length and, per user, the
// identity coefficients of the face model.
struct UserCalibration {
  int track = 0;                 // Face::id
  std::uint64_t user = 0;        // Face::user
  std::vector<double> identity;  // the face model's identity coefficients
  int steps = 0;                 // adaptation steps behind it (0: the initial guess)
  int keyframes = 0;             // representative frames it was learnt from
};
struct Calibration {
  double focal = 0;      // pixels; 0: not estimated yet
  int focalSteps = 0;    // adaptation steps behind it
  std::vector<UserCalibration> users;
};

struct TrackerOptions {
  // A YAML graph file with one AppSink (and an AppSource, unless it has its own source).
  // Relative paths are looked up in the working folder, then in the installed share/dde.
  // Empty: graphs/embedded.yaml, the main job's tracker.
  std::string graph;
  // Overrides, as `dde run --set`: "node.param=value" or a graph key ("feedback_delay=4").
  std::vector<std::string> params;
  // Non-empty: the graph's AppSource becomes a VideoFile reading this file (use next()).
  std::string video;
};

class Tracker {
 public:
  // Loads and validates the graph, opens its nodes (models load here) and starts it.
  // Throws Error(Graph) listing every mistake, Error(Run) when a node cannot open.
  explicit Tracker(const TrackerOptions& options = {});
  ~Tracker();
  Tracker(Tracker&&) noexcept;
  Tracker& operator=(Tracker&&) noexcept;

  // Tracks one frame and returns its result once every node has seen it. SECONDS must
  // increase from call to call. Throws Error(InvalidArgument) for a bad image or time,
  // Error(Usage) when the graph has no AppSource, Error(Run) when a node failed.
  TrackedFrame track(const ImageView& image, double seconds);

  // The next result of a graph with its own source; nothing once the source has ended.
  // Throws Error(Usage) when the graph takes frames from track(), Error(Run) when a node failed.
  std::optional<TrackedFrame> next();

  // The latest calibration that reached the AppSink's CALIBRATION input (empty without one);
  // still readable after close().
  Calibration calibration() const;

  // Whether frames come from track() (the graph has an AppSource).
  bool takesFrames() const;
  // Frames per second the graph ran at so far (frames over wall time since it started).
  double framesPerSecond() const;

  // Ends the stream and waits for the graph to finish. Idempotent; throws Error(Run) when a
  // node failed on the way (once). After it track() and next() throw Error(Closed).
  void close();
  bool closed() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// Runs a graph to the end of its own source, as `dde run GRAPH --set ...` does (without the
// progress line). Throws Error(Graph) or Error(Run).
struct RunSummary {
  std::int64_t frames = 0;
  double seconds = 0;
  bool stopped = false;  // a node (a closed preview window) ended it early
};
RunSummary runGraph(const std::string& graph, const std::vector<std::string>& params = {});

}  // namespace dde
