// Versioned, checksummed binary files (the regressor's model, the fit cache). A file is
//   magic (8 bytes) | format version (u32) | payload size (u64) | FNV-1a 64 of payload | payload
// so a truncated, corrupt or foreign file is rejected with a sentence naming the file
// before any of it is interpreted. Values are little-endian (the only byte order we build on).
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace dde {

// Thrown for any such file that cannot be used (missing, corrupt, wrong kind or version).
class BinaryFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::uint64_t fnv1a64(std::string_view bytes);

class BinaryWriter {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    buffer_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <class T>
  void putArray(const T* values, std::size_t count) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(count);
    buffer_.append(reinterpret_cast<const char*>(values), sizeof(T) * count);
  }
  template <class T>
  void putVector(const std::vector<T>& values) { putArray(values.data(), values.size()); }
  void putString(std::string_view text) { putArray(text.data(), text.size()); }
  const std::string& bytes() const { return buffer_; }

 private:
  std::string buffer_;
};

// Reads what BinaryWriter wrote; every read is bounds-checked and a short read names the
// source and what was being read.
class BinaryReader {
 public:
  BinaryReader(std::string_view bytes, std::string source) : bytes_(bytes), source_(std::move(source)) {}

  template <class T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  template <class T>
  std::vector<T> getVector(const char* what, std::uint64_t maxCount = 1ull << 32) {
    const auto count = get<std::uint64_t>(what);
    if (count > maxCount || count > (bytes_.size() - offset_) / sizeof(T))
      fail(std::string("implausible element count for ") + what);
    std::vector<T> values(count);
    if (count) std::memcpy(values.data(), bytes_.data() + offset_, sizeof(T) * count);
    offset_ += sizeof(T) * count;
    return values;
  }
  std::string getString(const char* what) {
    auto chars = getVector<char>(what, 1 << 20);
    return std::string(chars.begin(), chars.end());
  }
  bool atEnd() const { return offset_ == bytes_.size(); }
  // Fails (as a truncated read) unless COUNT values of SIZE bytes remain: call it before sizing
  // an array from a count in the file, so a corrupt count is an error, not a huge allocation.
  void expect(std::uint64_t count, std::size_t size, const char* what) const {
    if (count > (bytes_.size() - offset_) / size) fail(std::string("truncated while reading ") + what);
  }
  [[noreturn]] void fail(const std::string& message) const;
  const std::string& source() const { return source_; }

 private:
  void need(std::size_t count, const char* what) const {
    if (bytes_.size() - offset_ < count) fail(std::string("truncated while reading ") + what);
  }
  std::string_view bytes_;
  std::string source_;
  std::size_t offset_ = 0;
};

// One kind of file: its tag, its version and how messages speak of it.
struct BinaryFormat {
  std::string_view magic;  // 8 characters
  std::uint32_t version;
  std::string name;        // "DDECPR2D model", "fit cache"
  std::string remedy;      // how to get a good file: "retrain it", "re-run `dde fit`"
};

// Writes payload under the format's header, atomically (temporary file + rename).
void writeBinaryFile(const std::filesystem::path& file, const BinaryFormat& format, const std::string& payload);
// Returns the payload; throws BinaryFileError naming the file when it is missing, of another
// kind, of another version, truncated or fails the checksum.
std::string readBinaryFile(const std::filesystem::path& file, const BinaryFormat& format);

}  // namespace dde
