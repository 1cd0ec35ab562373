# Reliability: fault injection (corrupt videos, stalled sources, a camera that vanishes, a
# full or unwritable disk, a node that throws), the main job on short clips for the sanitizer
# pass, and the soak runner tools/soak.sh drives.
if(DDE_FUZZ)
  return()  # the fuzz tree builds only tests/fuzz
endif()

set(reliability_modules dde_core dde_capture dde_detection dde_tracking dde_regression dde_postprocess dde_eyes dde_adaptation dde_recording dde_output dde_visualization dde_smoothing)

# The long run of tools/soak.sh: a program, not a CTest test.
add_executable(soak_runner soak_runner.cpp)
dde_link_modules(soak_runner dde_framework yaml-cpp ${OpenCV_LIBS} ${reliability_modules})

# Faults injected into sources, cameras, recorders and nodes: fast, in the sanitizer pass, and
# (label tsan) in tools/tsan.sh's ThreadSanitizer build, since stalls, unplugs and failures
# cross the runtime's threads. No tracker, so that tree stays small.
dde_test(fault_injection_test SOURCES fault_injection_test.cpp
  MODULES dde_core dde_capture dde_recording dde_output LINK dde_framework yaml-cpp ${OpenCV_LIBS}
  LABELS tsan TIMEOUT 120)

# The main job on the first 150 frames of each clip and on a damaged copy: the end-to-end
# graph in the sanitizer pass (tests/tracking/tracking_test plays the whole clips, normal
# build only).
dde_test(main_job_short_test SOURCES main_job_test.cpp
  MODULES ${reliability_modules} LINK dde_framework yaml-cpp ${OpenCV_LIBS} TIMEOUT 600)
