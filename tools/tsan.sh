#!/usr/bin/env bash
# Builds the tests labelled `tsan` (the framework's runtime tests, the fault-injection tests,
# and any test a CMakeLists.txt gives LABELS tsan, e.g. a multi-user tracking test) with
# ThreadSanitizer in build-tsan/ and runs them with CTest. Only those test programs are built,
# so the tree stays small. Any data race or lock-order report fails the run.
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

# halt_on_error: the first race fails the test that hit it, with its report in the output.
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/reliability/tsan.supp" \
  ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -L tsan
echo "tsan.sh: every tsan-labelled test passed under ThreadSanitizer"
