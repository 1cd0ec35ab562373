# Training configuration of the default DDE regressor (models/dde.bin): the boosted regressor
# of Cao et al. 2012 on the DDE shape vector P = (e, R, t, D) (paper §4.1, §6), trained by
#   build/dde fit --images $DDE_DATA_DIR/faces --split train --out build/train.ddefit   (~30 min)
#   build/dde train --config models/dde.yaml --fits build/train.ddefit --out models/dde.bin  (~20 min)
# on the train split only (never the validation split), photos and mirrors as fitted.
model: dde
regressor:
  stages: 15              # the DDE paper
  ferns_per_stage: 300    # the DDE paper
  fern_depth: 5           # the DDE paper
  feature_points: 400     # the DDE paper
  feature_sigma: 0.25     # as the 2D regressor (the paper gives none)
  shrinkage_beta: 1000    # ESR
  basis_dimension: 30     # per-stage target basis (195 coordinates -> 30): keeps the model < 25 MB
  output_bits: 16
  seed: 1
  threads: 2
pairs:                    # guess-truth pairs per fitted face, the paper's five classes and counts
  rotation: 5
  translation: 5
  expression: 15
  identity: 5
  camera: 5
  rotation_sigma: 0.04    # rad per axis (~4 degrees in all); measured 6.22% vs 6.40% for 0.08 (mid-size A/B)
  translation_sigma: 0.5  # cm in x and y at the face (A/B as above)
  depth_sigma: 0.03       # relative camera distance (A/B as above)
  focal_sigma: 0.08       # relative focal length (A/B as above)
  max_faces: 0            # all fitted faces
refinement:
  displacement_stages: 0  # measured no gain (6.04% vs 6.03% for 3 more ordinary stages)
runtime:
  guesses: 10             # K of paper §4.2
