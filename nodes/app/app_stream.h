// The channel between an embedding program (api/tracker.cpp) and the AppSource and AppSink
// nodes of the graph it runs, as GStreamer's appsrc/appsink: frames go in one at a time, each
// frame's result comes out in frame order. A stream is registered under a name that the
// program writes into both nodes' `stream` parameter before the graph opens.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "framework/packet.h"
#include "nodes/types/adaptation_packets.h"
#include "nodes/types/face_track.h"
#include "nodes/types/video_frame.h"

namespace dde::app {

// What reached the AppSink for one frame: its tracks, or none when no stage produced them.
struct AppResult {
  Timestamp timestamp = 0;
  std::optional<tracking::FaceTracks> tracks;
};

class AppStream {
 public:
  // Results that may wait unread before the AppSink blocks (a program that reads slowly
  // slows the graph down instead of filling memory).
  static constexpr std::size_t kResultQueue = 16;

  // Program side. pushFrame() waits while the previous frame is still unread by the AppSource;
  // false once the stream is finished. endFrames(): no more frames (the AppSource ends).
  bool pushFrame(capture::VideoFrame frame);
  void endFrames();
  // The next result in frame order; nothing once the graph has finished and every result was read.
  std::optional<AppResult> popResult();
  // The graph's run is over (ended, stopped or failed): every wait returns.
  void finish();
  Packet calibration() const;  // the latest Calibrations packet; empty before the first

  // Node side. popFrame() waits for a frame; nothing at the end of the frames.
  std::optional<capture::VideoFrame> popFrame();
  // Waits while kResultQueue results are unread; drops the result once the stream is finished.
  void pushResult(AppResult result);
  void setCalibration(Packet calibration);

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<capture::VideoFrame> frame_;
  bool framesEnded_ = false, finished_ = false;
  std::deque<AppResult> results_;
  Packet calibration_;
};

// Streams by name, for the nodes to find at open().
std::string registerStream(std::shared_ptr<AppStream> stream);  // returns its new, unique name
void unregisterStream(const std::string& name);
std::shared_ptr<AppStream> findStream(const std::string& name);  // null when unknown

}  // namespace dde::app
