// Trains the DDE regressor (paper §4.1 "Training pair construction" and "Training") from the
// fit cache of `dde fit`: per fitted face (photo or mirror) the guess-truth pairs of the
// paper's five classes, then the generic boosted trainer with per-stage checkpoints.
//
// Classes (counts and magnitudes from the configuration, models/dde.yaml); every guess takes
// its displacements D^r from a random other face (rescaled to this face's pixels per cm):
//   rotation    guess R = exp(Δω)·R^g, Δω ~ N(0, rotation_sigma²) per axis
//   translation guess t = t^g + Δt, Δt_xy ~ N(0, translation_sigma²) cm, t_z·exp(N(0, depth_sigma²))
//   expression  guess e = e^g of a random other face
//   identity    u = u^g of a random other face for both guess and truth
//   camera      f = f^g·exp(N(0, focal_sigma²)) for both guess and truth
// The vertex choice v_k of a pair is computed from its guess and stays fixed; the truth's
// displacements are always recomputed for the pair's (u, f, v_k) so that the truth's landmarks
// are exactly the labelled ones (for the identity and camera classes this is the paper's
// "recomputed displacements"; for the others it only differs where v_k changed).
//
// Displacement stages (refinement.displacement_stages; not in the paper, measured in
// models/dde.md): after the regressor's stages, further stages are trained whose truth keeps
// each pair's current (e, R, t) and takes the displacements that reach the labelled
// landmarks from there. Errors of the regressed e and pose (an expression-identity ambiguity
// the image cannot resolve) otherwise stay in the landmarks; these stages move the landmarks
// onto the face with D, the way the paper's identity and camera pairs teach D to make up for
// wrong input parameters.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/regression/dde_regressor.h"
#include "nodes/training/regressor_trainer.h"
#include "nodes/training/training_synthesis.h"

namespace dde::regression {

struct DdeTrainingConfig {
  RegressorConfig regressor;
  int rotationPairs = 5, translationPairs = 5, expressionPairs = 15, identityPairs = 5, cameraPairs = 5;  // the paper
  double rotationSigma = 0.08;     // rad per axis
  double translationSigma = 1.0;   // cm in x and y
  double depthSigma = 0.05;        // log of t_z
  double focalSigma = 0.15;        // log of f
  int maxFaces = 0;                // use only the first N fitted faces (photo + mirror count as 2); 0 = all
  // Stages after regressor.stages that learn displacements only (see the header comment).
  int displacementStages = 0;
  double displacementWeight = 1.0;  // w_D of the target scaling (dde_regressor.h)
  double expressionWeight = 1.0;    // w_E of the target scaling
  int runtimeGuesses = 10;         // K of §4.2
  // Expression transfer (nodes/fitting/expression_synthesis.h): copies of each fitted face with
  // a random smile and/or brows, added to the training faces by `dde train`.
  int synthesizedExpressions = 0;  // copies per fitted face
  bool synthesizeSmiles = true, synthesizeBrows = true;
  std::uint32_t synthesisSeed = 1;
  // Turned, photometric and occluded copies of each fitted face (training_synthesis.h), made
  // by `dde train` from the fitted photos (not from the expression copies); seed synthesisSeed.
  SynthesisCounts copies;

  int pairsPerFace() const { return rotationPairs + translationPairs + expressionPairs + identityPairs + cameraPairs; }
  // Hash of every setting that changes the trained stages (see regressorSettingsText).
  std::uint64_t fingerprint() const;
};

// Every error names the file and the key and what was expected; unknown keys are errors.
DdeTrainingConfig loadDdeTrainingConfig(const std::filesystem::path& file);

class DdeTrainer {
 public:
  DdeTrainer(DdeTrainingConfig config, const face::FaceModel& model) : config_(std::move(config)), model_(&model) {}

  // `images[i]` is the CV_8UC1 photo of fits.faces[i] as fitted (already flipped for mirrored
  // entries). With a checkpoint path, writes the model after every stage and resumes from it
  // when it was made by the same configuration and fits.
  DdeModel train(const fitting::FitCache& fits, const std::vector<cv::Mat>& images,
                 const std::filesystem::path& checkpoint = {}) const;

  // The guess-truth pairs (deterministic for the seed); exposed for tests.
  std::vector<TrainingSample> makeSamples(const fitting::FitCache& fits,
                                          const std::shared_ptr<const TargetScales>& scales) const;

 private:
  DdeTrainingConfig config_;
  const face::FaceModel* model_;
};

}  // namespace dde::regression
