#!/usr/bin/env bash
# Builds the project twice and runs the whole test suite on each build:
# once normally (build/), once with AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

tools/setup.sh build
ctest --test-dir build --output-on-failure -j "$jobs"

tools/setup.sh --sanitize build-asan
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" -LE no_sanitizer
echo "test.sh: all tests passed (normal and sanitizer builds)"
