#!/usr/bin/env bash
# Builds the project twice and runs the whole test suite on each build:
# once normally (build/, then the Slurm array test: tools/slurm_test.sh), once with
# AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/);
# then runs the fuzzers (tools/fuzz.sh) and the ThreadSanitizer tests (tools/tsan.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

tools/setup.sh build
ctest --test-dir build --output-on-failure -j "$jobs"
# The Slurm job array (docs/cluster.md) on a single-node Slurm of this machine's own, against
# dde batch on the same three short clips (~25 s).
tools/slurm_test.sh

tools/setup.sh --sanitize build-asan
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE no_sanitizer

# Reliability passes (tests/fuzz, tests/reliability): each fuzzer for 60 s in a clang
# ASan+UBSan tree (build-fuzz/), then the tsan-labelled tests under ThreadSanitizer (build-tsan/).
tools/fuzz.sh --seconds 60
tools/tsan.sh
echo "test.sh: all tests passed (normal, sanitizer, fuzz and ThreadSanitizer builds)"
