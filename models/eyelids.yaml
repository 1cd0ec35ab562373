# Training configuration of the eyelid reader (models/eyelids.bin, nodes/eyes/eyelid.h): the
# eye's opening and its lower lid, after
#   build/dde label map && build/dde label clips      # the teacher frames (models/teacher.md)
#   build/dde train --config models/eyelids.yaml --out models/eyelids.bin   (~10 s)
# on both eyes of every face of the train split and of the teacher-labelled frames of
# models/teacher.yaml's training clips (build/teacher/frames); it prints its validation figures.
model: eyelids
crops:
  jitters: 8           # crops per eye, the first at the labelled corners
  jitter_sigma: 0.04   # corner jitter per axis, eye widths
  ridge: 0.01          # relative to each standardised feature's variance
  seed: 1
