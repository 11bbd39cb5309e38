#!/bin/sh
# tests/sanitize.sh [CTEST ARGS...]
# Builds the whole suite with -fsanitize=address,undefined in its own build directory
# (RAVE_SANITIZE_BUILD_DIR, default <repo>/build-sanitize) and runs ctest there. The compiler is
# $CXX (default g++: GCC links libasan/libubsan into the plugin modules too, so they keep
# linking with -z defs; with clang, -shared-libsan is added for the same reason).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
build="${RAVE_SANITIZE_BUILD_DIR:-$src/build-sanitize}"
cc="${CC:-gcc}" cxx="${CXX:-g++}"
jobs="${RAVE_SANITIZE_JOBS:-2}"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
linker=""
case "$("$cxx" --version | head -1)" in
  *clang*)
    flags="$flags -shared-libsan"
    linker="-Wl,-rpath,$(dirname "$("$cxx" -print-file-name=libclang_rt.asan-x86_64.so)")" ;;
esac
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$linker" -DCMAKE_MODULE_LINKER_FLAGS="$linker" \
  -DRAVE_BUILD_TESTS=ON -DRAVE_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j "$jobs"
# Leak checking stays on; a sanitizer finding fails the test that triggered it.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
cd "$build"
ctest --output-on-failure -j "$jobs" "$@"
