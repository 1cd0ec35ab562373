#include "nodes/app/app_stream.h"

#include <atomic>
#include <map>

namespace dde::app {

bool AppStream::pushFrame(capture::VideoFrame frame) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !frame_ || finished_; });
  if (finished_ || framesEnded_) return false;
  frame_ = std::move(frame);
  changed_.notify_all();
  return true;
}

void AppStream::endFrames() {
  std::lock_guard lock(mutex_);
  framesEnded_ = true;
  changed_.notify_all();
}

std::optional<AppResult> AppStream::popResult() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !results_.empty() || finished_; });
  if (results_.empty()) return std::nullopt;
  AppResult result = std::move(results_.front());
  results_.pop_front();
  changed_.notify_all();
  return result;
}

void AppStream::finish() {
  std::lock_guard lock(mutex_);
  finished_ = true;
  changed_.notify_all();
}

Packet AppStream::calibration() const {
  std::lock_guard lock(mutex_);
  return calibration_;
}

std::optional<capture::VideoFrame> AppStream::popFrame() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return frame_ || framesEnded_ || finished_; });
  if (!frame_) return std::nullopt;
  std::optional<capture::VideoFrame> frame = std::move(frame_);
  frame_.reset();
  changed_.notify_all();
  return frame;
}

void AppStream::pushResult(AppResult result) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return results_.size() < kResultQueue || finished_; });
  if (finished_) return;
  results_.push_back(std::move(result));
  changed_.notify_all();
}

void AppStream::setCalibration(Packet calibration) {
  std::lock_guard lock(mutex_);
  calibration_ = std::move(calibration);
}

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, std::weak_ptr<AppStream>> streams;
  std::atomic<std::uint64_t> next{1};
};

Registry& registry() {
  static Registry streams;
  return streams;
}

}  // namespace

std::string registerStream(std::shared_ptr<AppStream> stream) {
  Registry& streams = registry();
  const std::string name = "app-" + std::to_string(streams.next.fetch_add(1));
  std::lock_guard lock(streams.mutex);
  streams.streams[name] = stream;
  return name;
}

void unregisterStream(const std::string& name) {
  Registry& streams = registry();
  std::lock_guard lock(streams.mutex);
  streams.streams.erase(name);
}

std::shared_ptr<AppStream> findStream(const std::string& name) {
  Registry& streams = registry();
  std::lock_guard lock(streams.mutex);
  const auto it = streams.streams.find(name);
  return it == streams.streams.end() ? nullptr : it->second.lock();
}

}  // namespace dde::app
