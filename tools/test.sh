#!/usr/bin/env bash
# Builds the project twice and runs the whole test suite on each build:
# once normally (build/), once with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/);
# then runs the fuzzers (tools/fuzz.sh) and the ThreadSanitizer tests (tools/tsan.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

tools/setup.sh build
ctest --test-dir build --output-on-failure -j "$jobs"

tools/setup.sh --sanitize build-asan
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE no_sanitizer

# Reliability passes (tests/fuzz, tests/reliability): each fuzzer for 60 s in a clang
# ASan+UBSan tree (build-fuzz/), then the tsan-labelled tests under ThreadSanitizer (build-tsan/).
tools/fuzz.sh --seconds 60
tools/tsan.sh
echo "test.sh: all tests passed (normal, sanitizer, fuzz and ThreadSanitizer builds)"
