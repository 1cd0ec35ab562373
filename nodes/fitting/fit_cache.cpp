#include "nodes/fitting/fit_cache.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string_view>
#include <system_error>
#include <type_traits>

namespace dde::fitting {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'D', 'D', 'E', 'F', 'I', 'T', '\0', '\0'};
constexpr std::size_t kHeaderSize = 8 + 4 + 8 + 8;

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a 64-bit offset basis and prime
  for (unsigned char c : bytes) hash = (hash ^ c) * 1099511628211ull;
  return hash;
}

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void putDoubles(const double* values, std::size_t count) {
    bytes_.append(reinterpret_cast<const char*>(values), sizeof(double) * count);
  }
  void putString(const std::string& text) {
    put<std::uint32_t>(static_cast<std::uint32_t>(text.size()));
    bytes_.append(text);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(std::string_view bytes, const fs::path& file) : bytes_(bytes), file_(file) {}
  template <class T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + offset_, sizeof(T));
    offset_ += sizeof(T);
    return value;
  }
  void getDoubles(double* values, std::size_t count, const char* what) {
    need(sizeof(double) * count, what);
    std::memcpy(values, bytes_.data() + offset_, sizeof(double) * count);
    offset_ += sizeof(double) * count;
  }
  std::string getString(const char* what) {
    auto size = get<std::uint32_t>(what);
    need(size, what);
    std::string text(bytes_.substr(offset_, size));
    offset_ += size;
    return text;
  }
  bool atEnd() const { return offset_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& message) const {
    throw FitCacheError(file_.string() + ": " + message);
  }

 private:
  void need(std::size_t size, const char* what) const {
    if (bytes_.size() - offset_ < size)
      fail(std::string("the fit cache ends early (while reading ") + what + ")");
  }
  std::string_view bytes_;
  std::size_t offset_ = 0;
  const fs::path& file_;
};

}  // namespace

void saveFitCache(const fs::path& file, const FitCache& cache) {
  Writer payload;
  payload.put<std::int32_t>(cache.identityCount);
  payload.put<std::int32_t>(cache.expressionCount);
  payload.put<std::uint64_t>(cache.faces.size());
  for (const auto& face : cache.faces) {
    if (face.identity.size() != cache.identityCount || face.expression.size() != cache.expressionCount)
      throw FitCacheError(file.string() + ": face '" + face.name +
                          "' has identity/expression sizes that differ from the cache's");
    payload.putString(face.name);
    payload.put<std::uint8_t>(face.mirrored ? 1 : 0);
    payload.putString(face.image.string());
    payload.put<std::int32_t>(face.imageWidth);
    payload.put<std::int32_t>(face.imageHeight);
    payload.putDoubles(face.points.data(), face.points.size());
    payload.putDoubles(face.principalPoint.data(), 2);
    payload.put<double>(face.focal);
    payload.putDoubles(face.identity.data(), face.identity.size());
    payload.putDoubles(face.expression.data(), face.expression.size());
    payload.putDoubles(face.rotation.coeffs().data(), 4);
    payload.putDoubles(face.translation.data(), 3);
    payload.putDoubles(face.displacement.data(), face.displacement.size());
    for (const auto& binding : face.bindings) {
      payload.put<std::int32_t>(binding.vertex[0]);
      payload.put<std::int32_t>(binding.vertex[1]);
      payload.put<double>(binding.weight);
    }
    payload.put<double>(face.meanResidual);
  }
  Writer header;
  header.bytes().append(kMagic, sizeof kMagic);
  header.put<std::uint32_t>(kFitCacheVersion);
  header.put<std::uint64_t>(payload.bytes().size());
  header.put<std::uint64_t>(fnv1a64(payload.bytes()));

  std::error_code ec;
  if (file.has_parent_path()) fs::create_directories(file.parent_path(), ec);
  fs::path temporary = file;
  temporary += ".tmp" + std::to_string(std::random_device{}());
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(header.bytes().data(), static_cast<std::streamsize>(header.bytes().size()));
    out.write(payload.bytes().data(), static_cast<std::streamsize>(payload.bytes().size()));
    out.close();
    if (!out) {
      fs::remove(temporary, ec);
      throw FitCacheError(file.string() + ": cannot write the fit cache");
    }
  }
  fs::rename(temporary, file, ec);
  if (ec) {
    fs::remove(temporary, ec);
    throw FitCacheError(file.string() + ": cannot move the fit cache into place (" + ec.message() + ")");
  }
}

FitCache loadFitCache(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FitCacheError(file.string() + ": cannot open the fit cache (run `dde fit` to make it)");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderSize || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw FitCacheError(file.string() + ": not a fit cache (expected a file written by `dde fit`)");
  Reader header(std::string_view(bytes).substr(0, kHeaderSize), file);
  for (std::size_t i = 0; i < sizeof kMagic; ++i) header.get<char>("magic");
  const auto version = header.get<std::uint32_t>("version");
  const auto size = header.get<std::uint64_t>("size");
  const auto checksum = header.get<std::uint64_t>("checksum");
  if (version != kFitCacheVersion)
    throw FitCacheError(file.string() + ": fit cache format version " + std::to_string(version) +
                        ", expected " + std::to_string(kFitCacheVersion) + " (re-run `dde fit`)");
  std::string_view payload = std::string_view(bytes).substr(kHeaderSize);
  if (payload.size() != size)
    throw FitCacheError(file.string() + ": the fit cache is truncated (" + std::to_string(payload.size()) +
                        " of " + std::to_string(size) + " payload bytes)");
  if (fnv1a64(payload) != checksum) throw FitCacheError(file.string() + ": the fit cache is corrupt (checksum mismatch)");

  Reader reader(payload, file);
  FitCache cache;
  cache.identityCount = reader.get<std::int32_t>("identity count");
  cache.expressionCount = reader.get<std::int32_t>("expression count");
  if (cache.identityCount < 0 || cache.identityCount > 1000 || cache.expressionCount < 0 ||
      cache.expressionCount > 1000)
    reader.fail("implausible identity/expression counts");
  const auto count = reader.get<std::uint64_t>("face count");
  if (count > payload.size()) reader.fail("implausible face count");
  cache.faces.resize(count);
  for (auto& face : cache.faces) {
    face.name = reader.getString("name");
    face.mirrored = reader.get<std::uint8_t>("mirrored flag") != 0;
    face.image = reader.getString("image path");
    face.imageWidth = reader.get<std::int32_t>("image width");
    face.imageHeight = reader.get<std::int32_t>("image height");
    reader.getDoubles(face.points.data(), face.points.size(), "landmarks");
    reader.getDoubles(face.principalPoint.data(), 2, "principal point");
    face.focal = reader.get<double>("focal length");
    face.identity.resize(cache.identityCount);
    reader.getDoubles(face.identity.data(), face.identity.size(), "identity");
    face.expression.resize(cache.expressionCount);
    reader.getDoubles(face.expression.data(), face.expression.size(), "expression");
    reader.getDoubles(face.rotation.coeffs().data(), 4, "rotation");
    reader.getDoubles(face.translation.data(), 3, "translation");
    reader.getDoubles(face.displacement.data(), face.displacement.size(), "displacements");
    for (auto& binding : face.bindings) {
      binding.vertex[0] = reader.get<std::int32_t>("landmark vertices");
      binding.vertex[1] = reader.get<std::int32_t>("landmark vertices");
      binding.weight = reader.get<double>("landmark weights");
    }
    face.meanResidual = reader.get<double>("residual");
  }
  if (!reader.atEnd()) reader.fail("unexpected bytes after the last face");
  return cache;
}

}  // namespace dde::fitting
