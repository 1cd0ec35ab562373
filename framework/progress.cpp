#include "framework/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace dde {

std::string formatDuration(double seconds) {
  const auto total = static_cast<long long>(std::llround(std::max(0.0, seconds)));
  char text[32];
  if (total >= 3600)
    std::snprintf(text, sizeof text, "%lld:%02lld:%02lld", total / 3600, total / 60 % 60, total % 60);
  else
    std::snprintf(text, sizeof text, "%lld:%02lld", total / 60, total % 60);
  return text;
}

std::string formatProgress(const ProgressCounts& counts, double seconds) {
  std::string line = "frame " + std::to_string(counts.done);
  char text[64];
  if (counts.total > 0) {
    std::snprintf(text, sizeof text, "/%lld (%.0f%%)", static_cast<long long>(counts.total),
                  100.0 * std::min(counts.done, counts.total) / counts.total);
    line += text;
  }
  const double fps = seconds > 0 ? counts.done / seconds : 0;
  std::snprintf(text, sizeof text, ", %.1f fps", fps);
  line += text;
  if (counts.total > 0 && fps > 0) line += ", ETA " + formatDuration(std::max<std::int64_t>(0, counts.total - counts.done) / fps);
  if (counts.withFace >= 0) {
    std::snprintf(text, sizeof text, ", a face on %lld frames", static_cast<long long>(counts.withFace));
    line += text;
    const std::int64_t of = counts.faceFrames > 0 ? counts.faceFrames : counts.done;
    if (of > 0) {
      std::snprintf(text, sizeof text, " (%.0f%%)", 100.0 * std::min(counts.withFace, of) / of);
      line += text;
    }
  }
  return line;
}

ProgressPrinter::ProgressPrinter(std::ostream& out, bool terminal, double interval, double redraw)
    : out_(out), terminal_(terminal), interval_(interval), redraw_(redraw) {}

void ProgressPrinter::update(const ProgressCounts& counts, double seconds) {
  const double every = terminal_ ? redraw_ : interval_;
  if (last_ >= 0 ? seconds - last_ < every : seconds < every) return;
  last_ = seconds;
  const std::string line = formatProgress(counts, seconds);
  if (terminal_) {
    // Back to the line's start, the line, blanks over what is left of a longer one before.
    out_ << '\r' << line << std::string(width_ > line.size() ? width_ - line.size() : 0, ' ') << std::flush;
    width_ = line.size();
  } else {
    out_ << line << '\n' << std::flush;
  }
}

void ProgressPrinter::finish() {
  if (terminal_ && width_ > 0) out_ << '\r' << std::string(width_, ' ') << '\r' << std::flush;
  width_ = 0;
}

}  // namespace dde
