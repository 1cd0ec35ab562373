# Training configuration of the default 2D landmark regressor (models/cpr2d.bin): ESR
# (Cao et al. 2012) with the DDE paper's triangle-indexed features (§6), trained by
# `dde train --config models/cpr2d.yaml --out models/cpr2d.bin` on the train split of
# $DDE_DATA_DIR/faces (never the validation split).
regressor:
  stages: 15              # the DDE paper (ESR: 10); 15x300 measured 5.25% vs 10x500 5.41%
  ferns_per_stage: 300    # the DDE paper (ESR: 500)
  fern_depth: 5           # both papers
  feature_points: 400     # both papers
  feature_sigma: 0.25     # Gaussian on the mean shape's unit square (the paper gives none)
  shrinkage_beta: 1000    # ESR
  basis_dimension: 25     # per-stage target basis (136 coordinates -> 25): keeps the model < 10 MB
  output_bits: 16         # bin outputs stored as int16 with a scale per fern
  seed: 1
  threads: 2
training:
  initial_guesses: 20     # ESR: 20 guess-truth pairs per image
  box_jitter: 0.03        # robustness to boxes that are not exactly the landmark box
  mirror: true
  max_images: 0           # all of the train split
  calibrate_detector: true
runtime:
  stored_guesses: 20
  guesses: 10             # ESR: 5; measured 5.41% (5) vs 4.84% (10) vs 4.80% (20), median-combined
