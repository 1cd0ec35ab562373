# `dde batch` as a user runs it: the real build/dde over short clips (the sample clips, a few
# frames each), a bad file among them, a re-run, a killed and an interrupted run, a full disk.
dde_test(batch_tests
  SOURCES batch_test.cpp
  LINK dde_framework yaml-cpp
  LABELS tools
  TIMEOUT 120)
add_dependencies(batch_tests dde)
