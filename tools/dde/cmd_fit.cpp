// `dde fit`: fits the DDE unknowns (f, u; e, R, t, D) to every labelled face of a split
// (paper §4.1 "Training data preparation"), in parallel, and writes the fit cache the
// regressor's trainer reads (nodes/fitting/fit_cache.h), residual and focal-length statistics,
// and optionally a contact sheet of the fits.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "nodes/dataset/dataset.h"
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/fitting/fit_report.h"
#include "nodes/fitting/fitting.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

using Clock = std::chrono::steady_clock;

// "[#####.....]  412/1892  7.1 fits/s  ETA 3m28s" on stderr, redrawn at most 5 times a second.
class ProgressBar {
 public:
  explicit ProgressBar(std::size_t total) : total_(total), start_(Clock::now()) {}
  void advance() {
    const std::size_t done = ++done_;
    std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    if (done != total_ && now - lastDraw_ < std::chrono::milliseconds(200)) return;
    lastDraw_ = now;
    const double seconds = std::chrono::duration<double>(now - start_).count();
    const double rate = done / std::max(1e-9, seconds);
    const int eta = static_cast<int>((total_ - done) / std::max(1e-9, rate));
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(1, total_));
    std::fprintf(stderr, "\r[%s%s] %zu/%zu  %.1f fits/s  ETA %dm%02ds ", std::string(filled, '#').c_str(),
                 std::string(kWidth - filled, '.').c_str(), done, total_, rate, eta / 60, eta % 60);
    if (done == total_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  Clock::time_point start_, lastDraw_{};
  std::mutex mutex_;
};

struct Job {
  const dde::dataset::LabelledFace* face;
  bool mirrored;
};

// A face's observation as fitted: its landmarks and principal point, flipped for the mirror.
dde::fitting::Observation observationOf(const Job& job, const cv::Size& imageSize) {
  Eigen::Vector2d principal =
      job.face->principalPoint.value_or(Eigen::Vector2d(imageSize.width / 2.0, imageSize.height / 2.0));
  if (!job.mirrored) return {job.face->points, principal};
  return {dde::dataset::mirrorLandmarks(job.face->points, imageSize.width), dde::dataset::mirrorPoint(principal, imageSize.width)};
}

// One person per folder (the frames of one clip): the identity and focal length fitted jointly
// to up to `frames` of the folder's faces spread over it (the paper fits one person's photos
// with one identity), the mirrors a person of their own (the identity modes are not symmetric).
struct Person {
  Eigen::VectorXd identity;
  double focal = 0;
};
std::map<std::pair<std::string, bool>, Person> fitPeople(const dde::fitting::Fitter& fitter, const std::vector<Job>& jobs,
                                                         int frames, tbb::task_arena& arena) {
  std::map<std::pair<std::string, bool>, std::vector<const Job*>> folders;
  for (const auto& job : jobs)
    folders[{std::filesystem::path(job.face->name).parent_path().generic_string(), job.mirrored}].push_back(&job);
  std::vector<std::pair<std::pair<std::string, bool>, std::vector<const Job*>>> groups(folders.begin(), folders.end());
  std::vector<Person> people(groups.size());
  std::atomic<int> done{0};
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, groups.size(), [&](std::size_t g) {
      const auto& members = groups[g].second;
      std::vector<dde::fitting::Observation> chosen;
      const std::size_t count = std::min<std::size_t>(frames, members.size());
      for (std::size_t i = 0; i < count; ++i) {
        const Job& job = *members[i * members.size() / count];
        const cv::Mat image = cv::imread(job.face->image.string(), cv::IMREAD_GRAYSCALE);
        if (image.empty()) throw std::runtime_error(job.face->image.string() + ": cannot read the image");
        chosen.push_back(observationOf(job, image.size()));
      }
      const auto fit = fitter.fit(chosen);
      people[g] = {fit.identity, fit.focal};
      std::fprintf(stderr, "dde fit: person %d/%zu %s%s: identity and focal length %.0f px from %zu frames\n", ++done,
                   groups.size(), groups[g].first.first.c_str(), groups[g].first.second ? " (mirrored)" : "", fit.focal,
                   count);
    });
  });
  std::map<std::pair<std::string, bool>, Person> byFolder;
  for (std::size_t g = 0; g < groups.size(); ++g) byFolder[groups[g].first] = people[g];
  return byFolder;
}

int runFit(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser(
      "dde fit",
      "Fit the DDE model (focal length, identity, expression, pose, displacements) to every labelled\n"
      "face of a split and write the fit cache the regressor's trainer reads. By default each face of\n"
      "the training split is fitted twice: as photographed and mirrored (the trainer doubles its\n"
      "data with mirrored photos; the ICT identity modes are not symmetric, so the mirror gets its own\n"
      "fit). Prints residual statistics (|d_k| in pixels and % of the outer-eye-corner distance) and\n"
      "the focal-length distribution.");
  parser.option("images", "DIR", "folder of NAME.jpg + NAME.pts (+ index.tsv), searched recursively");
  parser.option("out", "CACHE", "the fit cache to write (e.g. build/faces.ddefit)");
  parser.option("model", "FILE", "face model file from `dde model build`",
                dde::face::defaultModelPath().string());
  parser.option("split", "train|validation|all", "which faces to fit", "train");
  parser.option("threads", "N", "worker threads (0: all cores)", "0");
  parser.option("limit", "N", "fit only the first N faces of the split, by name (0: all)", "0");
  parser.option("sheet", "PNG", "also write a contact sheet of fits over their photos");
  parser.option("sheet-count", "N", "faces on the sheet: two thirds spread over the residual ranking, "
                "one third the worst", "48");
  parser.flag("no-mirror", "do not fit the mirrored faces");
  parser.flag("one-identity-per-folder", "the faces of a folder are one person filmed by one camera (a clip's frames): "
              "fit its identity and focal length once, jointly on up to --person-frames of them, then each face's "
              "expression and pose with those");
  parser.option("person-frames", "N", "with --one-identity-per-folder: frames of a folder fitted jointly", "8");
  if (auto status = parser.parse(args)) return *status;
  for (const char* required : {"images", "out"}) {
    if (!parser.has(required)) {
      std::cerr << "dde fit: missing option --" << required << " (see 'dde fit --help')\n";
      return 2;
    }
  }
  const int threads = static_cast<int>(parser.integer("threads", 0, INT_MAX));
  const int limit = static_cast<int>(parser.integer("limit", 0, INT_MAX));
  const int sheetCount = static_cast<int>(parser.integer("sheet-count", 1, INT_MAX));
  const int personFrames = static_cast<int>(parser.integer("person-frames", 1, INT_MAX));
  const std::string split = parser.get("split");
  if (split != "train" && split != "validation" && split != "all") {
    std::cerr << "dde fit: --split expects train, validation or all, got '" << split << "'\n";
    return 2;
  }
  const bool mirror = !parser.has("no-mirror");

  const auto model = dde::face::FaceModel::load(parser.get("model"));
  auto load = dde::dataset::loadFolder(parser.get("images"));
  for (const auto& error : load.errors) std::cerr << "dde fit: skipped " << error << "\n";
  std::vector<dde::dataset::LabelledFace> faces =
      split == "all" ? load.faces
                     : dde::dataset::select(load.faces, split == "train" ? dde::dataset::Split::Train
                                                                         : dde::dataset::Split::Validation);
  if (limit > 0 && static_cast<int>(faces.size()) > limit) faces.resize(limit);
  if (faces.empty()) {
    std::cerr << "dde fit: no labelled faces of the " << split << " split in " << parser.get("images") << "\n";
    return 1;
  }
  std::vector<Job> jobs;
  for (const auto& face : faces) {
    jobs.push_back({&face, false});
    if (mirror) jobs.push_back({&face, true});
  }
  std::cerr << "dde fit: " << faces.size() << " faces (" << split << " split)" << (mirror ? " and their mirrors" : "")
            << ", " << jobs.size() << " fits, model " << parser.get("model") << " (" << model.identityCount()
            << " identity modes)\n";

  const dde::fitting::Fitter fitter(model);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  std::map<std::pair<std::string, bool>, Person> people;
  if (parser.has("one-identity-per-folder")) people = fitPeople(fitter, jobs, personFrames, arena);
  std::vector<dde::fitting::FittedFace> fitted(jobs.size());
  std::vector<std::string> failures(jobs.size());
  std::vector<double> fitSeconds(jobs.size(), 0);
  ProgressBar progress(jobs.size());
  const auto start = Clock::now();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, jobs.size(), 1), [&](const auto& range) {
      for (std::size_t j = range.begin(); j != range.end(); ++j) {
        const auto& [face, mirrored] = jobs[j];
        auto& out = fitted[j];
        try {
          cv::Mat image = cv::imread(face->image.string(), cv::IMREAD_COLOR);
          if (image.empty()) throw std::runtime_error("cannot read the image");
          out.name = face->name;
          out.mirrored = mirrored;
          out.image = face->image;
          out.imageWidth = image.cols;
          out.imageHeight = image.rows;
          // Without an index entry the photo is taken as uncropped: principal point at its centre.
          const auto observation = observationOf(jobs[j], image.size());
          out.points = observation.points;
          out.principalPoint = observation.principalPoint;
          const auto fitStart = Clock::now();
          dde::fitting::Fit fit;
          if (people.empty()) {
            fit = fitter.fit(observation);
          } else {
            const Person& person = people.at({std::filesystem::path(face->name).parent_path().generic_string(), mirrored});
            auto options = fitter.options();
            options.identity = person.identity;
            options.focal = person.focal;
            fit = dde::fitting::Fitter(model, options).fit(observation);
          }
          fitSeconds[j] = std::chrono::duration<double>(Clock::now() - fitStart).count();
          const auto& shape = fit.shapes.front();
          out.focal = fit.focal;
          out.identity = fit.identity;
          out.expression = shape.expression;
          out.rotation = shape.pose.rotation;
          out.translation = shape.pose.translation;
          out.displacement = shape.displacement;
          out.bindings = shape.bindings;
          out.meanResidual = shape.meanResidual;
        } catch (const std::exception& error) {
          failures[j] = face->image.string() + ": " + error.what();
        }
        progress.advance();
      }
    });
  });
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();

  dde::fitting::FitCache cache;
  cache.identityCount = model.identityCount();
  cache.expressionCount = model.expressionCount();
  std::vector<double> times;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    if (!failures[j].empty()) {
      std::cerr << "dde fit: failed " << failures[j] << "\n";
      continue;
    }
    cache.faces.push_back(std::move(fitted[j]));
    times.push_back(fitSeconds[j]);
  }
  if (cache.faces.empty()) {
    std::cerr << "dde fit: every fit failed; no cache written\n";
    return 1;
  }
  dde::fitting::saveFitCache(parser.get("out"), cache);

  const auto statistics = dde::fitting::fitStatistics(cache.faces);
  const auto time = dde::fitting::percentiles(times);
  std::printf("dde fit: wrote %s (%zu fits)\n", parser.get("out").c_str(), cache.faces.size());
  std::printf("%s", dde::fitting::describe(statistics).c_str());
  std::printf("  time per fit: median %.1f ms, mean %.1f ms, p90 %.1f ms (one thread); wall %.1f s on %d threads\n",
              1e3 * time.median, 1e3 * time.mean, 1e3 * time.p90, wall,
              threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()));

  if (parser.has("sheet")) {
    // Ranking by residual relative to the eye distance, best first.
    std::vector<const dde::fitting::FittedFace*> ranked;
    for (const auto& face : cache.faces) ranked.push_back(&face);
    auto relative = [](const dde::fitting::FittedFace* face) {
      return face->meanResidual / std::max(1e-9, dde::dataset::interOcularDistance(face->points));
    };
    std::sort(ranked.begin(), ranked.end(), [&](auto* a, auto* b) { return relative(a) < relative(b); });
    const int count = std::min<int>(sheetCount, ranked.size());
    const int worst = count / 3, spread = count - worst;
    std::vector<dde::fitting::FittedFace> shown;
    const int spreadRange = static_cast<int>(ranked.size()) - worst;
    for (int i = 0; i < spread; ++i)
      shown.push_back(*ranked[spread > 1 ? static_cast<std::size_t>(i) * (spreadRange - 1) / (spread - 1) : 0]);
    for (int i = 0; i < worst; ++i) shown.push_back(*ranked[ranked.size() - worst + i]);
    cv::Mat sheet = dde::fitting::contactSheet(model, shown);
    if (!cv::imwrite(parser.get("sheet"), sheet))
      throw std::runtime_error("cannot write the contact sheet " + parser.get("sheet"));
    std::printf("dde fit: contact sheet %s (%d fits: %d spread over the ranking best to worst, then the %d worst)\n",
                parser.get("sheet").c_str(), count, spread, worst);
  }
  return 0;
}

}  // namespace

DDE_COMMAND(fit, "fit the DDE model to labelled faces and write the trainer's fit cache", runFit);
