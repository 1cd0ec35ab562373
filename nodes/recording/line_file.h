// An append-only text file written one line at a time, for recorders that must lose nothing:
// each line goes out with write(2) as soon as it is appended, so once append() returns it is
// the kernel's and a crash of this program loses at most the line in hand. A failed write
// (disk full, file gone) throws one sentence naming the file and how much was kept, after
// cutting the half-written line off, so the file stays whole lines.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>

namespace dde::recording {

class LineFile {
 public:
  // Creates (or replaces) PATH and its folder. WHAT names the file in messages ("recording",
  // "CSV"), UNIT what a line holds ("frames", "rows"); the first headerLines lines are not
  // counted as units. Throws std::runtime_error when the file cannot be created.
  LineFile(std::string path, std::string what, std::string unit, int headerLines = 0);
  ~LineFile();
  LineFile(const LineFile&) = delete;
  LineFile& operator=(const LineFile&) = delete;

  // Writes LINE and a newline.
  void append(std::string line);

 private:
  std::string path_, what_, unit_;
  int fd_ = -1;
  std::int64_t lines_ = 0, headerLines_ = 0;
  off_t bytes_ = 0;
};

}  // namespace dde::recording
