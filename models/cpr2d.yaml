# Training configuration of the default 2D landmark regressor (models/cpr2d.bin): a boosted
# cascade (Cao et al. 2012) of ERT regression trees (Kazemi & Sullivan 2014) with the DDE
# paper's triangle-indexed features (§6), trained by
#   build/dde train --config models/cpr2d.yaml --out models/cpr2d.bin        (~25 min, 2 threads)
# on the train split of $DDE_DATA_DIR/faces (never the validation split). The choices were
# measured side by side on the validation split (models/cpr2d.md).
regressor:
  stages: 19              # measured 4.30% / 3.64% vs 4.40% / 3.81% for ERT's 10 (both 8-bit outputs); 20 no better
  learner: tree           # measured 4.58% / 3.85% (mean / median) vs 4.56% / 4.06% for ESR's 15 x 300 ferns
  ferns_per_stage: 500    # trees per stage (ERT: 500)
  fern_depth: 4           # tree depth (ERT: 4); 5 measured 4.44% vs 4.45%, twice the file
  tree_splits: 80         # candidate tests per node: 4.14% / 3.61% vs 4.16% / 3.62% for 40, 4.30% / 3.64% for ERT's 20 (400 points)
  pair_prior: 0.1         # ERT's lambda; 0.2 measured 4.53% vs 4.45%
  feature_points: 600     # 4.10% / 3.52% vs 4.14% / 3.61% for both papers' 400
  feature_sigma: 1.0      # nearly uniform over the unit square: 4.45% vs 4.58% at 0.25
  shrinkage_beta: 0       # ERT: leaves are plain means ...
  learning_rate: 0.1      # ... scaled by its nu
  basis_dimension: 50     # per-stage target basis (136 -> 50): 4.40% / 3.74% vs 4.45% / 3.84% at 25
  output_bits: 8          # twice the stages in the same bytes (models/ stays under 25 MB)
  seed: 1
  threads: 2
training:
  initial_guesses: 20     # ESR and ERT: 20 guess-truth pairs per image
  box_jitter: 0.03        # robustness to boxes that are not exactly the landmark box
  mirror: true
  max_images: 0           # all of the train split
  calibrate_detector: true
# synthesis:              # turned, photometric and occluded copies (dde augment shows them):
#   profiles: 1           #   one of each: 4.80% / 4.05% at 10 stages; profiles alone at 19: 4.81% / 4.07% (models/cpr2d.md)
#   photometric: 1
#   occlusions: 1
runtime:
  stored_guesses: 20
  guesses: 10             # measured 4.45% (10) vs 4.50% (20) vs 4.67% (5), median-combined
