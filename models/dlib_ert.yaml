# dlib's own ERT trainer (Kazemi & Sullivan 2014, dlib::shape_predictor_trainer, Debian's
# libdlib-dev) on exactly the faces models/cpr2d.yaml trains on: the train split of
# $DDE_DATA_DIR/faces and its mirrors, each face's landmark bounding box. The peer that
# `dde eval --dlib-trained build/dlib_ert.dat` measures beside ours (models/cpr2d.md):
#   build/dde train --config models/dlib_ert.yaml            # writes build/dlib_ert.dat (~7 min)
# The model is not committed: 500 trees x 10 levels of 68-point leaves make ~44 MB.
model: dlib-ert
trainer:                  # dlib's defaults
  cascade_depth: 10
  tree_depth: 4
  trees_per_level: 500
  nu: 0.1
  oversampling: 20
  feature_pool_size: 400
  lambda: 0.1
  test_splits: 20
  feature_pool_padding: 0
  threads: 2
training:
  mirror: true
