#include "nodes/fitting/expression_synthesis.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/face_warp.h"

namespace dde::fitting {

namespace {

constexpr double kMaxSmileJaw = 0.15;  // fitted jawOpen up to which a photo is given a smile

}  // namespace

SynthesizedFace transferExpression(const face::FaceModel& model, const FittedFace& face, const cv::Mat& gray,
                                   const Eigen::VectorXd& target, int index) {
  if (gray.type() != CV_8UC1 || gray.cols != face.imageWidth || gray.rows != face.imageHeight)
    throw std::invalid_argument("transferExpression: " + face.name + ": the image is not the fitted one");
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.identityCount());
  const Eigen::Index used = std::min<Eigen::Index>(face.identity.size(), u.size());
  u.head(used) = face.identity.head(used);

  Eigen::Matrix2Xd before, after;
  Eigen::VectorXd depthBefore, depth;
  projectMesh(model.mesh(u, face.expression), face, face.rotation, face.translation, before, depthBefore);
  projectMesh(model.mesh(u, target), face, face.rotation, face.translation, after, depth);
  // The rest of the photo stays: only the skin over what the photo shows moves.
  const FaceWarp warp = warpThroughMesh(before, after, depth, model.triangles(), gray.size());
  SynthesizedFace result;
  cv::remap(gray, result.image, warp.mapX, warp.mapY, cv::INTER_LINEAR, cv::BORDER_REPLICATE);

  result.face = face;
  result.face.name = face.name + "#expression" + std::to_string(index);
  result.face.expression = target;
  const face::LandmarkEvaluator evaluator(model, u);
  const face::Landmarks moved =
      evaluator.evaluate(target, {face.rotation, face.translation}, {face.focal, face.principalPoint}, &face.bindings);
  result.face.points = moved.image.transpose() + face.displacement;
  return result;
}

Eigen::VectorXd randomExpression(const face::FaceModel& model, const Eigen::VectorXd& fitted, std::mt19937& random,
                                 const SynthesisShapes& shapes) {
  if (!shapes.smiles && !shapes.brows) throw std::invalid_argument("randomExpression: no shapes to change");
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto weight = [&] { return 0.3 + 0.7 * unit(random); };
  auto set = [&](Eigen::VectorXd& e, const char* name, double value) {
    const int j = model.expressionIndex(name);
    if (j < 0) throw std::invalid_argument(std::string("the face model has no expression ") + name);
    e[j] = value;
  };
  Eigen::VectorXd e = fitted;
  // With both kinds: a smile alone (45%), brows alone (25%) or both (30%).
  double kind = shapes.smiles && shapes.brows ? unit(random) : shapes.smiles ? 0.0 : 1.0;
  // Smiles only on closed mouths: widening an open one stretches the teeth and the dark
  // inside of the mouth as well. A real smile lifts the cheeks: cheekSquint at half the smile.
  const double jawOpen = fitted[model.expressionIndex("jawOpen")];
  if (kind < 0.75 && jawOpen <= kMaxSmileJaw) {  // a smile, a third of them lopsided
    const double strong = weight(), weak = unit(random) < 1.0 / 3 ? strong * (0.3 + 0.6 * unit(random)) : strong;
    const bool leftStrong = unit(random) < 0.5;
    set(e, "mouthSmile_L", leftStrong ? strong : weak);
    set(e, "mouthSmile_R", leftStrong ? weak : strong);
    set(e, "cheekSquint_L", 0.5 * (leftStrong ? strong : weak));
    set(e, "cheekSquint_R", 0.5 * (leftStrong ? weak : strong));
  } else if (kind < 0.45 && shapes.brows) {
    kind = 0.5;  // an open mouth: brows in place of the smile
  }
  if (kind >= 0.45) {  // brows: raised (three in four) or lowered
    if (unit(random) < 0.75) {
      const double inner = weight(), outer = weight();
      for (const char* name : {"browInnerUp_L", "browInnerUp_R"}) set(e, name, inner);
      for (const char* name : {"browOuterUp_L", "browOuterUp_R"}) set(e, name, outer);
      for (const char* name : {"browDown_L", "browDown_R"}) set(e, name, 0);
    } else {
      const double down = weight();
      for (const char* name : {"browDown_L", "browDown_R"}) set(e, name, down);
      for (const char* name : {"browInnerUp_L", "browInnerUp_R", "browOuterUp_L", "browOuterUp_R"}) set(e, name, 0);
    }
  }
  return e;
}

cv::Mat synthesisSheet(const std::vector<const FittedFace*>& originals, const std::vector<cv::Mat>& originalImages,
                       const std::vector<SynthesizedFace>& synthesized, int columns, int cellSize) {
  const int count = static_cast<int>(std::min({originals.size(), originalImages.size(), synthesized.size()}));
  const int rows = std::max(1, (count + columns - 1) / columns);
  cv::Mat sheet(rows * cellSize, 2 * columns * cellSize, CV_8UC3, cv::Scalar(40, 40, 40));
  auto cell = [&](const cv::Mat& gray, const dataset::Landmarks& points, int column, int row) {
    const Eigen::Vector2d low = points.colwise().minCoeff().transpose(), high = points.colwise().maxCoeff().transpose();
    const Eigen::Vector2d centre = 0.5 * (low + high);
    const double side = 1.3 * (high - low).maxCoeff();
    const double scale = cellSize / side;
    const cv::Matx23d toCell(scale, 0, cellSize / 2.0 - scale * centre.x(), 0, scale, cellSize / 2.0 - scale * centre.y());
    cv::Mat warped, colour;
    cv::warpAffine(gray, warped, toCell, cv::Size(cellSize, cellSize), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::cvtColor(warped, colour, cv::COLOR_GRAY2BGR);
    for (int k = 0; k < points.rows(); ++k)
      cv::circle(colour, cv::Point2d(scale * (points(k, 0) - centre.x()) + cellSize / 2.0,
                                     scale * (points(k, 1) - centre.y()) + cellSize / 2.0),
                 2, cv::Scalar(0, 220, 0), cv::FILLED, cv::LINE_AA);
    colour.copyTo(sheet(cv::Rect(column * cellSize, row * cellSize, cellSize, cellSize)));
  };
  for (int n = 0; n < count; ++n) {
    cell(originalImages[n], originals[n]->points, 2 * (n % columns), n / columns);
    cell(synthesized[n].image, synthesized[n].face.points, 2 * (n % columns) + 1, n / columns);
  }
  return sheet;
}

}  // namespace dde::fitting
