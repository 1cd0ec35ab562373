#include "tools/dde/mediapipe_csv.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <zlib.h>

namespace dde::mediapipe {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

// zlib reads plain files as they are, so one reader serves .csv and .csv.gz.
class LineReader {
 public:
  explicit LineReader(const std::string& file) : file_(file), gz_(gzopen(file.c_str(), "rb")) {
    if (!gz_) throw std::runtime_error("cannot read the MediaPipe file " + file);
  }
  ~LineReader() { gzclose(gz_); }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  bool next(std::string& line) {
    line.clear();
    char buffer[1 << 16];
    while (gzgets(gz_, buffer, sizeof buffer)) {
      line += buffer;
      if (!line.empty() && line.back() == '\n') break;
    }
    int error = Z_OK;
    const char* message = gzerror(gz_, &error);
    if (error != Z_OK && error != Z_STREAM_END)
      throw std::runtime_error(file_ + ": cannot be decompressed after line " + std::to_string(number_) + " (zlib: " +
                               message + ")");
    if (line.empty()) return false;
    ++number_;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    return true;
  }
  int number() const { return number_; }

 private:
  std::string file_;
  gzFile gz_;
  int number_ = 0;
};

}  // namespace

Table readTable(const std::string& file) {
  LineReader reader(file);
  std::string line;
  if (!reader.next(line)) throw std::runtime_error("the MediaPipe file " + file + " is empty");
  const std::vector<std::string> header = split(line);
  const auto firstX = std::find(header.begin(), header.end(), "x0");
  const std::size_t scoreEnd = static_cast<std::size_t>(firstX - header.begin());
  const std::size_t coordinates = header.size() - std::min(scoreEnd, header.size());
  if (header.size() < 4 || header[0] != "frame" || header[1] != "ms" || header[2] != "face" ||
      firstX == header.end() || scoreEnd == 3 || coordinates % 2 != 0)
    throw std::runtime_error(file + ":1: not a MediaPipe FaceLandmarker header (frame,ms,face,<blendshape names>,x0,y0,...)");
  Table table;
  table.names.assign(header.begin() + 3, firstX);
  const int pointCount = static_cast<int>(coordinates / 2);
  std::vector<double> values(header.size());
  while (reader.next(line)) {
    if (line.empty()) continue;
    const std::vector<std::string> fields = split(line);
    const std::string where = file + ":" + std::to_string(reader.number()) + ": ";
    if (fields.size() < 3) throw std::runtime_error(where + "a row of " + std::to_string(fields.size()) + " fields, the header has " + std::to_string(header.size()));
    if (fields[2].empty() || fields[2] == "-1") continue;  // no face on this frame
    if (fields.size() != header.size())
      throw std::runtime_error(where + "a row of " + std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(header.size()));
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const char* begin = fields[i].c_str();
      char* end = nullptr;
      errno = 0;
      values[i] = std::strtod(begin, &end);
      if (fields[i].empty() || *end != '\0' || errno == ERANGE || !std::isfinite(values[i]))
        throw std::runtime_error(where + "column " + header[i] + " holds '" + fields[i] + "', not a number");
    }
    for (int column : {0, 2})
      if (values[column] != std::floor(values[column]) || std::abs(values[column]) > 1e15)
        throw std::runtime_error(where + "the " + header[column] + " '" + fields[column] + "' is not a whole number");
    FaceRow row;
    row.frame = static_cast<std::int64_t>(values[0]);
    row.face = static_cast<int>(values[2]);
    row.scores.assign(values.begin() + 3, values.begin() + static_cast<std::ptrdiff_t>(scoreEnd));
    row.points.resize(pointCount, 2);
    for (int k = 0; k < pointCount; ++k) row.points.row(k) << values[scoreEnd + 2 * k], values[scoreEnd + 2 * k + 1];
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace dde::mediapipe
