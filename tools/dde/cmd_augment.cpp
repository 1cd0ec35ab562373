// `dde augment`: writes the synthesized training faces a training configuration's
// `synthesis:` section asks for (3D face profiling, photometric and occluded copies,
// nodes/training/training_synthesis.h) as labelled faces (NAME.jpg + NAME.pts, loadable by
// `dde eval --images`), with a contact sheet of photos beside their copies to look at.
// `dde train` makes the same copies in memory; this command is for looking at them.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "nodes/face_model/face_model.h"
#include "nodes/fitting/expression_synthesis.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/training/dde_trainer.h"
#include "nodes/training/landmark_trainer_2d.h"
#include "nodes/training/training_synthesis.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

namespace fs = std::filesystem;
using namespace dde;

int runAugment(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde augment",
                        "Write the synthesized training faces that a training configuration's `synthesis:` section "
                        "asks for (profiles: the head turned through its fitted 3D face, up to max_yaw / max_pitch "
                        "degrees; photometric: other light, blur, noise and compression; occlusions: a block over "
                        "part of the face), made from the fitted photos of a fit cache, as OUT/NAME.jpg + "
                        "OUT/NAME.pts, and a contact sheet of photos beside their copies.");
  parser.option("config", "FILE", "training configuration with a synthesis section (models/cpr2d.yaml, models/dde.yaml)",
                "models/cpr2d.yaml");
  parser.option("fits", "CACHE", "fit cache of the faces (from `dde fit`)", "build/train.ddefit");
  parser.option("out", "DIR", "where the faces go");
  parser.option("sheet", "IMAGE", "contact sheet (.jpg or .png; default OUT/contact_sheet.jpg)");
  parser.option("faces", "N", "synthesize from the first N fitted faces only (default: all)");
  parser.option("face-model", "FILE", "face model (default: the one `dde model build` wrote)", "");
  if (auto status = parser.parse(args)) return *status;
  if (!parser.has("out")) {
    std::cerr << "dde augment: --out is required\n" << parser.help();
    return 2;
  }
  const std::string configFile = parser.get("config");
  const std::string kind = regression::TrainingConfigReader(configFile).modelKind();
  regression::SynthesisCounts counts;
  if (kind == "landmarks2d") counts = regression::loadLandmarkTrainingConfig(configFile).synthesis;
  else if (kind == "dde") counts = regression::loadDdeTrainingConfig(configFile).copies;
  else throw std::runtime_error(configFile + ": model: expected landmarks2d or dde (a configuration with a synthesis section)");
  if (counts.copiesPerFace() == 0)
    throw std::runtime_error(configFile + ": synthesis: profiles, photometric and occlusions are all 0; nothing to write");

  fitting::FitCache fits = fitting::loadFitCache(parser.get("fits"));
  if (parser.has("faces")) {
    const long long count = parser.integer("faces", 1);
    if (static_cast<std::size_t>(count) < fits.faces.size()) fits.faces.resize(static_cast<std::size_t>(count));
  }
  const std::string faceModelPath = parser.get("face-model");
  const face::FaceModel model = face::FaceModel::load(faceModelPath.empty() ? face::defaultModelPath() : fs::path(faceModelPath));

  const auto start = std::chrono::steady_clock::now();
  std::vector<cv::Mat> images;
  for (const auto& face : fits.faces) images.push_back(fitting::fittedImage(face, parser.get("fits")));
  std::fprintf(stderr, "[augment] %zu fitted faces x (%d turned + %d photometric + %d occluded)\n", fits.faces.size(),
               counts.profiles, counts.photometric, counts.occlusions);
  const auto made = regression::synthesizeCopies(model, fits.faces, images, counts);

  const fs::path out = parser.get("out");
  const int copies = counts.copiesPerFace();
  for (std::size_t n = 0; n < made.size(); ++n) {
    std::string name = made[n].face.name;
    if (fits.faces[n / copies].mirrored) name += "#mirrored";  // keep a photo's and its mirror's copies apart
    const fs::path base = out / name;
    fs::create_directories(base.parent_path());
    if (!cv::imwrite(base.string() + ".jpg", made[n].image, {cv::IMWRITE_JPEG_QUALITY, 95}))
      throw std::runtime_error("cannot write " + base.string() + ".jpg");
    dataset::writePts(base.string() + ".pts", made[n].face.points);
    if ((n + 1) % 100 == 0 || n + 1 == made.size()) std::fprintf(stderr, "\r[augment] written %zu/%zu", n + 1, made.size());
  }
  std::fprintf(stderr, "\n");

  // The sheet: 24 pairs spread over the faces, each kind of copy in turn.
  std::vector<const fitting::FittedFace*> shown;
  std::vector<cv::Mat> shownImages;
  std::vector<fitting::SynthesizedFace> shownCopies;
  const std::size_t stride = std::max<std::size_t>(1, made.size() / 24);
  for (std::size_t n = 0; n < made.size() && shown.size() < 24; n += stride + (stride % copies == 0 ? 1 : 0)) {
    shown.push_back(&fits.faces[n / copies]);
    shownImages.push_back(images[n / copies]);
    shownCopies.push_back(made[n]);
  }
  const std::string sheet = parser.has("sheet") ? parser.get("sheet") : (out / "contact_sheet.jpg").string();
  if (!cv::imwrite(sheet, fitting::synthesisSheet(shown, shownImages, shownCopies)))
    throw std::runtime_error("cannot write the contact sheet " + sheet);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %zu synthesized faces to %s and the contact sheet %s (%.0f s)\n", made.size(), out.string().c_str(),
              sheet.c_str(), seconds);
  return 0;
}

}  // namespace

DDE_COMMAND(augment, "write the synthesized training faces a training configuration asks for, with a contact sheet", runAugment);
