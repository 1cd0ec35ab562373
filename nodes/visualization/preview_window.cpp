#include "nodes/visualization/preview_window.h"

#include <chrono>
#include <vector>

#include <opencv2/highgui.hpp>

namespace dde::visualization {

PreviewWindows& PreviewWindows::instance() {
  static PreviewWindows windows;
  return windows;
}

PreviewWindows::PreviewWindows() : thread_([this] { loop(); }) {}

PreviewWindows::~PreviewWindows() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
  }
  thread_.join();
}

void PreviewWindows::show(const std::string& title, const cv::Mat& image) {
  std::lock_guard lock(mutex_);
  Window& window = windows_[title];
  if (window.state == State::Open && !window.remove) window.pending = image;
}

PreviewWindows::State PreviewWindows::state(const std::string& title) {
  std::lock_guard lock(mutex_);
  const auto found = windows_.find(title);
  return found == windows_.end() ? State::Open : found->second.state;
}

std::int64_t PreviewWindows::shown(const std::string& title) {
  std::lock_guard lock(mutex_);
  const auto found = windows_.find(title);
  return found == windows_.end() ? 0 : found->second.shown;
}

void PreviewWindows::close(const std::string& title) {
  std::unique_lock lock(mutex_);
  const auto found = windows_.find(title);
  if (found == windows_.end()) return;
  found->second.remove = true;
  removed_.wait(lock, [&] { return !windows_.count(title) || quit_; });
}

void PreviewWindows::loop() {
  bool used = false;  // highgui was called: its events need pumping, its windows closing
  for (;;) {
    std::vector<std::pair<std::string, cv::Mat>> frames;
    std::vector<std::string> open;
    std::vector<std::pair<std::string, bool>> removing;  // and whether it is on screen
    {
      std::lock_guard lock(mutex_);
      if (quit_) break;
      for (auto& [title, window] : windows_) {
        if (window.remove) {
          removing.emplace_back(title, window.open);
          continue;
        }
        if (!window.pending.empty()) frames.emplace_back(title, std::move(window.pending));
        window.pending = cv::Mat();
        if (window.open) open.push_back(title);
      }
    }
    for (const auto& [title, onScreen] : removing) {
      if (onScreen) cv::destroyWindow(title);
      std::lock_guard lock(mutex_);
      windows_.erase(title);
      removed_.notify_all();
    }
    for (auto& [title, image] : frames) {
      cv::imshow(title, image);  // opens the window on the first frame
      used = true;
      std::lock_guard lock(mutex_);
      Window& window = windows_.at(title);
      window.open = true;
      ++window.shown;
    }
    if (!used) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    const int key = cv::waitKey(10);
    // A window the user closed reads as not visible (seen visible once before: a new window
    // is not mapped at once).
    for (const std::string& title : open) {
      const bool visible = cv::getWindowProperty(title, cv::WND_PROP_VISIBLE) >= 1;
      std::lock_guard lock(mutex_);
      Window& window = windows_.at(title);
      if (visible) window.seen = true;
      else if (window.seen && window.state == State::Open) window.state = State::Closed;
      if ((key & 0xff) == 27 && window.state == State::Open) window.state = State::Escaped;  // Esc
    }
  }
  if (used) cv::destroyAllWindows();
}

}  // namespace dde::visualization
