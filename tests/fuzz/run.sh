#!/bin/sh
# tests/fuzz/run.sh [SECONDS] [TARGET...]
# Builds the libFuzzer targets with clang and -fsanitize=fuzzer,address,undefined in their own
# build directory (RAVE_FUZZ_BUILD_DIR, default <repo>/build-fuzz) and runs each for SECONDS
# (default 60) on the committed seeds in tests/fuzz/corpus/<target>/. New inputs go to a working
# corpus in the build directory (the committed seeds stay small); a crash leaves its input there
# as crash-* and makes this script fail. Targets: csv config pipeline (default: all).
set -eu
seconds="${1:-60}"
[ $# -gt 0 ] && shift
targets="${*:-csv config pipeline}"
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/../.." && pwd)
build="${RAVE_FUZZ_BUILD_DIR:-$src/build-fuzz}"
cc="${CC:-clang-14}" cxx="${CXX:-clang++-14}"
jobs="${RAVE_FUZZ_JOBS:-2}"

# One shared sanitizer runtime for the fuzzers and the dlopen()ed plugins (-shared-libsan), so
# that the plugins link with -z defs and both sides report into one ASan; its folder goes into
# the rpath. Plugins get ASan/UBSan and coverage too (fuzzer-no-link), the fuzzer main only in
# the fuzz targets (tests/fuzz/CMakeLists.txt).
runtime_dir=$(dirname "$("$cxx" -print-file-name=libclang_rt.asan-x86_64.so)")
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fsanitize=fuzzer-no-link -shared-libsan -fno-omit-frame-pointer -g"
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-Wl,-rpath,$runtime_dir" -DCMAKE_MODULE_LINKER_FLAGS="-Wl,-rpath,$runtime_dir" \
  -DRAVE_BUILD_FUZZERS=ON -DRAVE_BUILD_TESTS=ON -DRAVE_BUILD_BENCHMARKS=OFF > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
for t in $targets; do
  cmake --build "$build" -j "$jobs" --target "fuzz_$t"
done

# UBSan findings stop the run (halt_on_error) so that they are reported like crashes.
# verify_asan_link_order=0: with -shared-libsan and the static libFuzzer main, the runtime is not
# the first library of the fuzzers; both sides still use the one shared runtime.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:verify_asan_link_order=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
status=0
summary=""
for t in $targets; do
  work="$build/fuzz/corpus-$t"
  mkdir -p "$work" "$build/fuzz/artifacts-$t"
  log="$build/fuzz/$t.log"
  echo "fuzz_$t: running for ${seconds}s (log $log)"
  if "$build/fuzz/fuzz_$t" "$work" "$here/corpus/$t" -max_total_time="$seconds" -timeout=20 \
       -rss_limit_mb=4096 -max_len=8192 -print_final_stats=1 \
       -artifact_prefix="$build/fuzz/artifacts-$t/" > "$log" 2>&1; then
    result="ok"
  else
    result="FAILED (see $log and $build/fuzz/artifacts-$t/)"
    status=1
  fi
  runs=$(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$log" | tail -1 || true)
  [ -n "$runs" ] || runs=$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | tail -1 || true)
  summary="$summary
fuzz_$t: $result; ${runs:-no run count}; corpus $(ls "$work" | wc -l) inputs"
done
echo "$summary"
exit $status
