// Fault injection: what users' machines do to a run, and what must come out of it. Videos
// whose middle frames are corrupt or whose end is cut off, a camera that stops delivering
// or is unplugged mid-stream, a recorder whose disk fills or whose folder cannot be written,
// and a node that throws. Expected every time: no crash or hang, a clear message when the
// run cannot go on, tracking resuming where the input allows, and a recording that holds
// every frame finished before the fault as whole JSON lines.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "framework/graph.h"
#include "framework/paths.h"
#include "framework/runtime.h"
#include "framework/testing/node_runner.h"
#include "nodes/types/video_frame.h"
#include "nodes/capture/v4l2_camera.h"
#include "nodes/types/face_track.h"
#include "tests/capture/fake_camera.h"

namespace dde {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed at the end.
class TempFolder {
 public:
  TempFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("dde_fault_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempFolder() { fs::remove_all(path_); }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

fs::path writeGraph(const TempFolder& folder, const std::string& text) {
  const fs::path file = folder / "graph.yaml";
  std::ofstream(file) << text;
  return file;
}

// A moving synthetic picture: frame i is recognisably different from frame i-1.
cv::Mat syntheticFrame(int index, cv::Size size = {160, 120}) {
  cv::Mat image(size, CV_8UC3, cv::Scalar(40, 80, 120));
  cv::circle(image, {20 + (index * 3) % (size.width - 40), size.height / 2}, 15, cv::Scalar(250, 250, 250), -1);
  cv::putText(image, std::to_string(index), {5, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 255));
  return image;
}

// Writes FRAMES through cv::VideoWriter; returns false when this OpenCV cannot encode FOURCC.
bool writeVideo(const fs::path& file, const std::string& fourcc, const std::vector<cv::Mat>& frames, double fps = 25) {
  cv::VideoWriter writer(file.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]),
                         fps, frames.front().size());
  if (!writer.isOpened()) return false;
  for (const auto& frame : frames) writer.write(frame);
  writer.release();
  return fs::file_size(file) > 0;
}

std::vector<cv::Mat> syntheticFrames(int count) {
  std::vector<cv::Mat> frames;
  for (int i = 0; i < count; ++i) frames.push_back(syntheticFrame(i));
  return frames;
}

// Overwrites BYTES bytes at FRACTION of the file with a fixed garbage pattern.
void corruptMiddle(const fs::path& file, double fraction, std::size_t bytes) {
  std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
  io.seekp(static_cast<std::streamoff>(double(fs::file_size(file)) * fraction));
  for (std::size_t i = 0; i < bytes; ++i) io.put(static_cast<char>((i * 151 + 7) & 0xff));
}

struct SourceRun {
  RunResult result;
  std::vector<std::int64_t> indices;  // VideoFrame::index of every frame the sink saw
  std::vector<double> seconds;
};

// Runs `source -> sink` (a Count) with the given source entry and observes the frames.
SourceRun runSource(const TempFolder& folder, const std::string& sourceEntry) {
  const auto graph = writeGraph(folder, "nodes:\n  - " + sourceEntry +
                                            "\n  - {name: sink, type: Count, params: {print: false}}\n"
                                            "edges:\n  - source.FRAME -> sink.IN\n");
  const GraphLoadResult loaded = loadGraph(graph);
  EXPECT_TRUE(loaded.ok()) << (loaded.errors.empty() ? "" : loaded.errors.front().format());
  SourceRun run;
  GraphRunner runner(loaded.graph);
  runner.observeInput("sink", "IN", [&](const Packet& packet) {
    if (packet.empty()) return;
    run.indices.push_back(packet.get<capture::VideoFrame>().index);
    run.seconds.push_back(packet.get<capture::VideoFrame>().seconds);
  });
  run.result = runner.run();
  return run;
}

void expectContiguous(const std::vector<std::int64_t>& indices) {
  for (std::size_t i = 0; i < indices.size(); ++i) ASSERT_EQ(indices[i], static_cast<std::int64_t>(i));
}

// --- Videos -------------------------------------------------------------------------------

TEST(CorruptVideo, MjpegWithCorruptMiddleFramesPlaysThroughToTheEnd) {
  TempFolder folder;
  const fs::path video = folder / "clip.avi";
  ASSERT_TRUE(writeVideo(video, "MJPG", syntheticFrames(60)));
  corruptMiddle(video, 0.5, 3000);  // about one 160x120 JPEG frame's worth
  const SourceRun run = runSource(folder, "{name: source, type: VideoFile, params: {path: \"" + video.string() + "\"}}");
  ASSERT_TRUE(run.result.ok) << run.result.error;
  expectContiguous(run.indices);
  // Every frame but the damaged one or two comes out, and the stream goes on past them.
  EXPECT_GE(run.indices.size(), 57u);
  EXPECT_LE(run.indices.size(), 60u);
  for (std::size_t i = 1; i < run.seconds.size(); ++i) EXPECT_GT(run.seconds[i], run.seconds[i - 1]);
  EXPECT_GT(run.seconds.back(), 2.2) << "the frames after the corruption must be played (60 frames at 25 fps)";
}

TEST(CorruptVideo, Mp4WithCorruptMiddleFramesPlaysThroughToTheEnd) {
  TempFolder folder;
  const fs::path video = folder / "clip.mp4";
  ASSERT_TRUE(writeVideo(video, "mp4v", syntheticFrames(60)));
  corruptMiddle(video, 0.5, 2000);
  const SourceRun run = runSource(folder, "{name: source, type: VideoFile, params: {path: \"" + video.string() + "\"}}");
  ASSERT_TRUE(run.result.ok) << run.result.error;
  expectContiguous(run.indices);
  EXPECT_GE(run.indices.size(), 50u);
  EXPECT_GT(run.seconds.back(), 2.2) << "the frames after the corruption must be played";
}

TEST(CorruptVideo, TruncatedMjpegEndsTheStreamCleanlyAfterTheFramesItHas) {
  TempFolder folder;
  const fs::path video = folder / "clip.avi";
  ASSERT_TRUE(writeVideo(video, "MJPG", syntheticFrames(60)));
  fs::resize_file(video, fs::file_size(video) / 2);  // a copy cut short, or a recording that crashed
  const SourceRun run = runSource(folder, "{name: source, type: VideoFile, params: {path: \"" + video.string() + "\"}}");
  ASSERT_TRUE(run.result.ok) << run.result.error;
  expectContiguous(run.indices);
  EXPECT_GE(run.indices.size(), 25u);  // about half the frames survive the cut
  EXPECT_LE(run.indices.size(), 31u);
}

TEST(CorruptVideo, TruncatedMp4WithoutItsIndexIsOneSentenceNamingTheFile) {
  TempFolder folder;
  const fs::path video = folder / "clip.mp4";
  ASSERT_TRUE(writeVideo(video, "mp4v", syntheticFrames(60)));
  fs::resize_file(video, fs::file_size(video) / 2);  // the MP4 index (moov) is written last: gone
  const SourceRun run = runSource(folder, "{name: source, type: VideoFile, params: {path: \"" + video.string() + "\"}}");
  ASSERT_FALSE(run.result.ok);
  EXPECT_EQ(run.result.error, "node 'source' (VideoFile) failed in open: video file " + video.string() +
                                  " cannot be decoded (not a video, or a codec FFmpeg lacks)");
  EXPECT_TRUE(run.indices.empty());
}

TEST(CorruptVideo, GarbageInsteadOfAVideoIsOneSentence) {
  TempFolder folder;
  const fs::path video = folder / "clip.mp4";
  std::ofstream(video) << std::string(10000, 'x');
  const SourceRun run = runSource(folder, "{name: source, type: VideoFile, params: {path: \"" + video.string() + "\"}}");
  ASSERT_FALSE(run.result.ok);
  EXPECT_NE(run.result.error.find("cannot be decoded"), std::string::npos) << run.result.error;
}

// --- Cameras ------------------------------------------------------------------------------

std::vector<std::uint8_t> yuyvFrame(int width, int height, int index) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(2 * width * height));
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i % 2 ? 128 : (index * 10 + i) & 0xff);
  return bytes;
}

// A camera that is unplugged after `unplugAfter` frames, stays away for `goneOpens` attempts
// to reopen it, then comes back with the rest of its frames. Everything runs on the capture
// node's thread; the mutex only keeps the test's reads race-free.
class FlakyCamera final : public capture::V4l2Api {
 public:
  FlakyCamera(int frames, int unplugAfter, int goneOpens) : goneOpens_(goneOpens) {
    for (int i = 0; i < frames; ++i) fake_.recording.push_back(yuyvFrame(fake_.width, fake_.height, i));
    fake_.unplugAfterFrames = unplugAfter;
  }
  int open(const char* path, int flags) override {
    std::lock_guard lock(mutex_);
    ++opens_;
    if (fake_.unplugAfterFrames >= 0 && fake_.delivered >= fake_.unplugAfterFrames) {
      if (failedOpens_++ < goneOpens_) {
        errno = ENOENT;
        return -1;
      }
      fake_.unplugAfterFrames = -1;  // plugged back in
    }
    return fake_.open(path, flags);
  }
  int close(int fd) override { std::lock_guard lock(mutex_); return fake_.close(fd); }
  int ioctl(int fd, unsigned long request, void* argument) override {
    std::lock_guard lock(mutex_);
    return fake_.ioctl(fd, request, argument);
  }
  void* mmap(std::size_t length, int fd, long offset) override {
    std::lock_guard lock(mutex_);
    return fake_.mmap(length, fd, offset);
  }
  int munmap(void* address, std::size_t length) override {
    std::lock_guard lock(mutex_);
    return fake_.munmap(address, length);
  }
  int pollReadable(int fd, int timeoutMs) override {
    {
      std::lock_guard lock(mutex_);
      const int ready = fake_.pollReadable(fd, timeoutMs);
      if (ready != 0) return ready;
    }
    // Nothing to deliver: wait as a real poll() would, without holding the lock.
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeoutMs, 20)));
    return 0;
  }
  int opens() {
    std::lock_guard lock(mutex_);
    return opens_;
  }
  int mappedBuffers() {
    std::lock_guard lock(mutex_);
    return fake_.mappedBuffers;
  }

 private:
  std::mutex mutex_;
  capture::testing::FakeCamera fake_;
  int goneOpens_ = 0, failedOpens_ = 0, opens_ = 0;
};

// Installs API as the kernel of every V4L2Capture node for one test.
class CameraOverride {
 public:
  explicit CameraOverride(std::shared_ptr<capture::V4l2Api> api) { capture::setCaptureNodeV4l2Api(std::move(api)); }
  ~CameraOverride() { capture::setCaptureNodeV4l2Api(nullptr); }
};

TEST(FlakyCamera, UnpluggedMidStreamTheCaptureResumesWhenItIsBack) {
  TempFolder folder;
  auto camera = std::make_shared<FlakyCamera>(10, 4, 2);
  CameraOverride installed(camera);
  const SourceRun run = runSource(
      folder, "{name: source, type: V4L2Capture, params: {width: 64, height: 48, max_frames: 10, reconnect_ms: 20}}");
  ASSERT_TRUE(run.result.ok) << run.result.error;
  // Four frames, the unplug, two failed reopen attempts, the six frames after the replug.
  expectContiguous(run.indices);
  EXPECT_EQ(run.indices.size(), 10u);
  EXPECT_EQ(camera->opens(), 1 + 2 + 1);
  EXPECT_EQ(camera->mappedBuffers(), 0) << "every mapping released at close";
}

TEST(FlakyCamera, UnpluggedWithReconnectOffTheRunEndsWithTheDeviceNamed) {
  TempFolder folder;
  auto camera = std::make_shared<FlakyCamera>(10, 4, 1000);
  CameraOverride installed(camera);
  const SourceRun run = runSource(
      folder, "{name: source, type: V4L2Capture, params: {width: 64, height: 48, reconnect_ms: 0}}");
  ASSERT_FALSE(run.result.ok);
  EXPECT_EQ(run.result.error,
            "node 'source' (V4L2Capture) failed in process: camera /dev/video0 stopped delivering frames: No such device");
  expectContiguous(run.indices);
  EXPECT_EQ(run.indices.size(), 4u) << "the frames before the unplug reach the sink";
}

TEST(StalledSource, ACameraThatStopsDeliveringStillStopsPromptlyOnRequest) {
  TempFolder folder;
  auto camera = std::make_shared<FlakyCamera>(5, -1, 0);  // five frames, then silence
  CameraOverride installed(camera);
  const auto graph = writeGraph(folder,
                                "nodes:\n  - {name: source, type: V4L2Capture, params: {width: 64, height: 48}}\n"
                                "  - {name: sink, type: Count, params: {print: false}}\n"
                                "edges:\n  - source.FRAME -> sink.IN\n");
  const GraphLoadResult loaded = loadGraph(graph);
  ASSERT_TRUE(loaded.ok());
  GraphRunner runner(loaded.graph);
  std::atomic<int> seen{0};
  runner.observeInput("sink", "IN", [&](const Packet& packet) { seen += packet.empty() ? 0 : 1; });
  std::thread stopper([&] {
    while (seen.load() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the stall
    runner.requestStop();
  });
  const auto begin = std::chrono::steady_clock::now();
  const RunResult result = runner.run();
  stopper.join();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  EXPECT_TRUE(result.ok) << result.error;
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(seen.load(), 5);
  // The capture node waits at most 250 ms per call (capture_nodes.cpp), so a stop lands
  // within about that after the 300 ms stall; 3 s leaves room for a loaded machine.
  EXPECT_LT(seconds, 3.0);
}

// --- Recorders ----------------------------------------------------------------------------

tracking::FaceTracks trackedFrame(std::int64_t frame) {
  tracking::FaceTracks tracks;
  tracks.frame = frame;
  tracks.seconds = double(frame) / 25;
  tracking::FaceTrack face;
  for (int k = 0; k < tracking::kLandmarkCount; ++k) face.landmarks.row(k) << 100 + k + 0.125 * double(frame), 50 + 0.5 * k;
  face.focal = 600;
  tracks.faces.push_back(face);
  return tracks;
}

// Every line of FILE parsed as JSON (JSON is YAML); returns the "frame" fields.
std::vector<std::int64_t> recordedFrames(const fs::path& file) {
  std::vector<std::int64_t> frames;
  std::ifstream in(file);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(content.empty() || content.back() == '\n') << "the file ends in the middle of a line";
  std::istringstream lines(content);
  for (std::string line; std::getline(lines, line);) {
    YAML::Node frame;
    EXPECT_NO_THROW(frame = YAML::Load(line)) << line;
    EXPECT_EQ(frame["faces"].size(), 1u);
    frames.push_back(frame["frame"].as<std::int64_t>());
  }
  return frames;
}

// The file size limit (RLIMIT_FSIZE) stands in for a disk that fills up mid-run: write(2)
// writes what fits, then fails with EFBIG as it would with ENOSPC. SIGXFSZ is ignored so the
// failure is an error return, not a signal. Restored at the end of the scope.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    getrlimit(RLIMIT_FSIZE, &saved_);
    previousHandler_ = std::signal(SIGXFSZ, SIG_IGN);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    setrlimit(RLIMIT_FSIZE, &saved_);
    std::signal(SIGXFSZ, previousHandler_);
  }

 private:
  rlimit saved_{};
  void (*previousHandler_)(int) = nullptr;
};

TEST(FullDisk, JsonlRecorderKeepsEveryWholeLineWrittenBeforeTheDiskFilled) {
  TempFolder folder;
  const fs::path file = folder / "tracks.jsonl";
  testing::NodeRunner recorder("JsonlRecorder", {{"path", file.string()}}, "record");
  for (int i = 0; i < 200; ++i) recorder.push("TRACKS", trackedFrame(i), i * 40000);
  std::string message;
  {
    FileSizeLimit limit(64 * 1024);  // a few dozen lines of ~2.5 kB
    try {
      recorder.run();
    } catch (const std::runtime_error& error) {
      message = error.what();
    }
  }
  const std::vector<std::int64_t> frames = recordedFrames(file);
  ASSERT_GT(frames.size(), 10u);
  ASSERT_LT(frames.size(), 200u);
  expectContiguous(frames);
  EXPECT_EQ(message, "cannot write recording " + file.string() + " after " + std::to_string(frames.size()) +
                         " frames: File too large (the frames before are kept)");
}

TEST(FullDisk, JsonlRecorderOnDevFullStopsTheRunWithTheReason) {
  TempFolder folder;
  testing::NodeRunner recorder("JsonlRecorder", {{"path", "/dev/full"}}, "record");
  recorder.push("TRACKS", trackedFrame(0), 0);
  try {
    recorder.run();
    FAIL() << "writing to /dev/full must fail";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(),
                 "cannot write recording /dev/full after 0 frames: No space left on device (the frames before are kept)");
  }
}

TEST(FullDisk, CsvRecorderKeepsWholeRowsWhenTheDiskFills) {
  TempFolder folder;
  const fs::path file = folder / "take.csv";
  testing::NodeRunner recorder("CsvRecorder", {{"path", file.string()}}, "csv");
  for (int i = 0; i < 2000; ++i) recorder.push("TRACKS", trackedFrame(i), i * 40000);
  std::string message;
  {
    FileSizeLimit limit(32 * 1024);
    try {
      recorder.run();
    } catch (const std::runtime_error& error) {
      message = error.what();
    }
  }
  std::ifstream in(file);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_FALSE(content.empty());
  EXPECT_EQ(content.back(), '\n') << "no half row at the end";
  EXPECT_LE(content.size(), 32u * 1024u);
  EXPECT_NE(message.find("cannot write CSV " + file.string() + " after "), std::string::npos) << message;
  EXPECT_NE(message.find("File too large"), std::string::npos) << message;
}

TEST(UnwritablePath, JsonlRecorderFailsAtOpenNamingTheFileAndTheReason) {
  TempFolder folder;
  std::ofstream(folder / "a_file") << "x";
  const fs::path file = folder / "a_file" / "tracks.jsonl";  // under a file: no folder can be made
  testing::NodeRunner recorder("JsonlRecorder", {{"path", file.string()}}, "record");
  try {
    recorder.run();
    FAIL() << "an unwritable path must fail";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), "cannot create recording " + file.string() + ": Not a directory");
  }
}

// --- Hand-edited graphs -------------------------------------------------------------------

// A device named where a subgraph file belongs used to be read forever (/dev/zero never ends).
TEST(HandEditedGraph, IncludingADeviceIsAnErrorNotAHang) {
  TempFolder folder;
  const auto graph = writeGraph(folder, "nodes:\n  - {name: source, type: Counter}\n  - {name: sub, include: /dev/zero}\n");
  const auto begin = std::chrono::steady_clock::now();
  const GraphLoadResult loaded = loadGraph(graph);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count(), 10.0);
  ASSERT_EQ(loaded.errors.size(), 1u);
  EXPECT_EQ(loaded.errors[0].format(),
            graph.string() + ":3:26: cannot read included graph '/dev/zero': it is larger than 16 MB, not a graph");
}

// --- A node that throws --------------------------------------------------------------------

// Frames finished by every node before the failing one must still reach the sink: the run
// stops, but what was already computed is not thrown away.
TEST(ThrowingNode, FramesBeforeTheFailureStillReachTheRecorder) {
  TempFolder folder;
  const auto graph = writeGraph(folder,
                                "max_in_flight: 4\n"
                                "nodes:\n  - {name: source, type: Counter, params: {count: 100}}\n"
                                "  - {name: broken, type: FailAfter, params: {after: 20}}\n"
                                "  - {name: slow, type: Sleep, concurrency: 1, params: {delay_ms: 5}}\n"
                                "  - {name: sink, type: Count, params: {print: false}}\n"
                                "edges:\n  - source.OUT -> broken.IN\n  - broken.OUT -> slow.IN\n  - slow.OUT -> sink.IN\n");
  const GraphLoadResult loaded = loadGraph(graph);
  ASSERT_TRUE(loaded.ok()) << loaded.errors.front().format();
  GraphRunner runner(loaded.graph);
  std::vector<std::int64_t> seen;
  runner.observeInput("sink", "IN", [&](const Packet& packet) {
    if (!packet.empty()) seen.push_back(packet.get<std::int64_t>());
  });
  const RunResult result = runner.run();
  ASSERT_FALSE(result.ok);
  EXPECT_EQ(result.error, "node 'broken' (FailAfter) failed in process: failing on purpose after 20 packets");
  expectContiguous(seen);
  EXPECT_EQ(seen.size(), 20u) << "every frame the failing node passed on is recorded";
}

}  // namespace
}  // namespace dde
