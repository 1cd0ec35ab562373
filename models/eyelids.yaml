# Training configuration of the eye-opening regressor (models/eyelids.bin, nodes/eyes/eyelid.h):
#   build/dde train --config models/eyelids.yaml --out models/eyelids.bin   (~1 min)
# on both eyes of every face of the train split; it prints its validation figures.
model: eyelids
crops:
  jitters: 8           # crops per eye, the first at the labelled corners
  jitter_sigma: 0.04   # corner jitter per axis, eye widths
  ridge: 0.01          # relative to each standardised feature's variance
  seed: 1
