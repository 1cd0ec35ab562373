#include "nodes/regression/binary_io.h"

#include <fstream>
#include <sstream>

namespace dde::regression {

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
  throw ModelFileError(source_ + ": " + message + " (the file is corrupt or was written by another version)");
}

void writeModelFile(const std::filesystem::path& file, std::string_view magic,
                    std::uint32_t version, const std::string& payload) {
  if (magic.size() != kMagicSize) throw std::logic_error("model magic must have 8 characters");
  BinaryWriter header;
  for (char c : magic) header.put(c);
  header.put(version);
  header.put<std::uint64_t>(payload.size());
  header.put(fnv1a64(payload));
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const auto temporary = std::filesystem::path(file.string() + ".tmp");
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw ModelFileError("cannot write model file " + file.string());
    out.write(header.bytes().data(), static_cast<std::streamsize>(header.bytes().size()));
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    if (!out) throw ModelFileError("cannot write model file " + file.string() + " (disk full?)");
  }
  std::filesystem::rename(temporary, file);
}

std::string readModelFile(const std::filesystem::path& file, std::string_view magic,
                          std::uint32_t version) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ModelFileError("model file " + file.string() + " does not exist or cannot be read");
  std::ostringstream content;
  content << in.rdbuf();
  const std::string bytes = content.str();
  const std::string name = "model file " + file.string();
  if (bytes.size() < kHeaderSize || std::string_view(bytes).substr(0, kMagicSize) != magic)
    throw ModelFileError(name + " is not a " + std::string(magic) + " model (wrong magic)");
  BinaryReader header(std::string_view(bytes).substr(kMagicSize, kHeaderSize - kMagicSize), name);
  const auto fileVersion = header.get<std::uint32_t>("version");
  const auto size = header.get<std::uint64_t>("payload size");
  const auto checksum = header.get<std::uint64_t>("checksum");
  if (fileVersion != version)
    throw ModelFileError(name + " has format version " + std::to_string(fileVersion) +
                         ", this program reads version " + std::to_string(version) + "; retrain it");
  if (bytes.size() - kHeaderSize != size)
    throw ModelFileError(name + " is truncated or has trailing bytes (expected " +
                         std::to_string(size) + " payload bytes, found " +
                         std::to_string(bytes.size() - kHeaderSize) + ")");
  std::string payload = bytes.substr(kHeaderSize);
  if (fnv1a64(payload) != checksum) throw ModelFileError(name + " fails its checksum (corrupt file)");
  return payload;
}

}  // namespace dde::regression
