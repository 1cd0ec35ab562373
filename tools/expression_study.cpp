// expression_study: where the expression is lost between the labelled landmarks and the
// blendshape weights (issue #16; the figures are in docs/expressions.md).
//
//   build/expression_study photos [--sparsity W ...]  the labelled training photos that most plainly
//        smile, close their eyes or raise their brows (chosen by their labelled landmarks): the
//        landmark measure, the fitted e of the shapes that should explain it, and how much of
//        the landmarks' motion the displacements D carry instead of e, per sparsity prior w_s
//   build/expression_study photos ... --identity-prior S   the same with the fits' identity prior × S
//   build/expression_study fits CACHE [--csv OUT.csv]   per expression weight, its median, mean and
//        75th percentile over a fit cache's faces (what the regressor is trained to reproduce);
//        --csv also writes every face's weights (name, mirrored, one column per expression)
//   build/expression_study clip VIDEO OUT.csv [--model FILE] [--reg W] [--tm W] [--reg-e W] [--tm-e W]
//        [--sparsity W] [--noise F]
//        the tracker's DDE loop (mean
//        identity, no adaptation) on a clip: per frame the landmark measures, the regressed e
//        (before post-processing), the post-processed e and the displacements at the mouth
//        corners and eyelids; tools/expression_study.py joins it with MediaPipe's reference.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <numeric>
#include <optional>
#include <iostream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmark_expressions.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/fitting/fitting.h"
#include "nodes/postprocess/postprocessor.h"
#include "nodes/regression/dde_regressor.h"
#include "nodes/regression/landmark_model_2d.h"

namespace {

using namespace dde;
using Points = dataset::Landmarks;

// Landmark measures, as fractions of the outer eye-corner distance (36-45).
double iod(const Points& p) { return dataset::interOcularDistance(p); }
double mouthWidth(const Points& p) { return (p.row(48) - p.row(54)).norm() / iod(p); }
// Eye opening: mean lid distance over the eye's width (right eye 36-41, left 42-47).
double eyeOpening(const Points& p, bool left) {
  const int o = left ? 42 : 36;
  const double lids = 0.5 * ((p.row(o + 1) - p.row(o + 5)).norm() + (p.row(o + 2) - p.row(o + 4)).norm());
  return lids / (p.row(o) - p.row(o + 3)).norm();
}
// Brow height: the brows' mean distance above the line through the eye corners, over the IOD.
double browHeight(const Points& p) {
  const Eigen::Vector2d a = p.row(36), b = p.row(45);
  const Eigen::Vector2d along = (b - a).normalized(), up(along.y(), -along.x());
  double sum = 0;
  for (int k = 17; k <= 26; ++k) sum += (Eigen::Vector2d(p.row(k)) - a).dot(up);
  return sum / 10 / iod(p);
}

struct Group {
  std::string name;
  std::vector<std::string> shapes;  // the expressions that should carry it
  std::vector<int> landmarks;       // where its motion shows
};

int run_photos(const std::vector<double>& sparsities, double identityPrior) {
  const face::FaceModel model = face::FaceModel::load(face::defaultModelPath());
  const auto load = dataset::loadFolder(dataDir() / "faces");
  const auto train = dataset::select(load.faces, dataset::Split::Train);
  struct Scored { const dataset::LabelledFace* face; double smile, closed, brows; };
  std::vector<Scored> all;
  for (const auto& face : train)
    all.push_back({&face, mouthWidth(face.points), 0.5 * (eyeOpening(face.points, false) + eyeOpening(face.points, true)),
                   browHeight(face.points)});
  auto median = [](std::vector<double> v) { std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end()); return v[v.size() / 2]; };
  std::vector<double> smiles, eyes, brows;
  for (const auto& s : all) smiles.push_back(s.smile), eyes.push_back(s.closed), brows.push_back(s.brows);
  std::printf("training photos: %zu; median mouth width %.3f IOD, eye opening %.3f of the eye width, brow height %.3f IOD\n",
              all.size(), median(smiles), median(eyes), median(brows));

  // What each prior asks of a shape before it switches on, on a face of the median size: the
  // landmarks' evidence for it (the residual projected on its direction), in noise standard
  // deviations σ. The σ²·w_s prior of before: w_s·σ/(2|J_j|); λ_j = w_s·σ·|J_j|: w_s/2.
  {
    std::vector<double> sizes;
    for (const auto& face : train) sizes.push_back((face.points.colwise().maxCoeff() - face.points.colwise().minCoeff()).maxCoeff());
    const double size = median(sizes), sigma = 0.01 * size;
    const Eigen::VectorXd motion = face::expressionSparsityWeights(model, size, 1.0, 1.0);  // |J| in pixels
    const double scale = size / model.frontalLandmarkSize();
    std::printf("median face %.0f px (σ = %.1f px, %.1f px/cm); evidence a shape needs to switch on, in σ:\n", size, sigma, scale);
    for (const char* name : {"jawOpen", "mouthSmile_L", "eyeBlink_L", "browInnerUp_L", "browDown_L", "mouthPucker"}) {
      const double j = motion[model.expressionIndex(name)];
      std::printf("  %-14s |J| %5.1f px: w_s·σ² with w_s = 100: %5.1f σ; w_s·σ·|J| with w_s = %g: %.1f σ\n", name, j,
                  100 * sigma / (2 * j), fitting::FitOptions{}.expressionSparsity, fitting::FitOptions{}.expressionSparsity / 2);
    }
  }
  constexpr int kCount = 25;
  const std::vector<std::pair<Group, std::function<double(const Scored&)>>> groups = {
      {{"widest mouths (smiles)", {"mouthSmile_L", "mouthSmile_R"}, {48, 54}}, [](const Scored& s) { return s.smile; }},
      {{"most closed eyes (blinks)", {"eyeBlink_L", "eyeBlink_R"}, {37, 38, 40, 41, 43, 44, 46, 47}},
       [](const Scored& s) { return -s.closed; }},
      {{"highest brows", {"browInnerUp_L", "browInnerUp_R", "browOuterUp_L", "browOuterUp_R"}, {17, 18, 19, 20, 21, 22, 23, 24, 25, 26}},
       [](const Scored& s) { return s.brows; }},
      {{"most ordinary faces (every measure near its median)", {"mouthSmile_L", "mouthSmile_R", "eyeBlink_L", "eyeBlink_R"}, {48, 54, 37, 38, 40, 41, 43, 44, 46, 47}},
       [&](const Scored& s) {
         return -std::abs(s.smile / median(smiles) - 1) - std::abs(s.closed / median(eyes) - 1) - std::abs(s.brows / median(brows) - 1);
       }},
  };
  for (const auto& [group, key] : groups) {
    std::vector<Scored> sorted = all;
    std::sort(sorted.begin(), sorted.end(), [&](const Scored& a, const Scored& b) { return key(a) > key(b); });
    sorted.resize(kCount);
    double measure = 0;
    for (const auto& s : sorted) measure += key(s);
    std::printf("\n%s: the %d training photos (mean selection score %.3f)\n", group.name.c_str(), kCount, measure / kCount);
    for (double w : sparsities) {
      fitting::FitOptions options;
      options.expressionSparsity = w;
      options.identityPriorScale = identityPrior;
      const fitting::Fitter fitter(model, options);
      std::vector<double> weights(group.shapes.size(), 0.0);
      Eigen::VectorXd meanE = Eigen::VectorXd::Zero(face::kExpressionCount);
      double motionE = 0, motionD = 0, residual = 0;
      for (const auto& s : sorted) {
        const fitting::Fit fit = fitter.fit({s.face->points, s.face->principalPoint.value_or(Eigen::Vector2d::Zero())});
        const fitting::ShapeFit& shape = fit.shapes[0];
        meanE += shape.expression / kCount;
        for (std::size_t j = 0; j < group.shapes.size(); ++j)
          weights[j] += shape.expression[model.expressionIndex(group.shapes[j])] / kCount;
        // The expression's share of these landmarks' placement: the motion e causes there
        // (projection with e against with e = 0, same pose) beside |D| there.
        const face::LandmarkEvaluator user(model, fit.identity);
        const face::Camera camera{fit.focal, s.face->principalPoint.value_or(Eigen::Vector2d::Zero())};
        const auto withE = user.evaluate(shape.expression, shape.pose, camera, &shape.bindings);
        const auto without = user.evaluate(Eigen::VectorXd::Zero(face::kExpressionCount), shape.pose, camera, &shape.bindings);
        const double scale = iod(s.face->points);
        for (int k : group.landmarks) {
          motionE += (withE.image.col(k) - without.image.col(k)).norm() / scale / (group.landmarks.size() * kCount);
          motionD += shape.displacement.row(k).norm() / scale / (group.landmarks.size() * kCount);
        }
        residual += shape.meanResidual / scale / kCount;
      }
      std::printf("  w_s = %-6g", w);
      for (std::size_t j = 0; j < group.shapes.size(); ++j) std::printf(" %s %.3f", group.shapes[j].c_str(), weights[j]);
      std::printf(" | at its landmarks: e moves %.4f IOD, |D| %.4f IOD | mean residual %.4f IOD\n", motionE, motionD, residual);
      std::vector<int> order(face::kExpressionCount);
      std::iota(order.begin(), order.end(), 0);
      std::partial_sort(order.begin(), order.begin() + 6, order.end(), [&](int a, int b) { return meanE[a] > meanE[b]; });
      std::printf("    sum of e %.2f; strongest:", meanE.sum());
      for (int j = 0; j < 6; ++j) std::printf(" %s %.2f", model.expressionNames()[order[j]].c_str(), meanE[order[j]]);
      std::printf("\n");
    }
  }
  return 0;
}

int run_clip(const std::string& video, const std::string& out, const std::string& modelFile,
             const postprocess::PostProcessOptions& options) {
  const face::FaceModel model = face::FaceModel::load(face::defaultModelPath());
  const regression::DdeModel dde = regression::DdeModel::load(modelFile, &model);
  const regression::LandmarkModel2d cpr = regression::LandmarkModel2d::load("models/cpr2d.bin");
  const detection::ViolaJonesDetector detector;
  const fitting::Fitter fitter(model);
  auto user = std::make_shared<const face::LandmarkEvaluator>(model, Eigen::VectorXd::Zero(model.identityCount()));
  const postprocess::PostProcessor post(*user, options);
  cv::VideoCapture capture(video);
  if (!capture.isOpened()) throw std::runtime_error("cannot open " + video);
  std::FILE* csv = std::fopen(out.c_str(), "w");
  if (!csv) throw std::runtime_error("cannot write " + out);
  const std::vector<std::string>& names = model.expressionNames();
  std::fprintf(csv, "frame,mouth_width,eye_open_r,eye_open_l,brow_height,d_mouth,d_lids");
  for (const auto& n : names) std::fprintf(csv, ",raw_%s", n.c_str());
  for (const auto& n : names) std::fprintf(csv, ",post_%s", n.c_str());
  std::fprintf(csv, "\n");
  std::optional<tracking::ShapeVector> previous, beforePrevious;
  cv::Mat frame, gray;
  for (int index = 0; capture.read(frame); ++index) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
    const face::Camera camera{static_cast<double>(gray.cols), {0.5 * (gray.cols - 1), 0.5 * (gray.rows - 1)}};
    if (!previous) {
      const auto boxes = detector.detect(gray);
      if (boxes.empty()) continue;
      const auto points = cpr.predictReboxed(gray, boxes[0].box, 2, 5);
      const auto fit = fitter.fitShape({points, camera.principalPoint}, user->identity(), camera.focal);
      previous = tracking::toShapeVector(fit);
    }
    const auto regressed = dde.regress(gray, *previous, user, camera, -1, -1, false);
    const auto bindings = user->bindings(regressed.shape.expression, regressed.shape.pose, camera);
    const auto result = post.process(regressed.shape, regressed.landmarks, camera, bindings, &*previous,
                                     beforePrevious ? &*beforePrevious : nullptr);
    beforePrevious = previous;
    previous = result.shape;
    const Points p = regressed.landmarks.transpose();
    const double scale = iod(p);
    // D along the mouth axis at the corners (outwards positive) and across the lids (closing positive).
    const Eigen::Vector2d axis = (p.row(54) - p.row(48)).normalized();
    const Eigen::Matrix2Xd& d = result.shape.displacements;
    const double dMouth = (d.col(54).dot(axis) - d.col(48).dot(axis)) / 2 / scale;
    const Eigen::Vector2d down(-axis.y(), axis.x());
    double dLids = 0;
    for (int k : {37, 38, 43, 44}) dLids += d.col(k).dot(down) / 4 / scale;
    for (int k : {40, 41, 46, 47}) dLids -= d.col(k).dot(down) / 4 / scale;
    std::fprintf(csv, "%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", index, mouthWidth(p), eyeOpening(p, false), eyeOpening(p, true),
                 browHeight(p), dMouth, dLids);
    for (const auto& n : names) std::fprintf(csv, ",%.4f", regressed.shape.expression[model.expressionIndex(n)]);
    for (const auto& n : names) std::fprintf(csv, ",%.4f", result.shape.expression[model.expressionIndex(n)]);
    std::fprintf(csv, "\n");
    if (index % 100 == 0) std::fprintf(stderr, "\rframe %d", index);
  }
  std::fprintf(stderr, "\n");
  std::fclose(csv);
  return 0;
}

}  // namespace

// Per expression weight, its distribution over a fit cache's faces: the regressor learns their
// conditional mean, so a weight whose mean lies far above its median comes out on calm faces.
int run_fits(const std::string& file, const std::string& csv) {
  const auto cache = fitting::loadFitCache(file);
  const face::FaceModel model = face::FaceModel::load(face::defaultModelPath());
  if (cache.faces.empty() || cache.expressionCount != model.expressionCount())
    throw std::runtime_error(file + ": expected fitted faces with the face model's " +
                             std::to_string(model.expressionCount()) + " expression weights");
  std::printf("%zu fitted faces: per expression weight, median / mean / 75th percentile\n", cache.faces.size());
  for (int j = 0; j < cache.expressionCount; ++j) {
    std::vector<double> v;
    for (const auto& f : cache.faces) v.push_back(f.expression[j]);
    std::sort(v.begin(), v.end());
    if (v.back() <= 0) continue;  // held at 0 in every fit
    const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
    std::printf("  %-18s %.3f / %.3f / %.3f\n", model.expressionNames()[j].c_str(), v[v.size() / 2], mean, v[3 * v.size() / 4]);
  }
  if (csv.empty()) return 0;
  std::FILE* out = std::fopen(csv.c_str(), "w");
  if (!out) throw std::runtime_error("cannot write " + csv);
  std::fprintf(out, "name,mirrored");
  for (const auto& name : model.expressionNames()) std::fprintf(out, ",%s", name.c_str());
  std::fprintf(out, "\n");
  for (const auto& f : cache.faces) {
    std::fprintf(out, "%s,%d", f.name.c_str(), f.mirrored ? 1 : 0);
    for (int j = 0; j < cache.expressionCount; ++j) std::fprintf(out, ",%.4f", f.expression[j]);
    std::fprintf(out, "\n");
  }
  std::fclose(out);
  std::printf("wrote every face's expression weights to %s\n", csv.c_str());
  return 0;
}

int main(int argc, char** argv) {
  try {
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (args.size() == 2 && args[0] == "fits") return run_fits(args[1], "");
    if (args.size() == 4 && args[0] == "fits" && args[2] == "--csv") return run_fits(args[1], args[3]);
    if (!args.empty() && args[0] == "photos") {
      std::vector<double> sparsities;
      double identityPrior = 1;
      for (std::size_t i = 1; i + 1 < args.size(); i += 2) {
        if (args[i] == "--sparsity") sparsities.push_back(std::stod(args[i + 1]));
        else if (args[i] == "--identity-prior") identityPrior = std::stod(args[i + 1]);
        else throw std::runtime_error("unknown option " + args[i]);
      }
      if (sparsities.empty()) sparsities = {100, 10, 1};
      return run_photos(sparsities, identityPrior);
    }
    if (args.size() >= 3 && args[0] == "clip") {
      std::string model = "models/dde.bin";
      postprocess::PostProcessOptions options;
      for (std::size_t i = 3; i + 1 < args.size(); i += 2) {
        const std::string& key = args[i];
        if (key == "--model") model = args[i + 1];
        else if (key == "--reg") options.regularizationWeight = std::stod(args[i + 1]);
        else if (key == "--tm") options.temporalWeight = std::stod(args[i + 1]);
        else if (key == "--reg-e") options.expressionRegularizationWeight = std::stod(args[i + 1]);
        else if (key == "--tm-e") options.expressionTemporalWeight = std::stod(args[i + 1]);
        else if (key == "--sparsity") options.expressionSparsity = std::stod(args[i + 1]);
        else if (key == "--noise") options.noiseFraction = std::stod(args[i + 1]);
        else throw std::runtime_error("unknown option " + key);
      }
      return run_clip(args[1], args[2], model, options);
    }
    std::cerr << "usage: expression_study photos [--sparsity W ...] [--identity-prior S] | fits CACHE [--csv OUT.csv] | clip VIDEO OUT.csv [--model FILE] [--reg W] "
                 "[--tm W] [--reg-e W] [--tm-e W] [--sparsity W] [--noise F]\n";
    return 2;
  } catch (const std::exception& error) {
    std::cerr << "expression_study: " << error.what() << "\n";
    return 1;
  }
}
