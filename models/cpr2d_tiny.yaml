# Tiny training configuration of the 2D landmark regressor for CI (tests/regression): a few
# dozen faces, few stages, trains in seconds. Not for use.
regressor:
  stages: 3
  ferns_per_stage: 40
  fern_depth: 5
  feature_points: 200
  feature_sigma: 0.25
  shrinkage_beta: 1000
  basis_dimension: 20
  output_bits: 16
  seed: 7
  threads: 2
training:
  initial_guesses: 5
  box_jitter: 0.0
  mirror: true
  max_images: 30
  calibrate_detector: false
runtime:
  stored_guesses: 10
  guesses: 5
