# Training configuration of the default DDE regressor (models/dde.bin): the boosted regressor
# of Cao et al. 2012 on the DDE shape vector P = (e, R, t, D) (paper §4.1, §6), trained by
#   build/dde fit --images $DDE_DATA_DIR/faces --split train --out build/train.ddefit   (~5 min)
#   build/dde train --config models/dde.yaml --fits build/train.ddefit --out models/dde.bin \
#       --synthesis-sheet docs/images/expression_synthesis.jpg                          (~17 min)
# on the train split only (never the validation split), photos and mirrors as fitted, with the
# face model tools/setup.sh builds (ICT-FaceKit and models/landmark_offsets.txt). The offsets
# came from fits made without them (docs/expressions.md, stage 8):
#   build/dde model build --landmark-offsets '' --out build/face_model_plain.ddem
#   build/dde fit --model build/face_model_plain.ddem --images $DDE_DATA_DIR/faces --split train \
#       --out build/train_plain.ddefit
#   build/dde model offsets --fits build/train_plain.ddefit --model build/face_model_plain.ddem
#   build/dde model build
model: dde
regressor:
  stages: 30              # measured 5.10% vs 5.31% for the paper's 15 x 300 (same 4,500 ferns, basis 60 vs 30)
  ferns_per_stage: 150    # more, shorter stages: the features are re-indexed on the estimate more often
  fern_depth: 5           # the DDE paper
  feature_points: 400     # the DDE paper
  feature_sigma: 0.25     # as the 2D regressor (the paper gives none)
  shrinkage_beta: 1000    # ESR
  basis_dimension: 60     # per-stage target basis (195 coordinates -> 60): keeps the model < 25 MB
  output_bits: 8           # int8 + a scale per fern: 12.9 MB, keeps models/ under 25 MB (4.96% vs 4.94% for int16)
  seed: 1
  threads: 2
targets:
  displacement_weight: 0.3  # w_D (dde_regressor.h): with 1 the pose was never learnt and tracking drifted
  expression_weight: 1       # w_E: 3 put e in every stage's basis but made it noisier on the clips (docs/expressions.md)
pairs:                    # guess-truth pairs per fitted face: the paper's five classes, twice its counts
  rotation: 10            # (measured 4.94% vs 5.05% for the paper's 5/5/15/5/5)
  translation: 10
  expression: 30
  identity: 10
  camera: 10
  rotation_sigma: 0.04    # rad per axis (~4 degrees in all); measured 6.22% vs 6.40% for 0.08 (mid-size A/B)
  translation_sigma: 0.5  # cm in x and y at the face (A/B as above)
  depth_sigma: 0.03       # relative camera distance (A/B as above)
  focal_sigma: 0.08       # relative focal length (A/B as above)
  max_faces: 0            # all fitted faces
synthesis:                # expression transfer (nodes/fitting/expression_synthesis.h)
  expressions: 1          # copies of each fitted face with a random smile and/or brows
  smiles: false           # measured: twice the smile amplitude, but smiles on cap13's calm frames (docs/expressions.md)
  brows: true
  seed: 1
refinement:
  displacement_stages: 0  # measured no gain (6.04% vs 6.03% for 3 more ordinary stages)
runtime:
  guesses: 10             # K of paper §4.2: with the expression fits of 18 Dec, 10 keeps the landmarks as close to dlib's as before (docs/expressions.md)
