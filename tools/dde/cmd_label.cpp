// `dde label`: teacher labels for frames nobody labelled (issue 29, tools/dde/teacher_labels.h).
//   dde label map     learn MediaPipe's mesh → 68-point map on the labelled training photos and
//                     measure it, the 2D regressor, dlib and their combinations by region on the
//                     validation photos; write the recipe (the map and the per-region choice)
//   dde label clips   label every kept frame of the clips a config names (models/teacher.yaml)
//                     as NAME.jpg + NAME.pts + index.tsv (the layout `dde fit` and `dde train`
//                     read) and a confidence per point
//   dde label video   the same for one clip and its MediaPipe CSV
//   dde label images  the same for a folder of photos MediaPipe ran on in IMAGE mode
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <yaml-cpp/yaml.h>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/training/dlib_peer.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"
#include "tools/dde/mediapipe_csv.h"
#include "tools/dde/teacher_labels.h"

namespace {

namespace fs = std::filesystem;
using namespace dde;
using teacher::Landmarks;

constexpr const char* kDefaultRecipe = "build/teacher/teacher.txt";

std::vector<std::string> readLines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

fs::path withoutExtension(const fs::path& path) { return path.parent_path() / path.stem(); }

// The labelled photos MediaPipe saw in IMAGE mode (NAME.csv.gz + NAME.files.txt per subset),
// each with the mesh nearest its labels (a second face in the photo is someone else).
struct MeshedFace {
  const dataset::LabelledFace* face;
  mediapipe::MeshPoints mesh;
};
std::vector<MeshedFace> meshedFaces(const std::vector<dataset::LabelledFace>& faces, const fs::path& mediapipeDir) {
  std::map<std::string, const dataset::LabelledFace*> byName;
  for (const auto& face : faces) byName[face.name] = &face;
  std::map<std::string, MeshedFace> best;
  std::map<std::string, double> bestDistance;
  int tables = 0;
  for (const auto& entry : fs::directory_iterator(mediapipeDir)) {
    const std::string file = entry.path().filename().string();
    if (file.size() < 7 || file.substr(file.size() - 7) != ".csv.gz") continue;
    const std::string subset = file.substr(0, file.size() - 7);
    const auto table = mediapipe::readTable(entry.path().string());
    const auto photos = readLines(mediapipeDir / (subset + ".files.txt"));
    ++tables;
    for (const auto& row : table.rows) {
      if (row.frame < 0 || row.frame >= static_cast<std::int64_t>(photos.size()) || row.points.rows() < teacher::kMeshVertices)
        continue;
      const std::string name = withoutExtension(photos[row.frame]).generic_string();
      const auto face = byName.find(name);
      if (face == byName.end()) continue;
      const Landmarks& truth = face->second->points;
      const double distance = (row.points.topRows(teacher::kMeshVertices).colwise().mean() - truth.colwise().mean()).norm() /
                              dataset::interOcularDistance(truth);
      if (distance > 0.5 || (bestDistance.count(name) && bestDistance[name] <= distance)) continue;
      bestDistance[name] = distance;
      best[name] = {face->second, row.points};
    }
  }
  if (tables == 0) throw std::runtime_error("no MediaPipe NAME.csv.gz in " + mediapipeDir.string() +
                                            " (make them with ../shared/tools/mediapipe/reference.sh --images)");
  std::vector<MeshedFace> out;
  for (auto& [name, face] : best) out.push_back(std::move(face));
  return out;
}

cv::Mat readGray(const fs::path& image) {
  cv::Mat gray = cv::imread(image.string(), cv::IMREAD_GRAYSCALE);
  if (gray.empty()) throw std::runtime_error("cannot read the image " + image.string());
  return gray;
}

void printErrors(const std::string& label, const teacher::RegionErrors& e) {
  std::printf("%-44s", label.c_str());
  for (double r : e.region) std::printf(" %6.2f%%", 100 * r);
  std::printf(" %7.2f%% %7.2f%%\n", 100 * e.mean, 100 * e.median);
}

int runMap(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde label map",
                        "Learn the map from MediaPipe FaceLandmarker's 468-vertex mesh to the 68 iBUG points on the "
                        "labelled photos of the train split (each point an affine combination of the vertices around "
                        "it, least squares), then print the error by region on the validation split of the map, the 2D "
                        "regressor and dlib's shipped model (both started from the mapped points' box) and their "
                        "averages, choose per region the map alone or its average with the 2D regressor, and write "
                        "that recipe. Errors are mean point distances over the outer-eye-corner distance.");
  parser.option("faces", "DIR", "the labelled photos (default: $DDE_DATA_DIR/faces)");
  parser.option("mediapipe", "DIR", "MediaPipe's IMAGE-mode output on them (default: $DDE_DATA_DIR/ref/mediapipe/faces)");
  parser.option("model", "FILE", "the 2D regressor, the second teacher", "models/cpr2d.bin");
  parser.option("neighbours", "N", "mesh vertices per point (labels on the validation photos: 16 3.48% mean, 32 3.45%, 48 3.43%)", "16");
  parser.option("out", "FILE", "the recipe to write", kDefaultRecipe);
  if (auto status = parser.parse(args)) return *status;
  const fs::path facesDir = parser.has("faces") ? fs::path(parser.get("faces")) : dataDir() / "faces";
  const fs::path mediapipeDir = parser.has("mediapipe") ? fs::path(parser.get("mediapipe")) : dataDir() / "ref/mediapipe/faces";
  const int neighbours = static_cast<int>(parser.integer("neighbours", 1, teacher::kMeshVertices));

  auto load = dataset::loadFolder(facesDir);
  for (const auto& error : load.errors) std::cerr << "dde label map: skipped " << error << "\n";
  const auto meshed = meshedFaces(load.faces, mediapipeDir);
  std::vector<mediapipe::MeshPoints> trainMeshes;
  std::vector<Landmarks> trainLabels;
  std::vector<const MeshedFace*> validation;
  for (const auto& face : meshed) {
    if (dataset::splitOf(face.face->name) == dataset::Split::Train) {
      trainMeshes.push_back(face.mesh);
      trainLabels.push_back(face.face->points);
    } else {
      validation.push_back(&face);
    }
  }
  std::fprintf(stderr, "dde label map: %zu of %zu labelled photos have a MediaPipe mesh: %zu train, %zu validation\n",
               meshed.size(), load.faces.size(), trainMeshes.size(), validation.size());
  if (validation.empty()) throw std::runtime_error("no validation photo has a MediaPipe mesh in " + mediapipeDir.string());

  teacher::Recipe recipe;
  recipe.map = teacher::learnMeshMap(trainMeshes, trainLabels, neighbours);

  const auto regressor = regression::LandmarkModel2d::load(parser.get("model"));
  std::optional<regression::DlibLandmarkPeer> dlib;
  if (regression::DlibLandmarkPeer::available()) dlib.emplace();
  std::vector<Landmarks> truth, mapped, ours, dlibs, averaged, dlibAveraged;
  for (const auto* face : validation) {
    const cv::Mat gray = readGray(face->face->image);
    truth.push_back(face->face->points);
    mapped.push_back(recipe.map.apply(face->mesh));
    const cv::Rect2d box = regression::boundingBox(mapped.back());
    ours.push_back(regressor.predict(gray, box));
    averaged.push_back((mapped.back() + ours.back()) / 2);
    if (dlib) {
      dlibs.push_back(dlib->predict(gray, box));
      dlibAveraged.push_back((mapped.back() + dlibs.back()) / 2);
    }
  }
  const auto mappedErrors = teacher::regionErrors(mapped, truth);
  const auto averagedErrors = teacher::regionErrors(averaged, truth);
  for (int r = 0; r < teacher::kRegionCount; ++r) {
    recipe.averageWithRegressor[r] = averagedErrors.region[r] < mappedErrors.region[r];
    std::vector<double> distances;
    for (std::size_t s = 0; s < truth.size(); ++s)
      for (int k = 0; k < dataset::kLandmarkCount; ++k)
        if (static_cast<int>(teacher::regionOf(k)) == r)
          distances.push_back((mapped[s].row(k) - ours[s].row(k)).norm() / dataset::interOcularDistance(mapped[s]));
    std::sort(distances.begin(), distances.end());
    recipe.agreementScale[r] = std::max(1e-4, distances[static_cast<std::size_t>(0.9 * (distances.size() - 1))]);
  }
  std::vector<Landmarks> labels;
  for (std::size_t s = 0; s < truth.size(); ++s) labels.push_back(teacher::combine(recipe, mapped[s], ours[s]).points);

  std::printf("validation split, %zu photos: mean point error / outer-eye-corner distance\n", truth.size());
  std::printf("%-44s %7s %7s %7s %7s %7s %8s %8s\n", "teacher", "jaw", "brows", "nose", "eyes", "mouth", "mean", "median");
  printErrors("MediaPipe, mapped (" + std::to_string(neighbours) + " vertices a point)", mappedErrors);
  printErrors("2D regressor (" + parser.get("model") + ")", teacher::regionErrors(ours, truth));
  if (dlib) {
    printErrors("dlib's shipped model (trained on these photos)", teacher::regionErrors(dlibs, truth));
    printErrors("mean of MediaPipe mapped and dlib", teacher::regionErrors(dlibAveraged, truth));
  }
  printErrors("mean of MediaPipe mapped and 2D regressor", averagedErrors);
  printErrors("the labels (per region the better of both)", teacher::regionErrors(labels, truth));
  std::printf("labels per region:");
  for (int r = 0; r < teacher::kRegionCount; ++r)
    std::printf(" %s %s (confidence scale %.2f%%)%s", teacher::regionName(static_cast<teacher::Region>(r)),
                recipe.averageWithRegressor[r] ? "mean" : "MediaPipe", 100 * recipe.agreementScale[r],
                r + 1 < teacher::kRegionCount ? "," : "\n");
  teacher::saveRecipe(parser.get("out"), recipe);
  std::printf("wrote %s\n", parser.get("out").c_str());
  return 0;
}

// Writes teacher-labelled frames of one source as a dataset folder: NAME.jpg (the face cropped
// with a margin, downscaled to `faceSize`), NAME.pts, index.tsv (so the photo's principal
// point stays the frame's centre) and confidence.tsv (mean, then one per point).
class LabelWriter {
 public:
  LabelWriter(const fs::path& folder, const teacher::Recipe& recipe, const regression::LandmarkModel2d& regressor,
              double faceSize, double minConfidence)
      : folder_(folder), recipe_(recipe), regressor_(regressor), faceSize_(faceSize), minConfidence_(minConfidence) {
    fs::create_directories(folder);
    index_.open(folder / "index.tsv.partial");
    confidence_.open(folder / "confidence.tsv.partial");
    if (!index_ || !confidence_) throw std::runtime_error("cannot write into " + folder.string());
    index_ << "name\tsource\torig_w\torig_h\tx0\ty0\tscale\n";
    confidence_ << "name\tmean";
    for (int k = 0; k < dataset::kLandmarkCount; ++k) confidence_ << "\tc" << k;
    confidence_ << "\n";
  }

  // False when the label was left out (the teachers disagree everywhere, or a tiny face).
  bool write(const std::string& name, const std::string& source, const cv::Mat& bgr, const mediapipe::MeshPoints& mesh) {
    const Landmarks mapped = recipe_.map.apply(mesh);
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const cv::Rect2d box = regression::boundingBox(mapped);
    const auto label = teacher::combine(recipe_, mapped, regressor_.predict(gray, box));
    if (label.meanConfidence() < minConfidence_ || dataset::interOcularDistance(label.points) < 20) return false;
    const double side = std::max(box.width, box.height);
    const cv::Point2d centre(box.x + box.width / 2, box.y + box.height / 2);
    const cv::Rect crop = cv::Rect(cv::Point(static_cast<int>(centre.x - side), static_cast<int>(centre.y - side)),
                                   cv::Size(static_cast<int>(2 * side), static_cast<int>(2 * side))) &
                          cv::Rect(0, 0, bgr.cols, bgr.rows);
    if (crop.area() == 0) return false;
    const double scale = std::min(1.0, faceSize_ / side);
    cv::Mat out;
    cv::resize(bgr(crop), out, cv::Size(), scale, scale, cv::INTER_AREA);
    Landmarks points = label.points;
    points.col(0).array() = (points.col(0).array() - crop.x) * scale;
    points.col(1).array() = (points.col(1).array() - crop.y) * scale;
    if (!cv::imwrite((folder_ / (name + ".jpg")).string(), out, {cv::IMWRITE_JPEG_QUALITY, 95}))
      throw std::runtime_error("cannot write " + (folder_ / (name + ".jpg")).string());
    dataset::writePts(folder_ / (name + ".pts"), points);
    index_ << name << '\t' << source << '\t' << bgr.cols << '\t' << bgr.rows << '\t' << crop.x << '\t' << crop.y << '\t'
           << scale << '\n';
    confidence_ << name << '\t' << label.meanConfidence();
    for (double c : label.confidence) confidence_ << '\t' << c;
    confidence_ << '\n';
    return true;
  }

  // Renames the tables into place: a folder without index.tsv was not finished.
  void finish() {
    index_.close(), confidence_.close();
    if (!index_ || !confidence_) throw std::runtime_error("cannot write into " + folder_.string());
    fs::rename(folder_ / "index.tsv.partial", folder_ / "index.tsv");
    fs::rename(folder_ / "confidence.tsv.partial", folder_ / "confidence.tsv");
  }

 private:
  fs::path folder_;
  const teacher::Recipe& recipe_;
  const regression::LandmarkModel2d& regressor_;
  double faceSize_, minConfidence_;
  std::ofstream index_, confidence_;
};

struct LabelCount {
  int written = 0, skipped = 0;
};

// Labels every `every`-th frame of VIDEO that MediaPipe's VIDEO-mode CSV has a face on (its face 0).
LabelCount labelVideo(const fs::path& video, const fs::path& reference, const fs::path& folder, const std::string& source,
                      int every, double faceSize, double minConfidence, const teacher::Recipe& recipe,
                      const regression::LandmarkModel2d& regressor) {
  std::map<std::int64_t, mediapipe::MeshPoints> meshes;
  for (auto& row : mediapipe::readTable(reference.string()).rows)
    if (row.face == 0 && row.frame % every == 0) meshes[row.frame] = std::move(row.points);
  cv::VideoCapture capture(video.string());
  if (!capture.isOpened()) throw std::runtime_error("cannot open the clip " + video.string());
  LabelWriter writer(folder, recipe, regressor, faceSize, minConfidence);
  LabelCount count;
  cv::Mat frame;
  for (std::int64_t index = 0; capture.read(frame); ++index) {
    const auto mesh = meshes.find(index);
    if (mesh == meshes.end()) continue;
    char name[24];
    std::snprintf(name, sizeof name, "%05lld", static_cast<long long>(index));
    (writer.write(name, source, frame, mesh->second) ? count.written : count.skipped)++;
  }
  writer.finish();
  return count;
}

int runClips(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde label clips",
                        "Label the training clips of the config with the teachers (the recipe of `dde label map` on "
                        "MediaPipe's VIDEO-mode mesh, $DDE_DATA_DIR/ref/mediapipe/expressive/FOLDER__CLIP.csv.gz): every "
                        "`every`-th frame with a face becomes OUT/FOLDER__CLIP/FRAME.jpg + .pts beside index.tsv and "
                        "confidence.tsv. The config's check clips are never labelled; a clip already labelled is skipped.");
  parser.option("config", "FILE", "which clips, how often, how large", "models/teacher.yaml");
  parser.option("teacher", "FILE", "the recipe of `dde label map`", kDefaultRecipe);
  parser.option("model", "FILE", "the 2D regressor, the second teacher", "models/cpr2d.bin");
  parser.option("out", "DIR", "where the labelled frames go", "build/teacher/frames");
  if (auto status = parser.parse(args)) return *status;
  const auto settings = teacher::readSettings(parser.get("config"));
  const auto recipe = teacher::loadRecipe(parser.get("teacher"));
  const auto regressor = regression::LandmarkModel2d::load(parser.get("model"));
  const fs::path out = parser.get("out");
  LabelCount total;
  for (std::size_t c = 0; c < settings.train.size(); ++c) {
    const std::string& clip = settings.train[c];
    const fs::path folder = out / teacher::clipKey(clip);
    if (fs::exists(folder / "index.tsv")) {
      std::fprintf(stderr, "dde label clips: [%zu/%zu] %s already labelled (%s)\n", c + 1, settings.train.size(), clip.c_str(),
                   folder.c_str());
      continue;
    }
    const auto count = labelVideo(dataDir() / "expressive" / clip,
                                  dataDir() / "ref/mediapipe/expressive" / (teacher::clipKey(clip) + ".csv.gz"), folder, clip,
                                  settings.every, settings.faceSize, settings.minConfidence, recipe, regressor);
    total.written += count.written, total.skipped += count.skipped;
    std::fprintf(stderr, "dde label clips: [%zu/%zu] %s: %d frames labelled, %d left out\n", c + 1, settings.train.size(),
                 clip.c_str(), count.written, count.skipped);
  }
  std::printf("labelled %d frames of %zu clips into %s (%d left out: the teachers disagree or the face is tiny)\n",
              total.written, settings.train.size(), out.c_str(), total.skipped);
  return 0;
}

int runVideo(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde label video",
                        "Label one clip with the teachers: every `--every`-th frame MediaPipe found a face on (its CSV from "
                        "../shared/tools/mediapipe/reference.sh CLIP OUT.csv) becomes OUT/FRAME.jpg + .pts beside "
                        "index.tsv and confidence.tsv.");
  parser.positional("CLIP", "the video file");
  parser.option("mediapipe", "CSV", "MediaPipe's VIDEO-mode CSV of the clip (.csv or .csv.gz)");
  parser.option("out", "DIR", "where the labelled frames go");
  parser.option("every", "N", "label every N-th frame", "1");
  parser.option("face-size", "PIXELS", "crops are downscaled so the landmark box is at most this large", "220");
  parser.option("teacher", "FILE", "the recipe of `dde label map`", kDefaultRecipe);
  parser.option("model", "FILE", "the 2D regressor, the second teacher", "models/cpr2d.bin");
  if (auto status = parser.parse(args)) return *status;
  for (const char* required : {"mediapipe", "out"})
    if (!parser.has(required)) {
      std::cerr << "dde label video: missing option --" << required << " (see 'dde label video --help')\n";
      return 2;
    }
  const int every = static_cast<int>(parser.integer("every", 1, INT_MAX));
  double faceSize = 0;
  try {
    faceSize = std::stod(parser.get("face-size"));
  } catch (const std::exception&) {
  }
  if (!(faceSize >= 32)) {
    std::cerr << "dde label video: --face-size expects a number of at least 32, got '" << parser.get("face-size") << "'\n";
    return 2;
  }
  const auto recipe = teacher::loadRecipe(parser.get("teacher"));
  const auto regressor = regression::LandmarkModel2d::load(parser.get("model"));
  const auto count = labelVideo(parser.get("CLIP"), parser.get("mediapipe"), parser.get("out"), parser.get("CLIP"), every,
                                faceSize, 0.2, recipe, regressor);
  std::printf("labelled %d frames of %s into %s (%d left out: the teachers disagree or the face is tiny)\n", count.written,
              parser.get("CLIP").c_str(), parser.get("out").c_str(), count.skipped);
  return 0;
}

int runImages(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde label images",
                        "Label every photo MediaPipe ran on in IMAGE mode (reference.sh --images DIR OUT.csv: its "
                        "OUT.csv(.gz) and OUT.files.txt) with the teachers, into OUT as NAME.jpg + NAME.pts beside "
                        "index.tsv and confidence.tsv. Photos with several faces get the first.");
  parser.option("mediapipe", "CSV", "MediaPipe's CSV; its .files.txt lies beside it");
  parser.option("teacher", "FILE", "the recipe of `dde label map`", kDefaultRecipe);
  parser.option("model", "FILE", "the 2D regressor, the second teacher", "models/cpr2d.bin");
  parser.option("out", "DIR", "where the labelled photos go");
  if (auto status = parser.parse(args)) return *status;
  for (const char* required : {"mediapipe", "out"})
    if (!parser.has(required)) {
      std::cerr << "dde label images: missing option --" << required << " (see 'dde label images --help')\n";
      return 2;
    }
  const std::string csv = parser.get("mediapipe");
  fs::path files = csv;
  while (files.has_extension()) files.replace_extension();
  const auto photos = readLines(files.string() + ".files.txt");
  const auto recipe = teacher::loadRecipe(parser.get("teacher"));
  const auto regressor = regression::LandmarkModel2d::load(parser.get("model"));
  LabelWriter writer(parser.get("out"), recipe, regressor, 1e9, 0);
  std::map<std::int64_t, bool> done;
  int written = 0;
  for (const auto& row : mediapipe::readTable(csv).rows) {
    if (row.frame < 0 || row.frame >= static_cast<std::int64_t>(photos.size()) || done[row.frame]) continue;
    done[row.frame] = true;
    const cv::Mat image = cv::imread(photos[row.frame], cv::IMREAD_COLOR);
    if (image.empty()) throw std::runtime_error("cannot read the image " + photos[row.frame]);
    written += writer.write(fs::path(photos[row.frame]).stem().string(), photos[row.frame], image, row.points);
  }
  writer.finish();
  std::printf("labelled %d of %zu photos into %s\n", written, photos.size(), parser.get("out").c_str());
  return 0;
}

int runLabel(const std::vector<std::string>& args) {
  const std::string usage =
      "usage: dde label map|clips|video|images [options]   (dde label ACTION --help)\n"
      "  map     learn MediaPipe's mesh -> 68-point map on the labelled photos and measure the teachers\n"
      "  clips   label the training clips of models/teacher.yaml\n"
      "  video   label one clip MediaPipe ran on\n"
      "  images  label a folder of photos MediaPipe ran on\n";
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::cout << usage;
    return args.empty() ? 2 : 0;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "map") return runMap(rest);
  if (args[0] == "clips") return runClips(rest);
  if (args[0] == "video") return runVideo(rest);
  if (args[0] == "images") return runImages(rest);
  std::cerr << "dde label: unknown action '" << args[0] << "'\n" << usage;
  return 2;
}

}  // namespace

DDE_COMMAND(label, "teacher labels: learn and measure MediaPipe's mesh -> 68-point map, label clips and photos", runLabel);
