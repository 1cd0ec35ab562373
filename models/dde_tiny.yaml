# A tiny DDE training configuration for tests and CI (a few dozen faces, 3 stages): not a
# useful model, only proof that training reduces the error of its guesses.
model: dde
regressor:
  stages: 3
  ferns_per_stage: 40
  fern_depth: 5           # the DDE paper
  feature_points: 200
  feature_sigma: 0.25     # as the 2D regressor (the paper gives none)
  shrinkage_beta: 1000    # ESR
  basis_dimension: 30     # per-stage target basis (195 coordinates -> 30): keeps the model < 25 MB
  output_bits: 16
  seed: 1
  threads: 2
targets:
  displacement_weight: 0.3  # as models/dde.yaml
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
  max_faces: 60           # 30 photos and their mirrors
runtime:
  guesses: 10             # K of paper §4.2
