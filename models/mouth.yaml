# Training configuration of the mouth-opening reader (nodes/eyes/mouth.h), after
#   build/dde label map && build/dde label clips      # the teacher frames (models/teacher.md)
#   build/dde train --config models/mouth.yaml --out build/mouth.bin
# on the train split's photos and their mirrors plus the teacher-labelled frames of
# models/teacher.yaml's training clips (build/teacher/frames) and theirs; it prints its
# validation figures.
model: mouth
crops:
  jitters: 8           # crops per mouth, the first at the labelled corners
  jitter_sigma: 0.04   # corner jitter per axis, mouth widths
  ridge: 0.01          # relative to each standardised feature's variance
  seed: 1
reading_line: teacher  # the reading's line on folds of the teacher clips (the tracker's video domain), or all
