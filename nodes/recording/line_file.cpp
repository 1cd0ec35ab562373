#include "nodes/recording/line_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace dde::recording {

LineFile::LineFile(std::string path, std::string what, std::string unit, int headerLines)
    : path_(std::move(path)), what_(std::move(what)), unit_(std::move(unit)), headerLines_(headerLines) {
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  std::error_code error;
  if (!parent.empty()) std::filesystem::create_directories(parent, error);  // open() says why if it failed
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create " + what_ + " " + path_ + ": " + std::strerror(errno));
}

LineFile::~LineFile() {
  if (fd_ >= 0) ::close(fd_);
}

void LineFile::append(std::string line) {
  line += '\n';
  const char* data = line.data();
  std::size_t left = line.size();
  while (left > 0) {
    const ssize_t written = ::write(fd_, data, left);
    if (written < 0 && errno == EINTR) continue;
    if (written < 0) {
      const int error = errno;
      if (::ftruncate(fd_, bytes_) != 0) { /* nothing more to save on a failing disk */ }
      const std::int64_t kept = std::max<std::int64_t>(0, lines_ - headerLines_);
      throw std::runtime_error("cannot write " + what_ + " " + path_ + " after " + std::to_string(kept) + " " + unit_ +
                               ": " + std::strerror(error) + " (the " + unit_ + " before are kept)");
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  ++lines_;
  bytes_ += static_cast<off_t>(line.size());
}

}  // namespace dde::recording
