# Labelled face photos (.pts + index.tsv), the 68-point mirror and the fixed train/validation split.
dde_module(dataset SOURCES dataset.cpp LINK dde_framework Eigen3::Eigen)
