#include "framework/binary_io.h"

#include <fstream>
#include <sstream>

#include "framework/paths.h"

namespace dde {

namespace {
constexpr std::size_t kMagicSize = 8;
constexpr std::size_t kHeaderSize = kMagicSize + sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t);
}  // namespace

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a offset basis
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 1099511628211ull;  // FNV prime
  }
  return hash;
}

void BinaryReader::fail(const std::string& message) const {
  throw BinaryFileError(source_ + ": " + message + " (the file is corrupt or was written by another version)");
}

void writeBinaryFile(const std::filesystem::path& file, const BinaryFormat& format, const std::string& payload) {
  if (format.magic.size() != kMagicSize) throw std::logic_error("a binary file's magic must have 8 characters");
  BinaryWriter header;
  for (char c : format.magic) header.put(c);
  header.put(format.version);
  header.put<std::uint64_t>(payload.size());
  header.put(fnv1a64(payload));
  std::error_code error;
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), error);
  const auto temporary = std::filesystem::path(file.string() + ".tmp");
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out.write(header.bytes().data(), static_cast<std::streamsize>(header.bytes().size()));
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.close();
    if (!out) {
      std::filesystem::remove(temporary, error);
      throw BinaryFileError("cannot write the " + format.name + " " + file.string() + " (unwritable folder or disk full)");
    }
  }
  std::filesystem::rename(temporary, file, error);
  if (error) {
    std::filesystem::remove(temporary, error);
    throw BinaryFileError("cannot move the " + format.name + " " + file.string() + " into place");
  }
}

std::string readBinaryFile(const std::filesystem::path& file, const BinaryFormat& format) {
  const std::string name = file.string();
  std::ifstream in(findResource(file), std::ios::binary);
  if (!in)
    throw BinaryFileError("cannot open the " + format.name + " " + name + ": it does not exist or cannot be read (" +
                          format.remedy + ")");
  std::ostringstream content;
  content << in.rdbuf();
  const std::string bytes = content.str();
  if (bytes.size() < kHeaderSize || std::string_view(bytes).substr(0, kMagicSize) != format.magic)
    throw BinaryFileError(name + " is not a " + format.name + " file (wrong magic)");
  BinaryReader header(std::string_view(bytes).substr(kMagicSize, kHeaderSize - kMagicSize), name);
  const auto fileVersion = header.get<std::uint32_t>("version");
  const auto size = header.get<std::uint64_t>("payload size");
  const auto checksum = header.get<std::uint64_t>("checksum");
  if (fileVersion != format.version)
    throw BinaryFileError(name + " has " + format.name + " format version " + std::to_string(fileVersion) +
                          ", this program reads version " + std::to_string(format.version) + " (" + format.remedy + ")");
  if (bytes.size() - kHeaderSize != size)
    throw BinaryFileError(name + " is truncated or has trailing bytes (expected " + std::to_string(size) +
                          " payload bytes, found " + std::to_string(bytes.size() - kHeaderSize) + ")");
  std::string payload = bytes.substr(kHeaderSize);
  if (fnv1a64(payload) != checksum) throw BinaryFileError(name + " is corrupt (checksum mismatch)");
  return payload;
}

}  // namespace dde
