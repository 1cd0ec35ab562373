# Training configuration of the default DDE regressor (models/dde.bin): the boosted regressor
# of Cao et al. 2012 on the DDE shape vector P = (e, R, t, D) (paper §4.1, §6), trained by
#   dde fit --images $DDE_DATA_DIR/faces --split train --out build/train.ddefit
#   dde train --config models/dde.yaml --fits build/train.ddefit --out models/dde.bin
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
  rotation_sigma: 0.08    # rad per axis (~8 degrees in all): frame-to-frame motion plus guess error
  translation_sigma: 1.0  # cm in x and y at the face
  depth_sigma: 0.05       # relative camera distance
  focal_sigma: 0.15       # relative focal length: the error of a first-frame focal estimate
  max_faces: 0            # all fitted faces
runtime:
  guesses: 10             # K of paper §4.2
