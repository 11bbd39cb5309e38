#!/bin/sh
# tests/sanitize.sh [CTEST ARGS...]
# The whole test suite under AddressSanitizer and UndefinedBehaviorSanitizer: builds every
# target of the sanitized build (tests/configure_sanitized.sh) in RAVE_SANITIZE_BUILD_DIR
# (default <repo>/build-sanitize, shared with tests/fuzz/run.sh) and runs ctest there. Leak
# checking stays on; a sanitizer finding aborts the test that triggered it, so it fails.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
build="${RAVE_SANITIZE_BUILD_DIR:-$src/build-sanitize}"
jobs="${RAVE_SANITIZE_JOBS:-2}"
"$here/configure_sanitized.sh" "$build"
cmake --build "$build" -j "$jobs"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
ctest --test-dir "$build" --output-on-failure -j "$jobs" "$@"
