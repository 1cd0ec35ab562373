#!/usr/bin/env bash
# Builds the libFuzzer programs of tests/fuzz with clang (ASan + UBSan) in build-fuzz/ and runs
# each for a bounded time on its corpus: the committed seeds (tests/fuzz/corpus/<target>/),
# the shipped graphs and a few .pts files of the data folder (copied at run time into the
# build tree, never into the repository), plus what earlier runs found. A crash stops that
# fuzzer, leaves the input in build-fuzz/artifacts/<target>/ and fails the script; add the input
# to tests/fuzz/regressions/<target>/ once it is fixed (fuzz_regression_test replays it).
#
#   tools/fuzz.sh                    # every target for 60 s (what CI runs)
#   tools/fuzz.sh --seconds 600 fuzz_graph_loader
#   tools/fuzz.sh --build-dir DIR --jobs N
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=60
build_dir=build-fuzz
jobs=$(nproc)
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift ;;
    --build-dir) build_dir="$2"; shift ;;
    --jobs) jobs="$2"; shift ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
    *) targets+=("$1") ;;
  esac
  shift
done
all_targets=(fuzz_graph_loader fuzz_pts_reader fuzz_face_model fuzz_landmark_model fuzz_pixel_format)
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")

clang=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$clang" ]; then
  echo "fuzz.sh: needs clang++ (Debian: apt-get install clang-14)" >&2
  exit 2
fi
# -O1 -g: ASan's recommendation, symbolised reports. No benchmarks: only the fuzz programs build.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_CXX_COMPILER="$clang" -DDDE_FUZZ=ON -DDDE_BUILD_BENCHMARKS=OFF \
  -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -g -DNDEBUG" \
  "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined >/dev/null
cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}"

data_dir=${DDE_DATA_DIR:-../shared/data}
seed_corpus() {  # TARGET DIR: fills DIR with the target's seeds
  local target=$1 dir=$2 name=${1#fuzz_}
  mkdir -p "$dir"
  [ -d "tests/fuzz/corpus/$name" ] && cp -n tests/fuzz/corpus/"$name"/* "$dir"/ || true
  [ -d "tests/fuzz/regressions/$name" ] && cp -n tests/fuzz/regressions/"$name"/* "$dir"/ 2>/dev/null || true
  case "$target" in
    fuzz_graph_loader) cp -n graphs/*.yaml graphs/subgraphs/*.yaml "$dir"/ 2>/dev/null || true ;;
    fuzz_pts_reader) find "$data_dir/faces" -name '*.pts' 2>/dev/null | sort | head -n 8 | xargs -r cp -n -t "$dir"/ || true ;;
  esac
}

failed=()
for target in "${targets[@]}"; do
  corpus="$build_dir/corpus/$target"
  artifacts="$build_dir/artifacts/$target"
  seed_corpus "$target" "$corpus"
  mkdir -p "$artifacts"
  options=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1
           -artifact_prefix="$artifacts/")
  [ "$target" = fuzz_graph_loader ] && options+=(-dict=tests/fuzz/graph.dict)
  echo "fuzz.sh: $target for ${seconds} s (corpus $corpus: $(ls "$corpus" | wc -l) inputs)"
  log="$build_dir/$target.log"
  if ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "$build_dir/tests/fuzz/$target" "${options[@]}" "$corpus" >"$log" 2>&1; then
    grep -E '^stat::(number_of_executed_units|new_units_added)' "$log" | tr '\n' ' ' | sed 's/^/fuzz.sh:   /'; echo
  else
    echo "fuzz.sh: $target FAILED; its report (full log: $log):" >&2
    grep -E -A30 'ERROR: |==ERROR|runtime error|deadly signal|out-of-memory|timeout after|uncaught exception' "$log" | head -n 60 >&2 || tail -n 40 "$log" >&2
    ls "$artifacts" >&2
    failed+=("$target")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz.sh: crashes in ${failed[*]} (inputs under $build_dir/artifacts/)" >&2
  exit 1
fi
echo "fuzz.sh: ${#targets[@]} fuzzers ran ${seconds} s each without a crash"
