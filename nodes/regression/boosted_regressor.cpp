#include "nodes/regression/boosted_regressor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

namespace dde::regression {

Eigen::VectorXf Stage::coefficients(const float* intensities) const {
  const Eigen::Index width = outputs.cols();
  const int binCount = bins();
  Eigen::VectorXf sum = Eigen::VectorXf::Zero(width);
  float* total = sum.data();
  const int learners = learnerCount();
  if (codes_.empty()) {
    for (int f = 0; f < learners; ++f) {
      const float* row = outputs.data() + (static_cast<Eigen::Index>(f) * binCount + bin(f, intensities)) * width;
      for (Eigen::Index c = 0; c < width; ++c) total[c] += row[c];
    }
    return sum;
  }
  // All bins first, then the rows with a prefetch a few ferns ahead: the time goes into
  // waiting for rows (one random row of each fern's table), not into adding them.
  constexpr std::size_t kAhead = 8;
  thread_local std::vector<const std::int16_t*> rows;
  const auto count = static_cast<std::size_t>(learners);
  rows.resize(count);
  for (std::size_t f = 0; f < count; ++f)
    rows[f] = codes_.data() + (static_cast<Eigen::Index>(f) * binCount + bin(static_cast<int>(f), intensities)) * width;
  for (std::size_t f = 0; f < std::min(kAhead, count); ++f) __builtin_prefetch(rows[f]);
  for (std::size_t f = 0; f < count; ++f) {
    if (f + kAhead < count) {
      __builtin_prefetch(rows[f + kAhead]);
      __builtin_prefetch(rows[f + kAhead] + width - 1);  // a row may straddle two cache lines
    }
    const std::int16_t* code = rows[f];
    const float scale = codeScales_[f];
    for (Eigen::Index c = 0; c < width; ++c) total[c] += scale * static_cast<float>(code[c]);
  }
  return sum;
}

namespace {
// The scale quantiseFernOutputs used for one fern's rows.
float fernScale(const Eigen::Ref<const OutputRows>& rows, OutputCoding coding) {
  const float peak = rows.cwiseAbs().maxCoeff();
  return peak > 0 ? peak / (coding == OutputCoding::Int16 ? 32767.0f : 127.0f) : 1.0f;
}
}  // namespace

void Stage::pack(OutputCoding coding) {
  codes_.clear();
  codeScales_.clear();
  if (coding == OutputCoding::Float32 || outputs.size() == 0) return;
  const int binCount = bins();
  codes_.resize(static_cast<std::size_t>(outputs.size()));
  codeScales_.resize(static_cast<std::size_t>(learnerCount()));
  for (std::size_t f = 0; f < codeScales_.size(); ++f) {
    const auto rows = outputs.middleRows(static_cast<Eigen::Index>(f) * binCount, binCount);
    const float scale = codeScales_[f] = fernScale(rows, coding);
    std::int16_t* code = codes_.data() + static_cast<Eigen::Index>(f) * binCount * outputs.cols();
    for (Eigen::Index r = 0; r < rows.rows(); ++r)
      for (Eigen::Index c = 0; c < rows.cols(); ++c)
        *code++ = static_cast<std::int16_t>(std::lround(rows(r, c) / scale));
  }
}

Eigen::VectorXd Stage::apply(const cv::Mat& gray, const ShapePlacement& placement,
                             const Eigen::VectorXd& estimate, std::vector<float>& scratch) const {
  scratch.resize(features.size());
  features.read(gray, placement.anchors(estimate), scratch.data());
  const Eigen::VectorXd local = (basis * coefficients(scratch.data())).cast<double>();
  return estimate + placement.fromLocal(estimate, local);
}

Eigen::VectorXd BoostedRegressor::apply(const cv::Mat& gray, const ShapePlacement& placement,
                                        Eigen::VectorXd estimate, int stageCount) const {
  return applyAll(gray, {&placement}, {std::move(estimate)}, stageCount).front();
}

std::vector<Eigen::VectorXd> BoostedRegressor::applyAll(const cv::Mat& gray,
                                                        const std::vector<const ShapePlacement*>& placements,
                                                        std::vector<Eigen::VectorXd> estimates, int stageCount,
                                                        bool parallel) const {
  if (placements.size() != estimates.size()) throw std::invalid_argument("one placement per estimate");
  const std::size_t count = stageCount < 0 ? stages.size() : std::min(stages.size(), static_cast<std::size_t>(stageCount));
  std::vector<std::vector<float>> scratch(estimates.size());
  for (std::size_t s = 0; s < count; ++s) {
    auto run = [&](std::size_t i) { estimates[i] = stages[s].apply(gray, *placements[i], estimates[i], scratch[i]); };
    if (parallel && estimates.size() > 1)
      tbb::parallel_for(std::size_t{0}, estimates.size(), run);
    else
      for (std::size_t i = 0; i < estimates.size(); ++i) run(i);
  }
  return estimates;
}

void quantiseFernOutputs(Eigen::Ref<OutputRows> rows, OutputCoding coding) {
  if (coding == OutputCoding::Float32) return;
  const float scale = fernScale(rows, coding);
  rows = ((rows / scale).array().round() * scale).matrix();
}

namespace {

constexpr std::uint8_t kTreeStage = 0x80;  // flag in a stage's depth byte: its learners are trees

template <class Code>
void writeCoded(BinaryWriter& out, const OutputRows& outputs, int ferns, int bins, OutputCoding coding) {
  const int width = static_cast<int>(outputs.cols());
  for (int f = 0; f < ferns; ++f) {
    const auto rows = outputs.middleRows(static_cast<Eigen::Index>(f) * bins, bins);
    const float scale = fernScale(rows, coding);
    out.put(scale);
    for (int b = 0; b < bins; ++b)
      for (int c = 0; c < width; ++c) out.put(static_cast<Code>(std::lround(rows(b, c) / scale)));
  }
}

template <class Code>
void readCoded(BinaryReader& in, OutputRows& outputs, int ferns, int bins) {
  for (int f = 0; f < ferns; ++f) {
    const float scale = in.get<float>("fern output scale");
    for (int b = 0; b < bins; ++b)
      for (int c = 0; c < outputs.cols(); ++c)
        outputs(static_cast<Eigen::Index>(f) * bins + b, c) = scale * static_cast<float>(in.get<Code>("fern output"));
  }
}

void writeMatrix(BinaryWriter& out, const Eigen::MatrixXf& m) {
  out.put<std::uint32_t>(static_cast<std::uint32_t>(m.rows()));
  out.put<std::uint32_t>(static_cast<std::uint32_t>(m.cols()));
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) out.put(m(r, c));
}

Eigen::MatrixXf readMatrix(BinaryReader& in, const char* what, int expectedRows) {
  const auto rows = in.get<std::uint32_t>(what), cols = in.get<std::uint32_t>(what);
  if (static_cast<int>(rows) != expectedRows || cols > rows)
    in.fail(std::string("bad shape of ") + what);
  in.expect(std::uint64_t{rows} * cols, sizeof(float), what);
  Eigen::MatrixXf m(rows, cols);
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) m(r, c) = in.get<float>(what);
  return m;
}

}  // namespace

void BoostedRegressor::save(BinaryWriter& out) const {
  out.put<std::uint32_t>(targetDimension);
  out.put<std::uint32_t>(anchorCount);
  out.put(coding);
  out.put<std::uint32_t>(static_cast<std::uint32_t>(stages.size()));
  for (const auto& stage : stages) {
    stage.features.save(out);
    writeMatrix(out, stage.basis);
    // The depth byte carries kTreeStage when the learners are trees (files of ferns only,
    // written before trees existed, read as they always did).
    out.put<std::uint8_t>(static_cast<std::uint8_t>(stage.depth | (stage.trees.empty() ? 0 : kTreeStage)));
    out.put<std::uint32_t>(static_cast<std::uint32_t>(stage.learnerCount()));
    auto putTest = [&](const PixelTest& test) {
      out.put(test.first);
      out.put(test.second);
      out.put(test.threshold);
    };
    for (const auto& fern : stage.ferns)
      for (const auto& test : fern.tests) putTest(test);
    for (const auto& tree : stage.trees)
      for (const auto& test : tree.nodes) putTest(test);
    const int ferns = stage.learnerCount();
    switch (coding) {
      case OutputCoding::Float32:
        for (Eigen::Index r = 0; r < stage.outputs.rows(); ++r)
          for (Eigen::Index c = 0; c < stage.outputs.cols(); ++c) out.put(stage.outputs(r, c));
        break;
      case OutputCoding::Int16: writeCoded<std::int16_t>(out, stage.outputs, ferns, stage.bins(), coding); break;
      case OutputCoding::Int8: writeCoded<std::int8_t>(out, stage.outputs, ferns, stage.bins(), coding); break;
    }
  }
}

BoostedRegressor BoostedRegressor::load(BinaryReader& in) {
  BoostedRegressor regressor;
  regressor.targetDimension = static_cast<int>(in.get<std::uint32_t>("target dimension"));
  regressor.anchorCount = static_cast<int>(in.get<std::uint32_t>("anchor count"));
  regressor.coding = in.get<OutputCoding>("output coding");
  if (regressor.targetDimension <= 0 || regressor.targetDimension > 100000 || regressor.anchorCount < 3 ||
      regressor.anchorCount > 256)
    in.fail("implausible regressor dimensions");
  if (regressor.coding != OutputCoding::Float32 && regressor.coding != OutputCoding::Int16 &&
      regressor.coding != OutputCoding::Int8)
    in.fail("unknown output coding");
  const auto stageCount = in.get<std::uint32_t>("stage count");
  if (stageCount > 1000) in.fail("implausible stage count");
  regressor.stages.resize(stageCount);
  for (auto& stage : regressor.stages) {
    stage.features = TriangleIndexedFeatures::load(in, regressor.anchorCount);
    stage.basis = readMatrix(in, "stage basis", regressor.targetDimension);
    const auto depthByte = in.get<std::uint8_t>("fern depth");
    const bool trees = depthByte & kTreeStage;
    stage.depth = depthByte & ~kTreeStage;
    if (stage.depth < 1 || stage.depth > 12) in.fail("implausible fern depth");
    const auto fernCount = in.get<std::uint32_t>("fern count");
    if (fernCount > 100000) in.fail("implausible fern count");
    auto getTest = [&](PixelTest& test) {
      test.first = in.get<std::uint16_t>("pixel test");
      test.second = in.get<std::uint16_t>("pixel test");
      test.threshold = in.get<float>("pixel test threshold");
      if (test.first >= stage.features.size() || test.second >= stage.features.size())
        in.fail("pixel test refers to a missing feature point");
    };
    if (trees) {
      stage.trees.resize(fernCount);
      for (auto& tree : stage.trees) {
        tree.nodes.resize(static_cast<std::size_t>(stage.bins() - 1));
        for (auto& test : tree.nodes) getTest(test);
      }
    } else {
      stage.ferns.resize(fernCount);
      for (auto& fern : stage.ferns) {
        fern.tests.resize(stage.depth);
        for (auto& test : fern.tests) getTest(test);
      }
    }
    const std::size_t codeSize = regressor.coding == OutputCoding::Float32 ? 4 : regressor.coding == OutputCoding::Int16 ? 2 : 1;
    in.expect(std::uint64_t{fernCount} * stage.bins() * static_cast<std::uint64_t>(stage.basis.cols()), codeSize, "fern output");
    stage.outputs.resize(static_cast<Eigen::Index>(fernCount) * stage.bins(), stage.basis.cols());
    switch (regressor.coding) {
      case OutputCoding::Float32:
        for (Eigen::Index r = 0; r < stage.outputs.rows(); ++r)
          for (Eigen::Index c = 0; c < stage.outputs.cols(); ++c) stage.outputs(r, c) = in.get<float>("fern output");
        break;
      case OutputCoding::Int16: readCoded<std::int16_t>(in, stage.outputs, fernCount, stage.bins()); break;
      case OutputCoding::Int8: readCoded<std::int8_t>(in, stage.outputs, fernCount, stage.bins()); break;
    }
    stage.pack(regressor.coding);
  }
  return regressor;
}

}  // namespace dde::regression
