// The binary model file (".ddem"): little-endian, version 3 (version 1 had no eyeballs,
// version 2 no landmark offsets).
//
//   "DDEFACE\0"  uint32 version
//   uint32 vertexCount, triangleCount, identityCount, expressionCount
//   expression names (uint32 length + bytes each)
//   float32 neutral[3V]          int32 triangles[3T]
//   float32 identity[3V x N]     float32 expression[3V x E]      (column-major)
//   int32 landmarks[68]          uint32 lineCount, per line uint32 n + int32[n]
//   float64 contourFractions[17] int32 mirror[V]
//   uint32 n + float64 landmarkVarianceExplained[n]
//   uint32 eyeCount (2: left, right), per eye: uint32 n, t; float32 vertices[3n];
//     int32 triangles[3t]; float32 centre[3], forward[3], radius; float32 identityShift[3 x N]
//   float64 landmarkOffsets[3 x 68]
//   uint64 checksum of every byte before it (FNV-1a over 64-bit words)
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <unistd.h>

#include "framework/paths.h"
#include "nodes/face_model/face_model.h"

namespace dde::face {

static_assert(std::endian::native == std::endian::little, "the model file is little-endian");

namespace {

constexpr char kMagic[8] = {'D', 'D', 'E', 'F', 'A', 'C', 'E', '\0'};
constexpr std::uint32_t kVersion = 3;

std::uint64_t checksum(const char* data, std::size_t size) {
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a offset basis and prime
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, data + i, 8);
    hash = (hash ^ word) * 1099511628211ull;
  }
  for (; i < size; ++i) hash = (hash ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  return hash;
}

class Writer {
 public:
  template <typename T>
  void put(const T& value) { bytes(&value, sizeof(T)); }
  void bytes(const void* data, std::size_t size) {
    buffer_.append(static_cast<const char*>(data), size);
  }
  std::string& buffer() { return buffer_; }

 private:
  std::string buffer_;
};

class Reader {
 public:
  Reader(const std::string& data, std::size_t end, const std::filesystem::path& file)
      : data_(data), end_(end), file_(file) {}
  template <typename T>
  T get() {
    T value;
    bytes(&value, sizeof(T));
    return value;
  }
  void bytes(void* out, std::size_t size) {
    if (size > end_ - position_) fail("is truncated");
    if (size == 0) return;  // out may be an empty matrix's null data()
    std::memcpy(out, data_.data() + position_, size);
    position_ += size;
  }
  // Before sizing an array from counts in the file: the bytes must be there, so a corrupt
  // count is "truncated", not a huge allocation.
  void expect(std::size_t count, std::size_t elementSize) {
    if (count > (end_ - position_) / elementSize) fail("is truncated");
  }
  std::uint32_t count(std::uint32_t limit, const char* what) {
    const auto n = get<std::uint32_t>();
    if (n > limit) fail(std::string("has an implausible ") + what);
    return n;
  }
  [[noreturn]] void fail(const std::string& why) const {
    throw ModelError("face model file '" + file_.string() + "' " + why +
                     " (rebuild it with 'dde model build').");
  }
  bool atEnd() const { return position_ == end_; }

 private:
  const std::string& data_;
  std::size_t end_;
  std::size_t position_ = 0;
  const std::filesystem::path& file_;
};

}  // namespace

class FaceModelIo {
 public:
  static void save(const FaceModel& model, const std::filesystem::path& file) {
    Writer w;
    w.bytes(kMagic, sizeof kMagic);
    w.put(kVersion);
    w.put(static_cast<std::uint32_t>(model.vertexCount()));
    w.put(static_cast<std::uint32_t>(model.triangles_.cols()));
    w.put(static_cast<std::uint32_t>(model.identityCount()));
    w.put(static_cast<std::uint32_t>(model.expressionNames_.size()));
    for (const auto& name : model.expressionNames_) {
      w.put(static_cast<std::uint32_t>(name.size()));
      w.bytes(name.data(), name.size());
    }
    w.bytes(model.neutral_.data(), sizeof(float) * model.neutral_.size());
    w.bytes(model.triangles_.data(), sizeof(int) * model.triangles_.size());
    w.bytes(model.identityBasis_.data(), sizeof(float) * model.identityBasis_.size());
    w.bytes(model.expressionBasis_.data(), sizeof(float) * model.expressionBasis_.size());
    w.bytes(model.landmarkVertices_.data(), sizeof(int) * model.landmarkVertices_.size());
    w.put(static_cast<std::uint32_t>(model.contourLines_.size()));
    for (const auto& line : model.contourLines_) {
      w.put(static_cast<std::uint32_t>(line.vertices.size()));
      w.bytes(line.vertices.data(), sizeof(int) * line.vertices.size());
    }
    w.bytes(model.contourFractions_.data(), sizeof(double) * model.contourFractions_.size());
    w.bytes(model.mirrorVertex_.data(), sizeof(int) * model.mirrorVertex_.size());
    w.put(static_cast<std::uint32_t>(model.landmarkVarianceExplained_.size()));
    w.bytes(model.landmarkVarianceExplained_.data(), sizeof(double) * model.landmarkVarianceExplained_.size());
    w.put(static_cast<std::uint32_t>(model.eyeballs_.size()));
    for (const Eyeball& eye : model.eyeballs_) {
      w.put(static_cast<std::uint32_t>(eye.vertices.cols()));
      w.put(static_cast<std::uint32_t>(eye.triangles.cols()));
      w.bytes(eye.vertices.data(), sizeof(float) * eye.vertices.size());
      w.bytes(eye.triangles.data(), sizeof(int) * eye.triangles.size());
      w.bytes(eye.centre.data(), sizeof(float) * 3);
      w.bytes(eye.forward.data(), sizeof(float) * 3);
      w.put(eye.radius);
      w.bytes(eye.identityShift.data(), sizeof(float) * eye.identityShift.size());
    }
    w.bytes(model.landmarkOffsets_.data(), sizeof(double) * model.landmarkOffsets_.size());
    w.put(checksum(w.buffer().data(), w.buffer().size()));

    // Write beside the target and rename, so a reader never sees half a file.
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
    const auto temporary = std::filesystem::path(file.string() + ".tmp" + std::to_string(::getpid()));
    {
      std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
      if (!out.write(w.buffer().data(), static_cast<std::streamsize>(w.buffer().size())) || !out.flush())
        throw ModelError("cannot write face model file '" + temporary.string() + "'.");
    }
    std::error_code error;
    std::filesystem::rename(temporary, file, error);
    if (error) {
      std::filesystem::remove(temporary, error);
      throw ModelError("cannot move the new face model into place at '" + file.string() + "'.");
    }
  }

  static FaceModel load(const std::filesystem::path& file) {
    std::ifstream in(findResource(file), std::ios::binary);
    if (!in)
      throw ModelError("face model file '" + file.string() +
                       "' cannot be opened (create it with 'dde model build').");
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::size_t>(in.tellg());
    in.seekg(0);
    std::string data(size, '\0');
    if (!in.read(data.data(), static_cast<std::streamsize>(size)))
      throw ModelError("face model file '" + file.string() + "' cannot be read.");

    Reader header(data, size, file);
    char magic[8];
    if (size < sizeof magic) header.fail("is truncated");
    header.bytes(magic, sizeof magic);
    if (std::memcmp(magic, kMagic, sizeof magic) != 0) header.fail("is not a DDE face model");
    if (size < sizeof magic + 4 + 8) header.fail("is truncated");
    if (const auto version = header.get<std::uint32_t>(); version != kVersion)
      header.fail("has format version " + std::to_string(version) + ", this program reads version " +
                  std::to_string(kVersion));
    std::uint64_t stored;
    std::memcpy(&stored, data.data() + size - 8, 8);
    if (stored != checksum(data.data(), size - 8)) header.fail("is truncated or corrupt (checksum mismatch)");

    Reader r(data, size - 8, file);
    r.bytes(magic, sizeof magic);
    r.get<std::uint32_t>();
    FaceModel model;
    constexpr std::uint32_t kLimit = 1u << 24;
    const auto vertexCount = r.count(kLimit, "vertex count");
    const auto triangleCount = r.count(kLimit, "triangle count");
    const auto identityCount = r.count(1000, "identity count");
    const auto expressionCount = r.count(1000, "expression count");
    if (expressionCount != kExpressionCount) r.fail("does not hold the 53 ICT expressions");
    for (std::uint32_t j = 0; j < expressionCount; ++j) {
      std::string name(r.count(256, "expression name length"), '\0');
      r.bytes(name.data(), name.size());
      model.expressionNames_.push_back(std::move(name));
    }
    r.expect(3ull * vertexCount, sizeof(float));
    model.neutral_.resize(3, vertexCount);
    r.bytes(model.neutral_.data(), sizeof(float) * model.neutral_.size());
    r.expect(3ull * triangleCount, sizeof(int));
    model.triangles_.resize(3, triangleCount);
    r.bytes(model.triangles_.data(), sizeof(int) * model.triangles_.size());
    r.expect(3ull * vertexCount * identityCount, sizeof(float));
    model.identityBasis_.resize(3 * vertexCount, identityCount);
    r.bytes(model.identityBasis_.data(), sizeof(float) * model.identityBasis_.size());
    r.expect(3ull * vertexCount * expressionCount, sizeof(float));
    model.expressionBasis_.resize(3 * vertexCount, expressionCount);
    r.bytes(model.expressionBasis_.data(), sizeof(float) * model.expressionBasis_.size());
    r.bytes(model.landmarkVertices_.data(), sizeof(int) * model.landmarkVertices_.size());
    model.contourLines_.resize(r.count(10000, "contour line count"));
    for (auto& line : model.contourLines_) {
      line.vertices.resize(r.count(vertexCount, "contour line length"));
      if (line.vertices.empty()) r.fail("has an empty contour line");
      r.bytes(line.vertices.data(), sizeof(int) * line.vertices.size());
    }
    r.bytes(model.contourFractions_.data(), sizeof(double) * model.contourFractions_.size());
    r.expect(vertexCount, sizeof(int));
    model.mirrorVertex_.resize(vertexCount);
    r.bytes(model.mirrorVertex_.data(), sizeof(int) * model.mirrorVertex_.size());
    model.landmarkVarianceExplained_.resize(r.count(1000, "variance table size"));
    r.bytes(model.landmarkVarianceExplained_.data(), sizeof(double) * model.landmarkVarianceExplained_.size());
    if (r.count(1000, "eyeball count") != model.eyeballs_.size()) r.fail("does not hold two eyeballs");
    for (Eyeball& eye : model.eyeballs_) {
      const auto eyeVertices = r.count(kLimit, "eyeball vertex count");
      const auto eyeTriangles = r.count(kLimit, "eyeball triangle count");
      if (eyeVertices == 0 || eyeTriangles == 0) r.fail("has an empty eyeball");
      r.expect(3ull * eyeVertices, sizeof(float));
      eye.vertices.resize(3, eyeVertices);
      r.bytes(eye.vertices.data(), sizeof(float) * eye.vertices.size());
      r.expect(3ull * eyeTriangles, sizeof(int));
      eye.triangles.resize(3, eyeTriangles);
      r.bytes(eye.triangles.data(), sizeof(int) * eye.triangles.size());
      r.bytes(eye.centre.data(), sizeof(float) * 3);
      r.bytes(eye.forward.data(), sizeof(float) * 3);
      eye.radius = r.get<float>();
      r.expect(3ull * identityCount, sizeof(float));
      eye.identityShift.resize(3, identityCount);
      r.bytes(eye.identityShift.data(), sizeof(float) * eye.identityShift.size());
      for (Eigen::Index i = 0; i < eye.triangles.size(); ++i)
        if (eye.triangles.data()[i] < 0 || static_cast<std::uint32_t>(eye.triangles.data()[i]) >= eyeVertices)
          r.fail("has an eyeball triangle with an invalid vertex");
      if (!(std::abs(eye.forward.norm() - 1) < 1e-3f) || !(eye.radius > 0) || !eye.centre.allFinite() ||
          !eye.vertices.allFinite() || !eye.identityShift.allFinite())
        r.fail("has an implausible eyeball");
    }
    Eigen::Matrix3Xd offsets(3, kLandmarkCount);
    r.bytes(offsets.data(), sizeof(double) * offsets.size());
    try {
      model.setLandmarkOffsets(offsets);
    } catch (const ModelError&) {
      r.fail("has implausible landmark offsets");
    }
    if (!r.atEnd()) r.fail("has unexpected bytes after its data");

    // The checksum says the bytes are as written; these say the writer was sane.
    auto inRange = [&](int v) { return v >= 0 && static_cast<std::uint32_t>(v) < vertexCount; };
    for (Eigen::Index i = 0; i < model.triangles_.size(); ++i)
      if (!inRange(model.triangles_.data()[i])) r.fail("has a triangle with an invalid vertex");
    for (int v : model.landmarkVertices_)
      if (!inRange(v)) r.fail("has an invalid landmark vertex");
    for (const auto& line : model.contourLines_)
      for (int v : line.vertices)
        if (!inRange(v)) r.fail("has an invalid contour vertex");
    for (int v : model.mirrorVertex_)
      if (!inRange(v)) r.fail("has an invalid mirror vertex");
    for (int k = 1; k < kContourLandmarkCount; ++k)
      if (!(model.contourFractions_[k] >= model.contourFractions_[k - 1])) r.fail("has unordered contour fractions");
    model.prepareLandmarkData();
    return model;
  }
};

void FaceModel::save(const std::filesystem::path& file) const { FaceModelIo::save(*this, file); }

FaceModel FaceModel::load(const std::filesystem::path& file) { return FaceModelIo::load(file); }

}  // namespace dde::face
