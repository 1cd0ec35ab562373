// Labelled face photos: iBUG 68-point `.pts` files beside their images, the optional
// `index.tsv` of a folder (where each crop came from, hence the original photo's principal
// point), the 68-point left/right mirror, and the fixed train/validation split that every
// part of the project uses (paper §4.1 "Training data preparation"; data described in
// ../shared/data/README.md).
//
//   auto load = dde::dataset::loadFolder(dde::dataDir() / "faces");
//   for (const auto& error : load.errors) std::cerr << error << "\n";   // "file:line: message"
//   auto train = dde::dataset::select(load.faces, dde::dataset::Split::Train);
//
// The split is a pure function of a face's name, so it never changes when files are added;
// faces cropped from the same photo ("afw/1051618982_1", "afw/1051618982_2") always fall on the
// same side so the validation part never shares a photo with training. On
// ../shared/data/faces (1,207 faces) it gives 946 training and 261 validation faces
// (21.6%; AFW 275/62, HELEN 671/199).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dde::dataset {

constexpr int kLandmarkCount = 68;
// Row k = (x, y) of landmark k in pixels, 0-based (iBUG 300-W point order).
using Landmarks = Eigen::Matrix<double, kLandmarkCount, 2>;

// Landmark indices of the outer eye corners (iBUG order), whose distance normalises errors.
constexpr int kRightEyeOuterCorner = 36;
constexpr int kLeftEyeOuterCorner = 45;

// A file that cannot be read or parsed; what() is "file:line: message" (line omitted when the
// problem is not on one line).
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LabelledFace {
  std::string name;               // path relative to the root, no extension: "afw/1051618982_1"
  std::filesystem::path image;    // the .jpg (or .png)
  Landmarks points;
  std::optional<Eigen::Vector2d> principalPoint;  // of the original photo, in crop pixels
};

struct FolderLoad {
  std::vector<LabelledFace> faces;  // sorted by name
  std::vector<std::string> errors;  // one "file:line: message" per bad file or index row
};

// Loads every NAME.pts with a NAME.jpg/.jpeg/.png beside it under `root` (recursively).
// A bad file goes to `errors` and the rest still load. Throws DatasetError when `root` is not
// a readable folder.
FolderLoad loadFolder(const std::filesystem::path& root);

// Reads a 68-point iBUG .pts file, with or without the `version:` / `n_points:` header and
// braces. Throws DatasetError "file:line: message".
Landmarks readPts(const std::filesystem::path& file);

// Writes iBUG format (version: 1, n_points: 68, braces). Throws DatasetError on I/O failure.
void writePts(const std::filesystem::path& file, const Landmarks& points);

// Reads a folder's index.tsv (header `name source orig_w orig_h x0 y0 scale`) into
// name → principal point in crop pixels ((orig_w/2 - x0)*scale, (orig_h/2 - y0)*scale).
// Bad rows are appended to `errors`; a missing or unreadable file throws DatasetError.
struct IndexEntry {
  std::string name;  // the file stem, as in the first column
  Eigen::Vector2d principalPoint;
};
std::vector<IndexEntry> readIndex(const std::filesystem::path& file, std::vector<std::string>& errors);

// The 68-point left/right permutation: landmark k of a mirrored face is landmark
// mirrorPermutation()[k] of the original, flipped. It is its own inverse.
const std::array<int, kLandmarkCount>& mirrorPermutation();

// The landmarks of the horizontally flipped image (x → width-1-x), renumbered so that
// point 36 is again the subject's right outer eye corner.
Landmarks mirrorLandmarks(const Landmarks& points, int imageWidth);

// A point of an image flipped horizontally (x → width-1-x): use it for the principal point.
Eigen::Vector2d mirrorPoint(const Eigen::Vector2d& point, int imageWidth);

// Distance between the outer eye corners (points 36 and 45), the usual error normaliser.
double interOcularDistance(const Landmarks& points);

enum class Split { Train, Validation };

// Deterministic and fixed forever: FNV-1a (64 bit) of the photo key — the name with a trailing
// "_<digits>" face number removed — modulo 100, below 20 → Validation (about 20%).
Split splitOf(const std::string& name);

// The faces of one split, in their original order.
std::vector<LabelledFace> select(const std::vector<LabelledFace>& faces, Split split);

}  // namespace dde::dataset
