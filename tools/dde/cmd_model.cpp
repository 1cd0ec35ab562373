// `dde model build`: turns the ICT-FaceKit folder and the landmark offsets learnt from the
// training fits into the binary face model file that every face-model user loads
// (nodes/face_model). `dde model offsets`: those offsets from a fit cache. `dde model info`:
// what a model file holds.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmark_offsets.h"
#include "nodes/fitting/fit_cache.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

using dde::face::FaceModel;

// The paper kept 75 identity "knobs" (§6); measured with `dde model build` on ICT Face Model
// Light, the first 75 of its 100 modes explain 99.2% of the identity variance of the 68
// landmark vertices (50: 97.7%, 30: 94.5%; `dde model info` prints the table).
constexpr int kDefaultIdentityCount = 75;

void printProgress(int done, int total) {
  constexpr int width = 40;
  const int filled = width * done / total;
  static int shown = -1;  // redraw only when the bar grows
  if (filled == shown && done != total) return;
  shown = filled;
  std::fprintf(stderr, "\rreading ICT-FaceKit [%s%s] %d/%d", std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), done, total);
  if (done == total) std::fputc('\n', stderr);
}

void printVarianceTable(const FaceModel& model) {
  const auto& explained = model.landmarkVarianceExplained();
  if (explained.empty()) return;
  std::cout << "identity variance of the 68 landmarks explained by the first N modes:\n";
  for (int n : {5, 10, 20, 30, 40, 50, 75, 100})
    if (n <= static_cast<int>(explained.size()))
      std::printf("  N = %3d: %6.2f%%\n", n, 100.0 * explained[n - 1]);
}

int runBuild(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde model build",
                             "Build the binary face model from the ICT-FaceKit folder.");
  parser.option("data", "DIR", "ICT-FaceKit folder (this project's ict-face-model or ICT's FaceXModel)",
                dde::face::defaultIctFolder().string());
  parser.option("out", "FILE", "model file to write", dde::face::defaultModelPath().string());
  parser.option("identities", "N", "identity modes to keep, 1-100", std::to_string(kDefaultIdentityCount));
  parser.option("landmark-offsets", "FILE",
                "where the labellers place the landmarks beside the model's vertices (from `dde model offsets`; "
                "empty: none)",
                "models/landmark_offsets.txt");
  if (auto status = parser.parse(args)) return *status;
  const int identities = static_cast<int>(parser.integer("identities", 1, 100));
  const auto start = std::chrono::steady_clock::now();
  FaceModel model = FaceModel::build(parser.get("data"), identities, printProgress);
  if (!parser.get("landmark-offsets").empty())
    model.setLandmarkOffsets(dde::face::readLandmarkOffsets(parser.get("landmark-offsets")));
  model.save(parser.get("out"));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s: %d vertices, %lld triangles, %d identity modes, %d expressions (%.1f MB, %.1f s)\n",
              parser.get("out").c_str(), model.vertexCount(), static_cast<long long>(model.triangles().cols()),
              model.identityCount(), model.expressionCount(),
              std::filesystem::file_size(parser.get("out")) / 1e6, seconds);
  printVarianceTable(model);
  return 0;
}

int runOffsets(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde model offsets",
                             "Learn where the labellers place each internal landmark beside the face model's vertex: "
                             "the model's offsets plus the median, over the fits of a fit cache, of the labelled "
                             "point minus the fit without expression, in model space, for `dde model build "
                             "--landmark-offsets`. models/landmark_offsets.txt is one round, from fits made "
                             "without offsets; fits made with them would move them further.");
  parser.option("fits", "CACHE", "fit cache of the train split (from `dde fit` with --model)", "build/train.ddefit");
  parser.option("model", "FILE", "the face model the fits were made with", dde::face::defaultModelPath().string());
  parser.option("out", "FILE", "offsets file to write", "models/landmark_offsets.txt");
  if (auto status = parser.parse(args)) return *status;
  const FaceModel model = FaceModel::load(parser.get("model"));
  const auto cache = dde::fitting::loadFitCache(parser.get("fits"));
  const Eigen::Matrix3Xd offsets = dde::fitting::medianLandmarkOffsets(model, cache);
  const Eigen::Matrix3Xd change = offsets - model.landmarkOffsets();
  dde::face::writeLandmarkOffsets(
      parser.get("out"), offsets,
      "Where the labellers place each iBUG landmark beside the face model's vertex (model space, cm;\n"
      "FaceModel::landmarkOffsets): k x y z. Written by\n"
      "  dde model offsets --fits " + parser.get("fits") + "\n"
      "from " + std::to_string(cache.faces.size()) + " fits (models/dde.yaml says how they were made).");
  constexpr double kInternal = dde::face::kLandmarkCount - dde::face::kContourLandmarkCount;
  std::printf("wrote %s: mean offset %.3f cm, largest %.3f cm; changed by %.4f cm on average (largest %.4f) "
              "from the model's\n",
              parser.get("out").c_str(), offsets.colwise().norm().sum() / kInternal, offsets.colwise().norm().maxCoeff(),
              change.colwise().norm().sum() / kInternal, change.colwise().norm().maxCoeff());
  return 0;
}

int runInfo(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde model info", "Print what a face model file holds.");
  parser.option("model", "FILE", "model file", dde::face::defaultModelPath().string());
  if (auto status = parser.parse(args)) return *status;
  const auto start = std::chrono::steady_clock::now();
  const FaceModel model = FaceModel::load(parser.get("model"));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::size_t candidates = 0;
  for (const auto& line : model.contourLines()) candidates += line.vertices.size();
  std::printf("%s (%.1f MB, loaded in %.0f ms)\n", parser.get("model").c_str(),
              std::filesystem::file_size(parser.get("model")) / 1e6, ms);
  std::printf("  %d face-area vertices, %lld triangles\n", model.vertexCount(),
              static_cast<long long>(model.triangles().cols()));
  std::printf("  %d identity modes, %d expressions\n", model.identityCount(), model.expressionCount());
  std::printf("  %zu contour lines, %zu candidate vertices\n", model.contourLines().size(), candidates);
  const Eigen::Matrix3Xd& offsets = model.landmarkOffsets();
  std::printf("  landmark offsets (labelling convention): mean %.3f cm over the internal landmarks, largest %.3f cm\n",
              offsets.colwise().norm().sum() / (dde::face::kLandmarkCount - dde::face::kContourLandmarkCount),
              offsets.colwise().norm().maxCoeff());
  std::printf("  contour fractions:");
  for (double f : model.contourFractions()) std::printf(" %.3f", f);
  std::printf("\n");
  printVarianceTable(model);
  return 0;
}

int runModel(const std::vector<std::string>& args) {
  const std::string usage =
      "Usage: dde model build [--data DIR] [--out FILE] [--identities N] [--landmark-offsets FILE]\n"
      "       dde model offsets [--fits CACHE] [--model FILE] [--out FILE]\n"
      "       dde model info [--model FILE]\n"
      "Build the binary face model from ICT-FaceKit, learn its landmark offsets from fits, or describe a model file.\n";
  if (args.empty()) {
    std::cerr << usage;
    return 2;
  }
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (args[0] == "build") return runBuild(rest);
  if (args[0] == "offsets") return runOffsets(rest);
  if (args[0] == "info") return runInfo(rest);
  if (args[0] == "--help" || args[0] == "-h") {
    std::cout << usage;
    return 0;
  }
  std::cerr << "dde model: unknown action '" << args[0] << "' (expected build, offsets or info)\n" << usage;
  return 2;
}

}  // namespace

DDE_COMMAND(model, "build the face model file from ICT-FaceKit, learn its landmark offsets, or describe one", runModel);
