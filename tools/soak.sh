#!/usr/bin/env bash
# Soak run (a benchmark, not part of CI): the main job (graphs/video.yaml) on the sample clip
# looped for at least 50,000 frames in one process. Reports, every 5,000 frames, throughput,
# source-to-recorder latency p50/p99 and resident memory; fails when a frame is lost between
# the source and the recorder, when memory grows more than 32 MB after warm-up, or when the
# last window's p99 latency is over twice the second window's (tests/reliability/soak_runner.cpp).
# Outputs (JSON lines, CSV, overlay MP4: about 1 GB for 50,000 frames) go to a temporary folder
# that is removed at the end; the log stays in BUILD_DIR/soak.log.
#
#   tools/soak.sh                        # build/ , 50,000 frames
#   tools/soak.sh --build-dir build-h8 --frames 100000 --clip my.mp4
#   nice -n 10 tools/soak.sh &           # beside other work
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=build
frames=50000
runner_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift ;;
    --frames) frames="$2"; shift ;;
    --clip|--window|--max-rss-growth-mb|--max-p99-ratio) runner_args+=("$1" "$2"); shift ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "soak.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build_dir" --target soak_runner -j "$(nproc)"
# The tracker's face model: the one tools/setup.sh builds into the build folder.
if [ ! -f "$build_dir/face_model.ddem" ]; then
  cmake --build "$build_dir" --target dde -j "$(nproc)"
  "$build_dir/dde" model build --out "$build_dir/face_model.ddem"
fi

out=$(mktemp -d "${TMPDIR:-/tmp}/dde_soak.XXXXXX")
trap 'rm -rf "$out"' EXIT
log="$build_dir/soak.log"
echo "soak.sh: $frames frames of graphs/video.yaml; outputs in $out; log $log"
status=0
"$build_dir/tests/reliability/soak_runner" --frames "$frames" --out "$out" "${runner_args[@]}" 2>&1 |
  tee "$log" || status=$?
grep -q '^soak: PASS' "$log" || status=1
exit "$status"
