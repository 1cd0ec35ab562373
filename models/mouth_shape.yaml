# Training configuration of the mouth-shape reader (nodes/eyes/mouth_shape.h), after
#   build/dde label map && build/dde label clips      # the teacher frames (models/teacher.md)
#   build/dde train --config models/mouth_shape.yaml --out models/mouth_shape.bin
# on the train split's photos and their mirrors plus the teacher-labelled frames of
# models/teacher.yaml's training clips (build/teacher/frames) and theirs; it prints its
# validation figures.
model: mouth_shape
crop:
  pixels: 20           # crop pixels per mouth width
  cell: 6              # gradient histogram cell, crop pixels
crops:
  jitters: 8           # placements per mouth, the first at the labelled corners
  jitter_sigma: 0.04   # corner jitter per axis, mouth widths
  ridge: 0.01          # relative to each standardised feature's variance
  seed: 1
components:
  crop_stages: 1       # stages read from the crop the corners place, each placed by the corners the one before read
  point_stages: 2      # then stages read from a patch at each point the ones before read
  patch: 0.25          # the point stages' patch side, mouth widths
  variance: 0.95       # the share of the mouth shapes' variance (or corrections') each stage's components keep
