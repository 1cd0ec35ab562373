#!/usr/bin/env bash
# Builds the tests labelled `tsan` (the framework's runtime tests, the fault-injection tests,
# and any test a CMakeLists.txt gives LABELS tsan, e.g. a multi-user tracking test) with
# ThreadSanitizer in build-tsan/ and runs them with CTest. Only those test programs are built,
# so the tree stays small. A data race between two accesses in the project's code, or any
# other ThreadSanitizer report, fails the run (see below for TBB's own internals).
#
#   tools/tsan.sh                    # what CI runs
#   tools/tsan.sh --build-dir DIR --jobs N
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build-tsan
jobs=$(nproc)
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift ;;
    --jobs) jobs="$2"; shift ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "tsan.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

# The programs whose dde_test(...) call carries the label: every dde_test(NAME ... LABELS ...
# tsan ...) in tests/*/CMakeLists.txt (a call may span several lines).
mapfile -t programs < <(
  for file in tests/*/CMakeLists.txt; do
    awk '/^[ \t]*dde_test\(/ { call = ""; inside = 1 }
         inside { call = call " " $0 }
         inside && /\)/ { inside = 0
           if (call ~ /LABELS[^)]*[ \t"]tsan([ \t")]|$)/) { sub(/^[ \t]*dde_test\(/, "", call); split(call, w, /[ \t]+/); print w[1] == "" ? w[2] : w[1] } }' "$file"
  done | sort -u)
if [ ${#programs[@]} -eq 0 ]; then
  echo "tsan.sh: no test is labelled tsan" >&2
  exit 1
fi
echo "tsan.sh: building ${programs[*]}"

# -O1 -g: readable reports at a bearable speed. Benchmarks off: only the named tests build.
cmake -S . -B "$build_dir" -G Ninja -DDDE_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g -DNDEBUG" "-DCMAKE_CXX_FLAGS=-fsanitize=thread -fno-omit-frame-pointer" \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread >/dev/null
cmake --build "$build_dir" -j "$jobs" --target "${programs[@]}"
# Tracking tests read the face model from their build tree: the normal build's (tools/setup.sh
# makes build/face_model.ddem, and test.sh runs it first), else one built here.
if [ ! -f "$build_dir/face_model.ddem" ]; then
  if [ -f build/face_model.ddem ]; then
    cp build/face_model.ddem "$build_dir/face_model.ddem"
  else
    cmake --build "$build_dir" -j "$jobs" --target dde
    "$build_dir/dde" model build --out "$build_dir/face_model.ddem"
  fi
fi

# Debian's oneTBB is not built with TSan, so some of its internal hand-overs still look like
# races after framework/runtime.cpp's annotations and tests/reliability/tsan.supp. Reports go to
# files and count only when both racing accesses are in the project's own code (first frame
# past libstdc++ and sanitizer frames in a file of this repository, not in TBB's headers or
# libtbb.so); every other kind of report (use after free, lock order, ...) always counts.
logs="$build_dir/tsan-logs"
rm -rf "$logs"
mkdir -p "$logs"
status=0
TSAN_OPTIONS="halt_on_error=0 exitcode=0 second_deadlock_stack=1 log_path=$PWD/$logs/report suppressions=$PWD/tests/reliability/tsan.supp" \
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -L tsan || status=$?
root=$PWD
counted=0
for report in "$logs"/report.*; do
  [ -e "$report" ] || continue
  found=$(awk -v root="$root/" '
    function relevant(line) { return line !~ /libsanitizer|\/usr\/include\/c\+\+\/|<null> <null> \(libtsan/ }
    function project(line) {  # a file of this repository, or code of a test program without line info
      if (line ~ /\.so[.0-9]*\+0x/ || line ~ /\/usr\/include\//) return 0
      return index(line, root) > 0 || line ~ / <null> \(/
    }
    /^WARNING: ThreadSanitizer:/ { inside = 1; race = ($0 ~ /data race/); text = ""; sections = 0; own = 0; want = 0 }
    inside { text = text $0 "\n" }
    inside && /^  (Read|Write|Atomic|Previous)/ { sections++; want = 1; next }
    inside && /^  [A-Z]/ { want = 0 }
    inside && want && /^    #[0-9]+ / && relevant($0) { if (project($0)) own++; want = 0 }
    inside && /^SUMMARY: ThreadSanitizer/ { inside = 0; if (!race || (sections > 0 && own == sections)) printf "%s", text }
  ' "$report")
  if [ -n "$found" ]; then
    printf '%s\n' "$found" >&2
    counted=$((counted + 1))
  fi
done
if [ "$status" -ne 0 ] || [ "$counted" -ne 0 ]; then
  echo "tsan.sh: FAILED (ctest status $status; $counted program runs with ThreadSanitizer reports in the project's code, above; all logs in $logs)" >&2
  exit 1
fi
echo "tsan.sh: every tsan-labelled test passed under ThreadSanitizer ($(ls "$logs" | wc -l) logs of TBB-internal reports ignored, in $logs)"
