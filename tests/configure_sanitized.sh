#!/bin/sh
# tests/configure_sanitized.sh BUILD_DIR
# Configures the one sanitized build that both tests/sanitize.sh (the whole test suite) and
# tests/fuzz/run.sh (the libFuzzer targets) build into, so that the library and the plugins are
# compiled once for both: clang ($CC/$CXX, default clang-14), -fsanitize=address,undefined (but
# object-size, below) with UBSan findings fatal, coverage for libFuzzer (fuzzer-no-link; the
# fuzzer main is linked only into the fuzz targets, tests/fuzz/CMakeLists.txt), benchmarks off.
# One shared sanitizer runtime for the executables and the dlopen()ed plugins (-shared-libsan),
# so that the plugins link with -z defs and both sides report into one ASan; its folder goes
# into the rpath.
# Build time (CI builds this once per run): UBSan without its object-size check
# (-fno-sanitize=object-size: an access beyond the object that __builtin_object_size can bound,
# which ASan's shadow memory catches anyway, on the heap, the stack and globals; the check made
# the files heaviest in Eigen compile up to a third longer, rave_core's largest batch 63 s ->
# 46 s, and the whole build about 4 % longer; docs/architecture.md has the CI), -O1 (what the ASan
# documentation recommends; it compiles faster than -O2), the tests' own code without libFuzzer
# coverage (no fuzzer links it; core_test compiles in 45.6 s instead of 49.7 s) and at -O0
# (RAVE_TEST_COMPILE_OPTIONS, tests/CMakeLists.txt: the test executables compile in half the
# time; the few workloads written for tests keep -O1, RAVE_TEST_WORKLOAD_COMPILE_OPTIONS), and
# -gline-tables-only (the file:line of every frame in a sanitizer report and a fuzzer crash,
# without the full debug info of Eigen's and Ceres' templates, which made the objects twice as
# large), linked by lld when installed (faster than ld.bfd on the 40 test executables).
# The multi-file targets compile in unity batches like the release build's (RAVE_UNITY_BUILD,
# ON unless $RAVE_UNITY_BUILD says OFF, e.g. to time the build without them).
set -eu
build="$1"
src=$(cd "$(dirname "$0")/.." && pwd)
cc="${CC:-clang-14}" cxx="${CXX:-clang++-14}"
runtime_dir=$(dirname "$("$cxx" -print-file-name=libclang_rt.asan-x86_64.so)")
# -Wno-pass-failed: the instrumentation keeps some `omp simd` loops from vectorising, which clang
# reports as a warning; vectorisation is the release build's concern, not this build's.
flags="-fsanitize=address,undefined -fno-sanitize=object-size -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -shared-libsan -fno-omit-frame-pointer -gline-tables-only -Wno-pass-failed"
# What -fsanitize=fuzzer-no-link adds, taken off again for the tests' own code.
no_coverage="-fno-sanitize-coverage=inline-8bit-counters,indirect-calls,trace-cmp,pc-table"
link="-Wl,-rpath,$runtime_dir"
if command -v ld.lld > /dev/null 2>&1; then
  link="$link -fuse-ld=lld"
fi
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -DNDEBUG" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -DNDEBUG" \
  -DCMAKE_EXE_LINKER_FLAGS="$link" -DCMAKE_MODULE_LINKER_FLAGS="$link" \
  -DCMAKE_SHARED_LINKER_FLAGS="$link" \
  -DRAVE_UNITY_BUILD="${RAVE_UNITY_BUILD:-ON}" \
  -DRAVE_TEST_COMPILE_OPTIONS="$no_coverage;-O0" -DRAVE_TEST_WORKLOAD_COMPILE_OPTIONS="$no_coverage" \
  -DRAVE_BUILD_FUZZERS=ON -DRAVE_BUILD_TESTS=ON -DRAVE_BUILD_BENCHMARKS=OFF > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
